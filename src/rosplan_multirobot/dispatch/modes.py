"""Dispatch policies: which waiting action goes next, and what time means for each mode.

Each policy answers `next_ready(d, now)` — one item to dispatch now, or None — and is asked again
after every dispatch; `wakeup(d)` is the next time at which time alone could change its answer.
`d` is what a policy may read of the dispatcher running it (DispatchView): the policies sit below
dispatcher.py, which builds one by mode and implements the view.
"""
from __future__ import annotations

from typing import Dict, FrozenSet, List, Optional, Protocol, Sequence, Set, Tuple, Type

from ..pddl import State
from ..planning.graph import PlanGraph
from .knowledge import start_conditions_hold
from .plan import ActionEvent, ActionRecord, ActionStatus, PlanItem, Precedence


class DispatchView(Protocol):
    """The dispatcher's books as a policy reads them (dispatcher.PlanDispatcher implements it)."""

    @property
    def records(self) -> Sequence[ActionRecord]: ...    # by action id

    def state(self) -> State: ...                       # the knowledge base's, cached per step

    def waiting_items(self) -> List[PlanItem]: ...

    def first_waiting(self) -> Optional[PlanItem]: ...

    def active_items(self) -> List[PlanItem]: ...

    def planned_start(self, item: PlanItem) -> float: ...

    def late_deadline(self, item: PlanItem) -> float: ...

    def earliest_timeout(self) -> Optional[float]: ...

    def conflict(self, candidate: PlanItem) -> str: ...

    def why_not(self, item: PlanItem) -> str: ...


class Policy:
    checks_conditions = False   # does the dispatcher itself refuse actions whose conditions are false?
    uses_timeouts = False       # per-action timeout = planned duration x action_timeout_factor
    fails_when_late = False

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        raise NotImplementedError

    def wakeup(self, d: DispatchView) -> Optional[float]:
        return None

    def blocked_reason(self, d: DispatchView) -> str:
        return ""


class ConcurrentOnCompletion(Policy):
    """ROSPlan dispatch_concurrent && dispatch_on_completion: everything is sent at once."""

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        return d.first_waiting()


class SequentialOnCompletion(Policy):
    """!concurrent && on_completion: one at a time, the next when the previous has completed."""

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        return _one_at_a_time(d)


def _one_at_a_time(d: DispatchView) -> Optional[PlanItem]:
    """The first waiting item when no action is active, else None."""
    item = d.first_waiting()
    if item is None or d.active_items():
        return None
    return item


class SequentialTimed(Policy):
    """!concurrent && !on_completion: one at a time, and never before its planned start."""

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        item = _one_at_a_time(d)
        if item is None or now + 1e-9 < d.planned_start(item):
            return None
        return item

    def wakeup(self, d: DispatchView) -> Optional[float]:
        item = d.first_waiting()
        if item is None or d.active_items():
            return None
        return d.planned_start(item)


class ConcurrentTimed(Policy):
    """concurrent && !on_completion: each action exactly at its planned start, whatever happened.

    An action still running `late_tolerance` after its planned end breaks the plan (replan); an
    action that finishes early gains nothing, the next one still waits for its planned start.
    """
    fails_when_late = True

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        item = d.first_waiting()
        if item is None or now + 1e-9 < d.planned_start(item):
            return None
        return item

    def wakeup(self, d: DispatchView) -> Optional[float]:
        times: List[float] = []
        item = d.first_waiting()
        if item is not None:
            times.append(d.planned_start(item))
        times.extend(d.late_deadline(i) for i in d.active_items())
        return min(times) if times else None


class MultiRobot(Policy):
    """The multirobot supervisor: the plan's actions in its order, never waiting for a clock.

    An action goes when (a) its at-start (and over-all) conditions hold in the knowledge base,
    (b) none of its effects negates a condition of an action still executing, and (c) no action
    before it in the plan that the plan graph orders before it (a causal link, a threat, or an
    ordering through other actions) is still waiting. Actions the graph leaves unordered may
    run in either order, so a robot's next action goes as soon as its own predecessor has
    succeeded, not when every robot listed before it has (with 50 robots that wait averaged
    1.8 s, p95 6 s). Without a plan graph every earlier action counts as ordered before it:
    only the first waiting action is considered.
    """
    checks_conditions = True
    uses_timeouts = True

    def __init__(self, graph: Optional[PlanGraph] = None) -> None:
        self.graph = graph
        self._out: Dict[int, List[int]] = {}         # node id -> the nodes its edges lead to
        self._nodes: Dict[int, List[int]] = {}       # action index -> its node ids
        if graph is not None:
            for edge in graph.edges:
                self._out.setdefault(edge.source, []).append(edge.sink)
            for node in graph.nodes:
                if node.action_index >= 0:
                    self._nodes.setdefault(node.action_index, []).append(node.node_id)
        # (count of waiting items, the ids of those held back) after a walk of all of them:
        # items only ever leave WAITING, so an unchanged count means an unchanged answer
        self._held: Tuple[int, FrozenSet[int]] = (-1, frozenset())

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        waiting = d.waiting_items()
        if not waiting:
            return None
        if self.graph is None:
            return waiting[0] if self._may_start(d, waiting[0]) else None
        if self._held[0] == len(waiting):
            held = self._held[1]
            return next((item for item in waiting
                         if item.action_id not in held and self._may_start(d, item)), None)
        return self._walk(d, waiting)

    def _walk(self, d: DispatchView, waiting: Sequence[PlanItem]) -> Optional[PlanItem]:
        """The first waiting item, in the plan's order, that no earlier waiting item reaches in
        the plan graph (through either of its happenings) and that may start; the walk also
        finds which items are held back, kept when it went through all of them. Earlier means
        in the plan's order: the first waiting item is never held back, so no two items can
        hold each other back."""
        reached: Set[int] = set()       # the nodes the items walked so far reach
        held: Set[int] = set()
        for item in waiting:
            own = self._nodes.get(item.action_id, ())
            if any(node in reached for node in own):
                held.add(item.action_id)
            elif self._may_start(d, item):
                return item
            frontier = [node for node in own if node not in reached]
            reached.update(frontier)
            while frontier:
                for sink in self._out.get(frontier.pop(), ()):
                    if sink not in reached:
                        reached.add(sink)
                        frontier.append(sink)
        self._held = (len(waiting), frozenset(held))
        return None

    @staticmethod
    def _may_start(d: DispatchView, item: PlanItem) -> bool:
        return start_conditions_hold(item.action, d.state()) and not d.conflict(item)

    def blocked_reason(self, d: DispatchView) -> str:
        item = d.first_waiting()
        return d.why_not(item) if item is not None else ""

    def wakeup(self, d: DispatchView) -> Optional[float]:
        return d.earliest_timeout()


class GraphPolicy(Policy):
    """Dispatch from the plan's partial order (an EsterelPlan), in any order the edges allow.

    An action starts when every incoming condition and interference edge is satisfied (a start
    node counts once the source action has been accepted, an end node once it has succeeded) and
    its at-start conditions hold.
    """
    checks_conditions = True
    uses_timeouts = True

    def __init__(self, precedences: Sequence[Precedence]) -> None:
        self.incoming: Dict[int, List[Precedence]] = {}
        for p in precedences:
            self.incoming.setdefault(p.sink, []).append(p)

    def edges_satisfied(self, d: DispatchView, item: PlanItem) -> bool:
        for p in self.incoming.get(item.action_id, ()):
            rec = d.records[p.source]
            if p.source_event == ActionEvent.END and rec.status != ActionStatus.DONE:
                return False
            if p.source_event == ActionEvent.START and rec.enable_time is None:
                return False
        return True

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        state = d.state()
        for item in d.waiting_items():
            if self.edges_satisfied(d, item) and start_conditions_hold(item.action, state):
                return item
        return None

    def blocked_reason(self, d: DispatchView) -> str:
        for item in d.waiting_items():
            if not self.edges_satisfied(d, item):
                continue
            return d.why_not(item)
        return "waiting for plan-graph edges"

    def wakeup(self, d: DispatchView) -> Optional[float]:
        return d.earliest_timeout()


MODES: Dict[str, Type[Policy]] = {
    "concurrent_on_completion": ConcurrentOnCompletion,
    "sequential_on_completion": SequentialOnCompletion,
    "sequential_timed": SequentialTimed,
    "concurrent_timed": ConcurrentTimed,
    "multirobot": MultiRobot,
    "graph": GraphPolicy,
}


def make_policy(mode: str, precedences: Optional[Sequence[Precedence]] = None,
                graph: Optional[PlanGraph] = None) -> Policy:
    """The policy of `mode`; graph mode needs the precedences, multirobot reads the plan graph
    (when there is one) to let unordered actions overtake each other."""
    if mode not in MODES:
        raise ValueError("unknown dispatch mode %r (one of: %s)" % (mode, ", ".join(MODES)))
    if mode == "graph":
        if precedences is None:
            raise ValueError("dispatch mode 'graph' needs the plan graph")
        return GraphPolicy(precedences)
    if mode == "multirobot":
        return MultiRobot(graph)
    return MODES[mode]()

