"""The dispatch latency of a plan: from the arrival of a robot's success to the dispatch of that
robot's next action, on one clock (the dispatcher's).

The next action may go out before the success arrives: an action interface writes the at-end
effects to the knowledge base before it answers, and the dispatcher may read them first (its
knowledge base's status/update, then a tick). Such a pair counts with a negative latency: the
robot did not wait for the dispatcher.
"""
from typing import Dict, List, Optional, Sequence

from ..stats import nearest_rank
from .plan import PlanItem


class NextDispatchLatency:
    """Pairs each action of a robot with the robot's next action in the plan's order and keeps
    dispatch(next) - success(previous) once both have happened."""

    def __init__(self, items: Sequence[PlanItem]) -> None:
        self.next_of: Dict[int, int] = {}
        self.previous_of: Dict[int, int] = {}
        self._last: Dict[str, int] = {}     # robot -> its last action so far
        self.add(items)
        self.succeeded: Dict[int, float] = {}      # action id -> when its success arrived
        self.dispatched: Dict[int, float] = {}     # action id -> when it was dispatched
        self.seconds: List[float] = []

    def add(self, items: Sequence[PlanItem]) -> None:
        """More actions of the plan (a spliced plan's), after those already known."""
        for item in items:
            robot = item.robot
            if robot is None:
                continue
            if robot in self._last:
                self.next_of[self._last[robot]] = item.action_id
                self.previous_of[item.action_id] = self._last[robot]
            self._last[robot] = item.action_id

    def success(self, action_id: int, now: float) -> None:
        if action_id in self.succeeded:
            return
        self.succeeded[action_id] = now
        after = self.next_of.get(action_id)
        if after is not None and after in self.dispatched:
            self.seconds.append(self.dispatched[after] - now)

    def dispatch(self, action_id: int, now: float) -> None:
        if action_id in self.dispatched:
            return
        self.dispatched[action_id] = now
        before = self.previous_of.get(action_id)
        if before is not None and before in self.succeeded:
            self.seconds.append(now - self.succeeded[before])

    def text(self) -> Optional[str]:
        """One log line (bench/fleet_live.py reads it), None before any pair is complete."""
        if not self.seconds:
            return None
        ordered = sorted(self.seconds)
        p95 = nearest_rank(ordered, 0.95)
        early = sum(1 for s in ordered if s < 0)
        return ("%d dispatches after their robot's success, latency from its arrival %.1f ms mean, "
                "%.1f ms p95, %.1f ms max (%d dispatched before the success arrived)"
                % (len(ordered), 1000.0 * sum(ordered) / len(ordered), 1000.0 * p95,
                   1000.0 * ordered[-1], early))
