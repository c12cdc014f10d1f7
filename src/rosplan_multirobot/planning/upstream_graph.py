"""The plan graph ROSPlan master's pddl_esterel_plan_parser builds, for the EsterelPlan that
node type publishes (upstream compatibility: its ParsingInterfaceTests count master's edges).

This project's own graph (planning/graph.py) leaves out implied orderings and orders numeric
fluents; master's construction does neither, so its graph has more edges on propositional plans
and misses the orderings numeric effects need. The rules, as master's parser applies them:

* nodes: 0 the plan start, then 2i+1 / 2i+2 the start / end of action i (named
  ``<action>_start`` / ``<action>_end``);
* the happenings are walked in planned time (start time, start + duration), ties in node-id
  order, unrounded;
* an end node first gets its ``start_end`` edge, bounds [duration, duration];
* each condition of a happening (a start: at-start and over-all conditions, an end: at-end
  conditions) gets one ``condition`` edge from the latest earlier happening whose effects make
  it true (or, negative, false), the action's own start included; a condition no earlier
  happening gives is left to the initial state (no edge);
* ``interference`` edges come from every earlier happening whose conditions the current one's
  effects undo (a start's at-start conditions; an end's at-end and over-all conditions) or whose
  effects conflict with the current one's (an add against a delete of the same atom);
* a happening with no condition or interference edge gets a ``condition`` edge from the plan
  start (the start_end edge does not count: an end supported by nothing gets one too);
* one edge per (source, sink): a second one widens nothing, it only raises the lower bound to
  the larger and lowers the upper bound to the smaller, keeping the first edge's kind and id;
  a bound of 0 becomes 0.001, an open upper bound is the largest double; edge ids in creation
  order, named ``edge_<id>``.

Conditions and effects are master's knowledge-base view of an operator: atoms in conjunctions
(a negation flips their sign), nothing of disjunctions, implications, equalities or numeric
comparisons and effects; an instantaneous action's conditions and effects all belong to its
start node, its end node has none. Timed initial literals (master's TIL edges, bounded by
epsilon_time) are left out: this project's knowledge base holds none.
"""
import sys
from dataclasses import dataclass
from typing import Dict, FrozenSet, List, Sequence, Set, Tuple

from rosplan_multirobot.pddl import Domain, GroundAction, PlanStep, ground_action
from rosplan_multirobot.pddl.grounding import HasObjects
from rosplan_multirobot.pddl.model import And, Atom, Condition, Not, When
from rosplan_multirobot.pddl.state import AtomKey

from .graph import (
    ACTION_END,
    ACTION_START,
    CONDITION,
    INTERFERENCE,
    PLAN_START,
    PLAN_START_ID,
    START_END,
    EdgeKind,
    PlanEdge,
    PlanGraph,
    PlanNode,
    end_node_id,
    start_node_id,
)

# master's separation for a bound of 0, and its open upper bound (std::numeric_limits<double>::max())
EPSILON_BOUND = 0.001
OPEN_UPPER = sys.float_info.max
# the parser's bound (~max_plan_actions is 10,000): 40 edges an action on average
MAX_EDGES = 400_000


class UpstreamEdge(PlanEdge):
    """A PlanEdge named as master's parser names its edges."""

    @property
    def name(self) -> str:
        return "edge_%d" % self.edge_id


@dataclass(frozen=True)
class HappeningLiterals:
    """What master's parser reads of one node: the atoms its conditions need true / false and
    its effects add / delete. A start node's ``protected`` are its action's at-start conditions,
    an end node's its at-end and over-all ones (what a later effect must not undo)."""
    needs_true: Tuple[AtomKey, ...] = ()
    needs_false: Tuple[AtomKey, ...] = ()
    protected_true: Tuple[AtomKey, ...] = ()
    protected_false: Tuple[AtomKey, ...] = ()
    adds: FrozenSet[AtomKey] = frozenset()
    deletes: FrozenSet[AtomKey] = frozenset()

    def undoes(self, true: Sequence[AtomKey], false: Sequence[AtomKey]) -> bool:
        """True when these effects make one of `true` false or one of `false` true."""
        return any(atom in self.deletes for atom in true) or any(atom in self.adds for atom in false)


def condition_atoms(condition: Condition) -> Tuple[List[AtomKey], List[AtomKey]]:
    """(atoms needed true, atoms needed false) of a ground condition, in the order written:
    conjunctions and negations only, as master's operator visitor reads a precondition."""
    true: List[AtomKey] = []
    false: List[AtomKey] = []

    def visit(part: Condition, positive: bool) -> None:
        if isinstance(part, Atom):
            (true if positive else false).append(part.atom)
        elif isinstance(part, Not):
            visit(part.part, not positive)
        elif isinstance(part, And):
            for sub in part.parts:
                visit(sub, positive)

    visit(condition, True)
    return true, false


def _effects(action: GroundAction, when: When) -> Tuple[FrozenSet[AtomKey], FrozenSet[AtomKey]]:
    adds: Set[AtomKey] = set()
    deletes: Set[AtomKey] = set()
    for effect, atom in action.effect_literals(when):
        (adds if effect else deletes).add(atom)
    return frozenset(adds), frozenset(deletes)


def happening_literals(action: GroundAction) -> Tuple[HappeningLiterals, HappeningLiterals]:
    """The start node's and the end node's literals of a ground action."""
    start_true, start_false = condition_atoms(action.conditions[When.AT_START])
    adds, deletes = _effects(action, When.AT_START)
    if not action.durative:
        return (HappeningLiterals(tuple(start_true), tuple(start_false), tuple(start_true),
                                  tuple(start_false), adds, deletes),
                HappeningLiterals())
    all_true, all_false = condition_atoms(action.conditions[When.OVER_ALL])
    end_true, end_false = condition_atoms(action.conditions[When.AT_END])
    end_adds, end_deletes = _effects(action, When.AT_END)
    return (HappeningLiterals(tuple(start_true + all_true), tuple(start_false + all_false),
                              tuple(start_true), tuple(start_false), adds, deletes),
            HappeningLiterals(tuple(end_true), tuple(end_false), tuple(end_true + all_true),
                              tuple(end_false + all_false), end_adds, end_deletes))


class _Edges:
    """Master's makeEdge: one edge per (source, sink), created in order."""

    def __init__(self) -> None:
        self.edges: List[PlanEdge] = []
        self.by_ends: Dict[Tuple[int, int], PlanEdge] = {}

    def add(self, kind: EdgeKind, source: int, sink: int, lower: float = 0.0,
            upper: float = OPEN_UPPER) -> None:
        lower = lower or EPSILON_BOUND
        upper = upper or EPSILON_BOUND
        edge = self.by_ends.get((source, sink))
        if edge is not None:
            edge.lower, edge.upper = max(edge.lower, lower), min(edge.upper, upper)
            return
        edge = UpstreamEdge(len(self.edges), kind, source, sink, lower, upper)
        self.edges.append(edge)
        self.by_ends[(source, sink)] = edge


class _Walk:
    """Master scans every earlier node for each node (quadratic); the same answers come from
    indexes kept along the walk: the latest adder / deleter of each atom, and per atom the walk
    positions of the nodes an add (`true_side`) or a delete (`false_side`) of it interferes with."""

    def __init__(self, edges: _Edges, order: Sequence[int]) -> None:
        self.edges, self.order = edges, order
        self.latest: Dict[bool, Dict[AtomKey, int]] = {True: {}, False: {}}
        self.true_side: Dict[AtomKey, List[int]] = {}
        self.false_side: Dict[AtomKey, List[int]] = {}

    def link(self, node_id: int, here: HappeningLiterals) -> bool:
        """The condition and interference edges into node_id; True if any."""
        linked = False
        # from the latest earlier supporter of each condition
        for positive, atoms in ((True, here.needs_true), (False, here.needs_false)):
            for atom in atoms:
                source = self.latest[positive].get(atom)
                if source is not None:
                    self.edges.add(CONDITION, source, node_id)
                    linked = True
        # from every earlier node this one threatens, latest first
        threatened: Set[int] = set()
        for atom in here.deletes:
            threatened.update(self.true_side.get(atom, ()))
        for atom in here.adds:
            threatened.update(self.false_side.get(atom, ()))
        for earlier in sorted(threatened, reverse=True):
            self.edges.add(INTERFERENCE, self.order[earlier], node_id)
            linked = True
        return linked

    def record(self, position: int, node_id: int, here: HappeningLiterals) -> None:
        for atom in here.adds:
            self.latest[True][atom] = node_id
        for atom in here.deletes:
            self.latest[False][atom] = node_id
        for atom in set(here.protected_true) | here.adds:
            self.true_side.setdefault(atom, []).append(position)
        for atom in set(here.protected_false) | here.deletes:
            self.false_side.setdefault(atom, []).append(position)


def build_upstream_plan_graph(domain: Domain, problem: HasObjects, steps: Sequence[PlanStep],
                              max_edges: int = MAX_EDGES) -> PlanGraph:
    """Master's EsterelPlan graph of `steps` (in plan order: action i is steps[i]). A ValueError
    when a step does not fit the domain (GroundActionError) or the graph would have more than
    max_edges edges (master's graph grows with the square of a plan repeating one action)."""
    nodes = [PlanNode(PLAN_START_ID, PLAN_START, -1, 0.0, "plan_start")]
    literals: Dict[int, HappeningLiterals] = {PLAN_START_ID: HappeningLiterals()}
    for index, step in enumerate(steps):
        start, end = happening_literals(ground_action(domain, problem, step.name, step.args))
        nodes.append(PlanNode(start_node_id(index), ACTION_START, index, step.start, step.name + "_start"))
        nodes.append(PlanNode(end_node_id(index), ACTION_END, index, step.start + step.duration,
                              step.name + "_end"))
        literals[start_node_id(index)], literals[end_node_id(index)] = start, end
    # sorted() is stable: equal times keep node-id order, as master's multimap keeps insertion order
    order = [node.node_id for node in sorted(nodes, key=lambda node: node.time)]
    edges = _Edges()
    walk = _Walk(edges, order)
    for position, node_id in enumerate(order):
        node, here = nodes[node_id], literals[node_id]
        if node.kind != PLAN_START:
            if node.kind == ACTION_END:
                duration = steps[node.action_index].duration
                edges.add(START_END, node_id - 1, node_id, duration, duration)
            if not walk.link(node_id, here):
                edges.add(CONDITION, PLAN_START_ID, node_id)
            if len(edges.edges) > max_edges:
                raise ValueError("master's esterel plan graph of these %d actions has more than %d "
                                 "edges (every pair of interfering happenings gets one)"
                                 % (len(steps), max_edges))
        walk.record(position, node_id, here)
    return PlanGraph(list(steps), nodes, edges.edges)
