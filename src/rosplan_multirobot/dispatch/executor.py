"""Simulated robots: run dispatched actions on a State, as action interfaces do on the KB.

Like ROSPlan's RPActionInterface: on accept the at-start and over-all conditions are checked
(ACTION_PRECONDITION_FALSE if not), at-start effects are applied and ACTION_ENABLED is sent; after
the realised duration the at-end conditions are checked, at-end effects applied and
ACTION_SUCCEEDED_TO_GOAL_STATE sent. An effect that breaks the over-all condition of an action
in progress makes that action fail (a robot driving through a door that is being closed).
Every such broken condition is counted as a precondition violation. A failed action undoes its
at-start literal effects (the robot stays where it was), so that a replan can continue from a
state that still says where every robot is.

Times are compared at microsecond resolution and, at one instant, ends are handled before
starts — as PDDL 2.1 planners stack an end and a start (POPF's plans rely on it).
"""
import heapq
import itertools

from . import feedback as fb
from .knowledge import start_conditions_unsatisfied


class Execution:
    __slots__ = ("item", "plan_id", "start", "end", "done")

    def __init__(self, item, plan_id, start, end):
        self.item, self.plan_id, self.start, self.end, self.done = item, plan_id, start, end, False


TIME_DIGITS = 6
END, START = 0, 1


def same_instant_or_before(a, b):
    return round(a, TIME_DIGITS) <= round(b, TIME_DIGITS)


class EventQueue:
    """Time-ordered callbacks: ends before starts at one instant, otherwise insertion order."""

    def __init__(self):
        self._heap, self._seq = [], itertools.count()

    def push(self, t, callback, rank=START):
        heapq.heappush(self._heap, (round(t, TIME_DIGITS), rank, next(self._seq), t, callback))

    def next_time(self):
        return self._heap[0][3] if self._heap else None

    def pop(self):
        return heapq.heappop(self._heap)[4]


class SimulatedRobots:
    def __init__(self, state, clock, events, realised_duration, report):
        """realised_duration(item) -> seconds; report(plan_id, action_id, status) -> None."""
        self.state = state
        self.clock = clock
        self.events = events
        self.realised_duration = realised_duration
        self.report = report
        self.running = []
        self.intervals = []          # (robot, start, end, succeeded)
        self.violations = []         # (time, text)
        self.completed = set()       # origins of actions that succeeded

    def dispatch(self, item, plan_id):
        """The sink: the message reaches the robot 'now' but is handled as a separate event."""
        self.events.push(self.clock.now(), lambda: self._accept(item, plan_id))

    def _accept(self, item, plan_id):
        now = self.clock.now()
        missing = start_conditions_unsatisfied(item.action, self.state)
        if missing:
            self._violation("action %s %s rejected: %s" % (item.step.name, " ".join(item.step.args),
                                                           ", ".join(missing)))
            self.report(plan_id, item.action_id, fb.PRECONDITION_FALSE)
            return
        duration = self.realised_duration(item)
        run = Execution(item, plan_id, now, now + duration)
        item.action.apply("at_start", self.state, item.step.duration)
        self.running.append(run)
        self.report(plan_id, item.action_id, fb.ENABLED)
        self._check_over_all(run)
        self.events.push(run.end, lambda: self._finish(run), END)

    def _finish(self, run):
        if run.done:
            return
        item, now = run.item, self.clock.now()
        self.running.remove(run)
        run.done = True
        missing = item.action.unsatisfied("at_end", self.state)
        if missing:
            self._violation("action %s at end: %s" % (item.step.name, ", ".join(missing)))
            self._undo_start(item)
            self.intervals.append((item.robot, run.start, now, False))
            self.report(run.plan_id, item.action_id, fb.FAILED)
            return
        item.action.apply("at_end", self.state, item.step.duration)
        self.intervals.append((item.robot, run.start, now, True))
        self.completed.add(item.origin)
        self.report(run.plan_id, item.action_id, fb.SUCCEEDED)
        self._check_over_all(run)

    def _check_over_all(self, changed_by):
        for run in list(self.running):
            if run is changed_by:
                continue
            missing = run.item.action.unsatisfied("over_all", self.state)
            if missing:
                self._violation("action %s over all broken by %s: %s" % (
                    run.item.step.name, changed_by.item.step.name, ", ".join(missing)))
                self.running.remove(run)
                run.done = True
                self._undo_start(run.item)
                self.intervals.append((run.item.robot, run.start, self.clock.now(), False))
                self.report(run.plan_id, run.item.action_id, fb.FAILED)

    def _undo_start(self, item):
        for add, atom in item.action.effect_literals("at_start"):
            if add:
                self.state.facts.discard(atom)
            else:
                self.state.facts.add(atom)

    def _violation(self, text):
        self.violations.append((self.clock.now(), text))
