"""Dispatch policies: which waiting action goes next, and what time means for each mode.

Each policy answers `next_ready(d, now)` — one item to dispatch now, or None — and is asked again
after every dispatch; `wakeup(d)` is the next time at which time alone could change its answer.
`d` is what a policy may read of the dispatcher running it (DispatchView): the policies sit below
dispatcher.py, which builds one by mode and implements the view.
"""
from __future__ import annotations

from typing import Dict, List, Optional, Protocol, Sequence, Type

from ..pddl import State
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
    """The multirobot supervisor: walk the list in order, never skip ahead, never wait for a clock.

    The next action goes when (a) its at-start (and over-all) conditions hold in the knowledge
    base and (b) none of its effects negates a condition of an action still executing; (c) holds
    by construction because only the first waiting action is ever considered.
    """
    checks_conditions = True
    uses_timeouts = True

    def next_ready(self, d: DispatchView, now: float) -> Optional[PlanItem]:
        item = d.first_waiting()
        if item is None:
            return None
        if not start_conditions_hold(item.action, d.state()):
            return None
        if d.conflict(item):
            return None
        return item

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


def make_policy(mode: str, precedences: Optional[Sequence[Precedence]] = None) -> Policy:
    if mode not in MODES:
        raise ValueError("unknown dispatch mode %r (one of: %s)" % (mode, ", ".join(MODES)))
    if mode == "graph":
        if precedences is None:
            raise ValueError("dispatch mode 'graph' needs the plan graph")
        return GraphPolicy(precedences)
    return MODES[mode]()

