"""Simulated robots: run dispatched actions on a State, through the same action lifecycle as the
live action interfaces (rosplan_multirobot.actions.lifecycle).

On accept the at-start and over-all conditions are checked (ACTION_PRECONDITION_FALSE if not), the
at-start effects applied and ACTION_ENABLED sent; after the realised duration the at-end and
over-all conditions are checked, the at-end effects applied and ACTION_SUCCEEDED_TO_GOAL_STATE
sent. An effect that breaks the over-all condition of an action in progress makes that action
fail (a robot driving through a door that is being closed); a cancel_action ends an action at
once. Every such broken condition is counted as a precondition violation. A failed or cancelled
action undoes exactly what its at-start effects changed (the robot stays where it was), so that a
replan continues from a state that still says where every robot is.

Times are compared at microsecond resolution and, at one instant, ends are handled before
starts — as PDDL 2.1 planners stack an end and a start (POPF's plans rely on it).
"""
import heapq
import itertools
from typing import Callable, List, Optional, Set, Tuple

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.actions.lifecycle import (
    ActionLifecycle,
    Dispatch,
    Goal,
    GroundActionModel,
    StateStore,
    Verdict,
)
from rosplan_multirobot.pddl import State

from .clock import Clock
from .plan import PlanItem


class Execution:
    __slots__ = ("item", "plan_id", "start", "end", "done", "goal", "model")

    def __init__(self, item: PlanItem, plan_id: int, start: float, end: float, goal: Goal,
                 model: GroundActionModel) -> None:
        self.item, self.plan_id, self.start, self.end, self.done = item, plan_id, start, end, False
        self.goal, self.model = goal, model


TIME_DIGITS = 6
END, START = 0, 1

Event = Callable[[], None]
Report = Callable[[int, int, fb.Feedback], None]       # (plan_id, action_id, status)
Interval = Tuple[Optional[str], float, float, bool]    # (robot, start, end, succeeded)


def same_instant_or_before(a: float, b: float) -> bool:
    return round(a, TIME_DIGITS) <= round(b, TIME_DIGITS)


class EventQueue:
    """Time-ordered callbacks: ends before starts at one instant, otherwise insertion order."""

    def __init__(self) -> None:
        self._heap: List[Tuple[float, int, int, float, Event]] = []
        self._seq = itertools.count()

    def push(self, t: float, callback: Event, rank: int = START) -> None:
        heapq.heappush(self._heap, (round(t, TIME_DIGITS), rank, next(self._seq), t, callback))

    def next_time(self) -> Optional[float]:
        return self._heap[0][3] if self._heap else None

    def pop(self) -> Event:
        return heapq.heappop(self._heap)[4]


class SimulatedRobots:
    def __init__(self, state: State, clock: Clock, events: EventQueue,
                 realised_duration: Callable[[PlanItem], float], report: Report) -> None:
        """realised_duration(item) -> seconds; report(plan_id, action_id, status) -> None."""
        self.state = state
        self.clock = clock
        self.events = events
        self.realised_duration = realised_duration
        self.report = report
        self.lifecycle = ActionLifecycle(StateStore(state))   # the whole fleet, every action
        self.running: List[Execution] = []
        self.intervals: List[Interval] = []
        self.violations: List[Tuple[float, str]] = []   # (time, text)
        self.completed: Set[object] = set()             # origins of actions that succeeded

    def dispatch(self, item: PlanItem, plan_id: int) -> None:
        """The sink: the message reaches the robot 'now' but is handled as a separate event."""
        self.events.push(self.clock.now(), lambda: self._accept(item, plan_id))

    def cancel(self, item: PlanItem, plan_id: int) -> None:
        """The cancel sink: cancel_action reaches the robot 'now', as a separate event."""
        self.events.push(self.clock.now(), lambda: self._cancel(item, plan_id))

    def _accept(self, item: PlanItem, plan_id: int) -> None:
        now = self.clock.now()
        dispatch = Dispatch(plan_id, item.action_id, item.step.name,
                            tuple((str(i), a) for i, a in enumerate(item.step.args)),
                            item.step.duration, item.step.start)
        decision = self.lifecycle.on_dispatch(dispatch, None)
        if decision.verdict != Verdict.ACCEPTED or decision.goal is None:
            return
        model = GroundActionModel(item.action, item.step.duration)
        outcome = self.lifecycle.start(decision.goal, model)
        if outcome.status == fb.PRECONDITION_FALSE:
            self._violation("action %s %s rejected: %s" % (item.step.name, " ".join(item.step.args),
                                                           outcome.reason))
        if outcome.status != fb.ENABLED:
            self.report(plan_id, item.action_id, outcome.status)
            return
        run = Execution(item, plan_id, now, now + self.realised_duration(item), decision.goal, model)
        self.running.append(run)
        self.report(plan_id, item.action_id, fb.ENABLED)
        self._check_over_all(run)
        self.events.push(run.end, lambda: self._finish(run), END)

    def _finish(self, run: Execution) -> None:
        if run.done:
            return
        item, now = run.item, self.clock.now()
        self._end(run)
        outcome = self.lifecycle.finish(run.goal, run.model, True)
        if outcome.status != fb.SUCCEEDED:
            self._violation("action %s at end: %s" % (item.step.name, outcome.reason))
            self.intervals.append((item.robot, run.start, now, False))
            self.report(run.plan_id, item.action_id, fb.FAILED)
            return
        self.intervals.append((item.robot, run.start, now, True))
        self.completed.add(item.origin)
        self.report(run.plan_id, item.action_id, fb.SUCCEEDED)
        self._check_over_all(run)

    def _cancel(self, item: PlanItem, plan_id: int) -> None:
        for goal in self.lifecycle.on_cancel(plan_id, item.action_id):
            run = next((r for r in self.running if r.goal is goal), None)
            if run is None:
                continue
            self._end(run)
            self.lifecycle.finish(goal, run.model, False, "cancelled")
            self.intervals.append((run.item.robot, run.start, self.clock.now(), False))
            self.report(run.plan_id, run.item.action_id, fb.FAILED)

    def _end(self, run: Execution) -> None:
        self.running.remove(run)
        run.done = True

    def _check_over_all(self, changed_by: Execution) -> None:
        for run in list(self.running):
            if run is changed_by:
                continue
            missing = run.item.action.unsatisfied("over_all", self.state)
            if missing:
                self._violation("action %s over all broken by %s: %s" % (
                    run.item.step.name, changed_by.item.step.name, ", ".join(missing)))
                self._end(run)
                self.lifecycle.finish(run.goal, run.model, False, "over-all condition broken")
                self.intervals.append((run.item.robot, run.start, self.clock.now(), False))
                self.report(run.plan_id, run.item.action_id, fb.FAILED)

    def _violation(self, text: str) -> None:
        self.violations.append((self.clock.now(), text))
