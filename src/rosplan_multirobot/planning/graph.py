"""The partial order of a temporal plan (the content of ROSPlan's EsterelPlan), as plain data.

Every action has a start node and an end node; node 0 is the plan start, which stands for the
initial state.  Happenings are put in one total order (planned time; at equal times ends
before starts, which is how PDDL 2.1 planners stack an end and a start at one instant), and
every edge goes forward in it, so the graph is acyclic by construction.  Edges:

* ``start_end``: an action's start to its end, bounds = its duration bounds;
* ``condition``: from the latest earlier happening that achieves a condition (or changes a
  fluent a condition, a duration or an effect reads) to the happening that needs it; the plan
  start supports what the initial state gives;
* ``interference``: an earlier happening whose effect negates what a later one needs, which
  needs what a later one negates, or whose effect conflicts with a later one's, must stay
  before it.  Over-all conditions belong to both ends of their action, so a happening that
  destroys one is ordered after the action's end.

Interference edges implied by others are left out, so that the edges grow with the plan, not
with its square (issue 31: one move repeated 10,000 times, every pair of starts interfering,
never answered): per atom the happenings it must still order are kept as the happenings are
walked in order, and one that follows a later happening playing the same part is dropped
(_AtomSides); per fluent the writes form a chain, a read follows the last write and a write
the reads since. Which nodes reach which is exactly as with an edge for every interfering pair,
valid plan or not (tested against that graph on random plans); a dispatcher that cannot delay
the end of an action inherits the edges into an end node (dispatch/graph_order.py).

Node ids follow ROSPlan: 0 plan start, then 2i+1 / 2i+2 for the start / end of action i.
"""
import math
from collections import OrderedDict
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Dict, Iterable, List, Optional, Protocol, Sequence, Set, Tuple, TypeAlias

from rosplan_multirobot.pddl import Domain, GroundAction, PlanStep, State, ground_action
from rosplan_multirobot.pddl.grounding import HasObjects
from rosplan_multirobot.pddl.model import Literal
from rosplan_multirobot.pddl.state import AtomKey


class NodeKind(StrEnum):
    """What a node of the plan graph stands for (EsterelPlanNode.node_type)."""
    PLAN_START = "plan_start"
    ACTION_START = "action_start"
    ACTION_END = "action_end"


class EdgeKind(StrEnum):
    """Why an edge orders two nodes (EsterelPlanEdge.edge_type)."""
    CONDITION = "condition"          # the source achieves what the sink needs
    START_END = "start_end"          # an action's start to its end, bounded by its duration
    INTERFERENCE = "interference"    # the source must stay before the sink that would undo it


PLAN_START, ACTION_START, ACTION_END = NodeKind.PLAN_START, NodeKind.ACTION_START, NodeKind.ACTION_END
CONDITION, START_END, INTERFERENCE = EdgeKind.CONDITION, EdgeKind.START_END, EdgeKind.INTERFERENCE
PLAN_START_ID = 0
_TIME_DIGITS = 6   # planners print 3-4 decimals; rounding absorbs float noise of start + duration


@dataclass(frozen=True)
class PlanNode:
    node_id: int
    kind: NodeKind
    action_index: int         # index into the plan's steps, -1 for the plan start
    time: float               # planned time of the happening
    name: str


@dataclass
class PlanEdge:
    edge_id: int
    kind: EdgeKind
    source: int
    sink: int
    lower: float = 0.0
    upper: float = math.inf
    reasons: List[str] = field(default_factory=list)   # the atoms / fluents behind the edge

    @property
    def name(self) -> str:
        return "%s %d->%d %s" % (self.kind, self.source, self.sink, " ".join(self.reasons))


def start_node_id(action_index: int) -> int:
    return 2 * action_index + 1


def end_node_id(action_index: int) -> int:
    return 2 * action_index + 2


@dataclass
class PlanGraph:
    steps: List[PlanStep]
    nodes: List[PlanNode]
    edges: List[PlanEdge]

    def __post_init__(self) -> None:
        # the graph is built once and then only read: index the edges by their ends
        self._in: Dict[int, List[PlanEdge]] = {node.node_id: [] for node in self.nodes}
        self._out: Dict[int, List[PlanEdge]] = {node.node_id: [] for node in self.nodes}
        for edge in self.edges:
            self._out.setdefault(edge.source, []).append(edge)
            self._in.setdefault(edge.sink, []).append(edge)
        self._action_of = {node.node_id: node.action_index for node in self.nodes}
        self._nodes_of: Dict[int, List[int]] = {}
        for node in self.nodes:
            self._nodes_of.setdefault(node.action_index, []).append(node.node_id)

    def edges_in(self, node_id: int) -> List[PlanEdge]:
        return list(self._in.get(node_id, []))

    def edges_out(self, node_id: int) -> List[PlanEdge]:
        return list(self._out.get(node_id, []))

    def predecessors(self, node_id: int) -> Set[int]:
        return {edge.source for edge in self.edges_in(node_id)}

    def ordered_before(self, first: int, second: int) -> bool:
        """True when a path of edges leads from node ``first`` to node ``second``."""
        frontier, seen = [first], {first}
        while frontier:
            for edge in self.edges_out(frontier.pop()):
                if edge.sink == second:
                    return True
                if edge.sink not in seen:
                    seen.add(edge.sink)
                    frontier.append(edge.sink)
        return False

    def descendant_actions(self, action_index: int) -> Set[int]:
        """Indices of the actions that depend on action_index: those with a node reachable by
        edges from its start or end node (itself excluded)."""
        frontier = list(self._nodes_of.get(action_index, ()))
        seen = set(frontier)
        while frontier:
            for edge in self._out.get(frontier.pop(), ()):
                if edge.sink not in seen:
                    seen.add(edge.sink)
                    frontier.append(edge.sink)
        index = self._action_of
        return {index[n] for n in seen if index.get(n, -1) >= 0} - {action_index}

    def earliest_times(self, durations: Optional[Sequence[float]] = None) -> Dict[int, float]:
        """Earliest time of every node when each action i lasts ``durations[i]`` (default: as
        planned) and ordering edges cost their lower bound: the longest path from the plan start."""
        durations = [step.duration for step in self.steps] if durations is None else list(durations)
        earliest = {node.node_id: 0.0 for node in self.nodes}
        action_of = {node.node_id: node.action_index for node in self.nodes}
        for node_id in self.topological_order():
            for edge in self._in.get(node_id, []):
                weight = durations[action_of[node_id]] if edge.kind == START_END else edge.lower
                earliest[node_id] = max(earliest[node_id], earliest[edge.source] + weight)
        return earliest

    def topological_order(self) -> List[int]:
        """Node ids, every edge's source before its sink (Kahn; ties by node id)."""
        waiting = {node_id: len(edges) for node_id, edges in self._in.items()}
        ready = sorted(node_id for node_id, count in waiting.items() if count == 0)
        order = []
        while ready:
            node_id = ready.pop(0)
            order.append(node_id)
            for edge in self._out.get(node_id, []):
                waiting[edge.sink] -= 1
                if waiting[edge.sink] == 0:
                    ready.append(edge.sink)
        if len(order) != len(waiting):
            raise ValueError("the plan graph has a cycle")   # impossible for build_plan_graph's graphs
        return order

    def critical_path_length(self, durations: Optional[Sequence[float]] = None) -> float:
        return max(self.earliest_times(durations).values(), default=0.0)

    def to_dot(self) -> str:
        lines = ["digraph plan {", "  rankdir=LR;", '  node [shape=box, fontname="Helvetica"];']
        for node in self.nodes:
            shape = ", shape=ellipse" if node.kind == PLAN_START else ""
            lines.append('  n%d [label="%d: %s\\nt=%.3f"%s];'
                         % (node.node_id, node.node_id, node.name, node.time, shape))
        styles = {CONDITION: 'color="black"', START_END: 'color="blue", style="bold"',
                  INTERFERENCE: 'color="red", style="dashed"'}
        for edge in self.edges:
            if edge.kind == START_END:
                label = "[%g, %g]" % (edge.lower, edge.upper)
            else:
                label = " ".join(edge.reasons)
            lines.append('  n%d -> n%d [%s, label="%s"];'
                         % (edge.source, edge.sink, styles[edge.kind], label.replace('"', "'")))
        lines.append("}")
        return "\n".join(lines) + "\n"


class PlanProblem(HasObjects, Protocol):
    """What the plan graph needs of a problem: its objects and their types (to ground the steps)
    and its initial state (for the duration bounds). A Problem, or the dispatcher's view of a
    parsed plan's objects and the knowledge base's state."""

    @property
    def init(self) -> State: ...


def _order_key(node: PlanNode) -> Tuple[float, int, int]:
    kind_rank = {PLAN_START: 0, ACTION_END: 1, ACTION_START: 2}[node.kind]
    return (round(node.time, _TIME_DIGITS), kind_rank, node.action_index)


@dataclass
class _Happening:
    node: PlanNode
    supported: Set[Literal]         # literals that need a supporter here
    supported_fluents: Set[AtomKey]  # fluents read here that need a supporter
    needs: Set[Literal]             # literals that must hold here (incl. over all)
    reads: Set[AtomKey]             # fluents read here (incl. over all)
    effects: Set[Literal]
    changes: Set[AtomKey]


def build_plan_graph(domain: Domain, problem: PlanProblem, steps: Sequence[PlanStep]) -> PlanGraph:
    """The partial order of ``steps`` (PlanSteps sorted by start, as from a validated plan)."""
    grounded = [ground_action(domain, problem, step.name, step.args) for step in steps]
    nodes = [PlanNode(PLAN_START_ID, PLAN_START, -1, 0.0, "plan_start")]
    happenings = []
    for index, (step, action) in enumerate(zip(steps, grounded, strict=True)):
        label = " ".join((step.name,) + tuple(step.args))
        start = PlanNode(start_node_id(index), ACTION_START, index, step.start, label + " [start]")
        end = PlanNode(end_node_id(index), ACTION_END, index, step.start + step.duration, label + " [end]")
        nodes += [start, end]
        happenings += _happenings(action, start, end)
    happenings.sort(key=lambda h: _order_key(h.node))
    builder = _EdgeBuilder()
    bounds = _duration_bounds_along(happenings, grounded, steps, problem)
    for index in range(len(steps)):
        lower, upper = bounds[index]
        builder.add(START_END, start_node_id(index), end_node_id(index), "", lower, upper)
    supporters = _Supporters()
    conflicts = _Conflicts(builder)
    for happening in happenings:
        supporters.link(builder, happening)
        conflicts.link(happening)
        supporters.record(happening)
    reached = {edge_sink for (_, edge_sink) in builder.edges}
    for index in range(len(steps)):
        if start_node_id(index) not in reached:
            builder.add(CONDITION, PLAN_START_ID, start_node_id(index), "plan-start")
    return PlanGraph(list(steps), nodes, builder.finish())


class _Supporters:
    """The latest happening that achieved each literal / changed each fluent so far."""

    def __init__(self) -> None:
        self.literal: Dict[Literal, _Happening] = {}
        self.fluent: Dict[AtomKey, _Happening] = {}

    def link(self, builder: "_EdgeBuilder", happening: _Happening) -> None:
        own = happening.node.action_index
        for positive, atom in happening.supported:
            _support(builder, self.literal.get((positive, atom)), happening, own,
                     _literal_text(positive, atom))
        for fluent in happening.supported_fluents:
            _support(builder, self.fluent.get(fluent), happening, own, _atom_text(fluent))

    def record(self, happening: _Happening) -> None:
        for literal in happening.effects:
            self.literal[literal] = happening
        for fluent in happening.changes:
            self.fluent[fluent] = happening


# node id -> (insertion number, happening), oldest first
_Members: TypeAlias = "OrderedDict[int, Tuple[int, _Happening]]"


class _AtomSides:
    """One atom's open conflicts, per side (True: the atom holds, False: it does not). A write
    of one side conflicts with every later happening of the other side, a need of one side with
    every later write of the other (two needs, or two writes of one side, never conflict).

    * ``writers[p]``: writers of p a later writer of not-p must follow;
    * ``unsupported[p]``: writers of p a later need of not-p must follow. A need that the latest
      writer of not-p supports follows that writer, which followed every earlier writer of p, so
      a write of not-p empties it (a need only protected, an over-all condition at an action's
      end, has no supporter: it follows ``writers``);
    * ``needs[p]``: happenings needing p a later writer of not-p must follow.

    A member is dropped once a happening that joins the same list (or, for ``needs``, that
    writes p) is known to follow it, directly or through a writer of the other side that
    followed it (``cover``): every later conflict with the member is one with that happening
    too, so the edge to it implies the edge left out. A transitive reduction by construction:
    alternating writes form a chain, and so does one action repeated (each start needs what it
    deletes)."""
    __slots__ = ("writers", "unsupported", "needs", "cover", "seq")

    def __init__(self) -> None:
        self.writers: Dict[bool, _Members] = {True: OrderedDict(), False: OrderedDict()}
        self.unsupported: Dict[bool, _Members] = {True: OrderedDict(), False: OrderedDict()}
        self.needs: Dict[bool, _Members] = {True: OrderedDict(), False: OrderedDict()}
        # cover[p]: writer of p's node id -> the insertion number up to which it followed every
        # writer and need of not-p
        self.cover: Dict[bool, Dict[int, int]] = {True: {}, False: {}}
        self.seq = 0

    def covered(self, side: bool, before: Set[int]) -> int:
        """The insertion number up to which the writers of `side` among before followed every
        writer and need of the other side (-1: none)."""
        cover = self.cover[side]
        if len(before) > len(cover):
            return max((seq for n, seq in cover.items() if n in before), default=-1)
        return max((cover[n] for n in before if n in cover), default=-1)

    def add(self, members: _Members, happening: _Happening) -> None:
        members[happening.node.node_id] = (self.seq, happening)


class _FluentRuns:
    __slots__ = ("writer", "readers")

    def __init__(self) -> None:
        self.writer: Optional[_Happening] = None
        self.readers: List[_Happening] = []


class _Conflicts:
    """Interference edges from the open conflicts of every atom and fluent a happening touches."""

    def __init__(self, builder: "_EdgeBuilder") -> None:
        self.builder = builder
        self.atoms: Dict[AtomKey, _AtomSides] = {}
        self.fluents: Dict[AtomKey, _FluentRuns] = {}

    def _edge(self, first: _Happening, later: _Happening, reason: str) -> None:
        if first.node.action_index != later.node.action_index:
            self.builder.add(INTERFERENCE, first.node.node_id, later.node.node_id, reason)

    def _link_all(self, members: _Members, later: _Happening, reason: str) -> None:
        for _, first in members.values():
            self._edge(first, later, reason)

    def link(self, later: _Happening) -> None:
        touched = self._link_atoms(later)
        self._reduce(later, touched)
        self._link_fluents(later)

    def _link_atoms(self, later: _Happening) -> Dict[AtomKey, _AtomSides]:
        """The edges into `later` for its conditions and effects; the sides of the atoms it
        touches."""
        touched: Dict[AtomKey, _AtomSides] = {}
        for positive, atom in sorted(later.needs):
            sides = touched[atom] = self.atoms.setdefault(atom, _AtomSides())
            opposite = (sides.unsupported if (positive, atom) in later.supported
                        else sides.writers)[not positive]
            self._link_all(opposite, later, _atom_text(atom))
        for add, atom in sorted(later.effects):
            sides = touched[atom] = self.atoms.setdefault(atom, _AtomSides())
            self._link_all(sides.writers[not add], later, _atom_text(atom))
            self._link_all(sides.needs[not add], later, _atom_text(atom))
        return touched

    def _reduce(self, later: _Happening, touched: Dict[AtomKey, _AtomSides]) -> None:
        """Every edge into `later` is known now: drop what it stands in for, then add it."""
        node_id = later.node.node_id
        before = self.builder.sources_of(node_id)
        if later.node.kind == ACTION_END:
            before = before | {start_node_id(later.node.action_index)}
        for atom, sides in sorted(touched.items()):
            writes = [add for add in (True, False) if (add, atom) in later.effects]
            needs = [positive for positive in (True, False) if (positive, atom) in later.needs]
            for add in writes:
                sides.unsupported[not add].clear()
                cover = sides.covered(not add, before)
                for members in (sides.writers[add], sides.unsupported[add], sides.needs[add]):
                    _drop(members, before, cover)
            for positive in needs:
                _drop(sides.needs[positive], before, sides.covered(not positive, before))
            for add in writes:
                sides.cover[add][node_id] = sides.seq
            sides.seq += 1
            for add in writes:
                sides.add(sides.writers[add], later)
                sides.add(sides.unsupported[add], later)
            for positive in needs:
                sides.add(sides.needs[positive], later)

    def _link_fluents(self, later: _Happening) -> None:
        """The edges into `later` from the last writer and readers of the fluents it uses."""
        for fluent in sorted(later.reads | later.changes):
            chain = self.fluents.setdefault(fluent, _FluentRuns())
            if chain.writer is not None:
                self._edge(chain.writer, later, _atom_text(fluent))
            if fluent in later.changes:
                for reader in chain.readers:
                    self._edge(reader, later, _atom_text(fluent))
        for fluent in later.reads - later.changes:
            self.fluents[fluent].readers.append(later)
        for fluent in later.changes:
            chain = self.fluents[fluent]
            chain.writer, chain.readers = later, []


def _drop(members: _Members, node_ids: Set[int], cover: int) -> None:
    """Remove the members inserted up to number cover and those whose node is in node_ids."""
    while members and next(iter(members.values()))[0] <= cover:
        members.popitem(last=False)
    if len(members) <= len(node_ids):
        for node_id in [n for n in members if n in node_ids]:
            del members[node_id]
    else:
        for node_id in node_ids:
            members.pop(node_id, None)


def _happenings(action: GroundAction, start: PlanNode, end: PlanNode) -> List[_Happening]:
    if not action.durative:   # instantaneous: everything happens at the start node
        literals = set(action.condition_literals("at_start"))
        reads = set(action.condition_fluents("at_start")) | action.effect_reads("at_start")
        return [_Happening(start, literals, reads, literals, reads,
                           action.effect_literals("at_start"), action.effect_fluents("at_start")),
                _Happening(end, set(), set(), set(), set(), set(), set())]
    over_all = set(action.condition_literals("over_all"))
    over_all_reads = set(action.condition_fluents("over_all"))
    duration_reads: Set[AtomKey] = set()
    for _, expression in action.duration_constraints:
        duration_reads |= expression.fluents()
    at_start = set(action.condition_literals("at_start")) | over_all
    start_reads = (set(action.condition_fluents("at_start")) | over_all_reads | duration_reads
                   | action.effect_reads("at_start"))
    at_end = set(action.condition_literals("at_end"))
    end_reads = set(action.condition_fluents("at_end")) | action.effect_reads("at_end")
    return [
        _Happening(start, at_start, start_reads, at_start, start_reads,
                   action.effect_literals("at_start"), action.effect_fluents("at_start")),
        # over-all conditions were supported at the start; at the end they are only protected
        _Happening(end, at_end, end_reads, at_end | over_all, end_reads | over_all_reads,
                   action.effect_literals("at_end"), action.effect_fluents("at_end")),
    ]


def _support(builder: "_EdgeBuilder", supporter: Optional[_Happening], happening: _Happening, own: int,
             reason: str) -> None:
    if supporter is None:
        builder.add(CONDITION, PLAN_START_ID, happening.node.node_id, reason)
    elif supporter.node.action_index != own:   # an action's own start is linked by start_end
        builder.add(CONDITION, supporter.node.node_id, happening.node.node_id, reason)


def _duration_bounds(state: State, action: GroundAction, step: PlanStep) -> Tuple[float, float]:
    """[lower, upper] of the action's duration in the state its start sees; a fixed duration
    (or one whose bound cannot be evaluated) is bounded by the planned value."""
    if not action.durative:
        return 0.0, 0.0
    constraints = dict(action.duration_constraints)
    if "=" in constraints or not constraints:
        return step.duration, step.duration

    def bound(op: str, missing: float) -> float:
        if op not in constraints:
            return missing
        try:
            return float(constraints[op].value(state))
        except Exception:   # an undefined fluent: the validated plan's choice stands in
            return step.duration

    return bound(">=", 0.0), bound("<=", math.inf)


def _duration_bounds_along(happenings: Sequence[_Happening], grounded: Sequence[GroundAction],
                           steps: Sequence[PlanStep], problem: PlanProblem) -> Dict[int, Tuple[float, float]]:
    """Walk the happenings in order on a copy of the initial state, reading each action's
    duration bounds at its start."""
    state = problem.init.copy()
    bounds: Dict[int, Tuple[float, float]] = {}
    for happening in happenings:
        index = happening.node.action_index
        action, step = grounded[index], steps[index]
        when = "at_start" if happening.node.kind == ACTION_START else "at_end"
        if when == "at_start":
            bounds[index] = _duration_bounds(state, action, step)
        if when == "at_end" and not action.durative:
            continue
        try:
            action.apply(when, state, step.duration)
        except ValueError:
            pass   # bounds after an unappliable effect fall back to the planned durations
    return bounds


class _EdgeBuilder:
    """One edge per (source, sink): a condition edge also carries the interference reasons."""

    def __init__(self) -> None:
        self.edges: Dict[Tuple[int, int], PlanEdge] = {}
        self.sources: Dict[int, Set[int]] = {}    # sink -> the sources of its edges

    def sources_of(self, sink: int) -> Set[int]:
        return self.sources.get(sink, set())

    def add(self, kind: EdgeKind, source: int, sink: int, reason: str, lower: float = 0.0,
            upper: float = math.inf) -> None:
        edge = self.edges.get((source, sink))
        if edge is None:
            edge = self.edges[(source, sink)] = PlanEdge(0, kind, source, sink, lower, upper)
            self.sources.setdefault(sink, set()).add(source)
        elif kind == CONDITION and edge.kind == INTERFERENCE:
            edge.kind = CONDITION
        if reason and reason not in edge.reasons:
            edge.reasons.append(reason)

    def finish(self) -> List[PlanEdge]:
        edges = sorted(self.edges.values(), key=lambda e: (e.source, e.sink))
        for edge_id, edge in enumerate(edges):
            edge.edge_id = edge_id
        return edges


def _atom_text(atom: Iterable[str]) -> str:
    return "(%s)" % " ".join(atom)


def _literal_text(positive: bool, atom: AtomKey) -> str:
    return _atom_text(atom) if positive else "(not %s)" % _atom_text(atom)
