"""The plan dispatcher core: event driven, no ROS, time from an injected clock.

Calls in: start(), feedback(action_id, status), tick(), cancel(). Calls out: sink(item) for each
dispatched action; with cancel_sink, cancel_sink(item) for every action still running when the
plan fails, times out or is cancelled (upstream ROSPlan's cancel_action), after which the plan
ends at once: the caller waits for the cancelled actions' feedback (ActionLedger) before it
replans. Without cancel_sink a failed plan ends when its running actions have ended by themselves. The mode's policy decides what goes when; this class keeps the books (what is
waiting, executing, done), handles feedback, timeouts and lateness, and decides the outcome.
"""
import logging

from . import feedback as fb
from .interference import negated_condition
from .knowledge import start_conditions_unsatisfied
from .modes import make_policy
from .plan import ActionRecord

RUNNING, SUCCEEDED, FAILED, CANCELLED = "running", "succeeded", "failed", "cancelled"
ACTIVE = ("dispatched", "executing")


class PlanDispatcher:
    def __init__(self, items, mode, knowledge, sink, clock, precedences=None, goal=None,
                 late_tolerance=1.0, action_timeout_factor=2.0, min_timeout=1.0, plan_id=0,
                 log=None, cancel_sink=None):
        self.items = list(items)
        self.mode = mode
        self.policy = make_policy(mode, precedences)
        self.knowledge = knowledge
        self.sink = sink
        self.cancel_sink = cancel_sink
        self.cancelled_ids = []     # actions cancel_sink was called for, in order
        self.clock = clock
        self.goal = goal
        self.late_tolerance = late_tolerance
        self.action_timeout_factor = action_timeout_factor
        self.min_timeout = min_timeout
        self.plan_id = plan_id
        self.log = log or logging.getLogger(__name__)
        self.records = [ActionRecord() for _ in self.items]
        self.outcome = RUNNING
        self.failure = ""           # why the plan failed: 'action_failed: ...', 'timeout: ...'
        self.failure_kind = ""      # action_failed, precondition_false, timeout, late, dead_end
        self.stopping = False       # failed: dispatch nothing more, wait for active actions
        self.start_time = None
        self.goal_achieved = False
        self._state = None

    # ------------------------------------------------------------ queries used by the policies
    def state(self):
        if self._state is None:
            self._state = self.knowledge.state()
        return self._state

    def planned_start(self, item):
        return self.start_time + item.step.start

    def late_deadline(self, item):
        rec = self.records[item.action_id]
        return rec.dispatch_time + item.step.duration + self.late_tolerance

    def timeout_deadline(self, item):
        """When an active item times out; None when timeouts are off (factor None)."""
        if self.action_timeout_factor is None:
            return None
        rec = self.records[item.action_id]
        return rec.dispatch_time + max(item.step.duration * self.action_timeout_factor,
                                       self.min_timeout)

    def earliest_timeout(self):
        times = [t for t in map(self.timeout_deadline, self.active_items()) if t is not None]
        return min(times) if times else None

    def waiting_items(self):
        return [i for i in self.items if self.records[i.action_id].status == "waiting"]

    def first_waiting(self):
        for item in self.items:
            if self.records[item.action_id].status == "waiting":
                return item
        return None

    def active_items(self):
        return [i for i in self.items if self.records[i.action_id].status in ACTIVE]

    def conflict(self, candidate):
        """Why candidate may not start now because of an active action (seed check (b)), or ''."""
        for item in self.active_items():
            started = self.records[item.action_id].enable_time is not None
            broken = negated_condition(candidate.action, item.action, started)
            if broken:
                return "%s: would break action %d (%s)" % (broken, item.action_id, item.step.name)
        return ""

    def why_not(self, item):
        missing = start_conditions_unsatisfied(item.action, self.state())
        if missing:
            return "action %d: false condition %s" % (item.action_id, ", ".join(missing))
        return self.conflict(item)

    # ------------------------------------------------------------ calls in
    def start(self):
        self.start_time = self.clock.now()
        self.log.info("dispatching plan %d: %d actions, mode %s",
                      self.plan_id, len(self.items), self.mode)
        self._step()

    def cancel(self):
        if self.outcome == RUNNING:
            self.outcome, self.failure, self.failure_kind = CANCELLED, "cancelled", "cancelled"
            self.log.info("plan %d: dispatch cancelled", self.plan_id)
            self._cancel_running()

    @property
    def finished(self):
        return self.outcome != RUNNING

    def feedback(self, action_id, status, plan_id=None):
        """Handle one ActionFeedback; returns False (and logs why) when it is ignored."""
        if self.finished:
            return False
        if plan_id is not None and plan_id != self.plan_id:
            self.log.info("ignoring feedback for plan %s (dispatching plan %d)", plan_id, self.plan_id)
            return False
        code = fb.status_code(status)
        if not 0 <= action_id < len(self.records) or code is None:
            self.log.warning("ignoring feedback %r for unknown action %r", status, action_id)
            return False
        rec, item = self.records[action_id], self.items[action_id]
        now = self.clock.now()
        if rec.status not in ACTIVE or (code == fb.ENABLED and rec.enable_time is not None):
            self.log.warning("ignoring duplicate or late %s for action %d (%s)",
                             fb.NAMES[code], action_id, rec.status)
            return False
        self._state = None
        if code == fb.ENABLED:
            rec.enable_time, rec.status = now, "executing"
        elif code == fb.SUCCEEDED:
            if rec.enable_time is None:
                rec.enable_time = now
            rec.status, rec.end_time = "done", now
        else:
            kind = "precondition_false" if code == fb.PRECONDITION_FALSE else "action_failed"
            rec.status, rec.end_time, rec.reason = "failed", now, fb.NAMES[code]
            self._fail(kind, "action %d (%s %s): %s" % (action_id, item.step.name,
                                                        " ".join(item.step.args), fb.NAMES[code]))
        self._step()
        return True

    def tick(self):
        """Let time pass: planned starts, lateness and timeouts; re-read the knowledge."""
        if self.finished:
            return
        self._state = None
        now = self.clock.now()
        for item in self.active_items():
            rec = self.records[item.action_id]
            if rec.status not in ACTIVE:    # cancelled by a failure earlier in this loop
                continue
            deadline = self.timeout_deadline(item) if self.policy.uses_timeouts else None
            if deadline is not None and now >= deadline - 1e-9:
                rec.status, rec.end_time, rec.reason = "timed_out", now, "timeout"
                self._fail("timeout", "action %d (%s) still running after %.1f s"
                           % (item.action_id, item.step.name, now - rec.dispatch_time))
            elif (self.policy.fails_when_late and not self.stopping
                  and now >= self.late_deadline(item) - 1e-9):
                self._fail("late", "action %d (%s) late: planned %.3f s, running %.3f s"
                           % (item.action_id, item.step.name, item.step.duration,
                              now - rec.dispatch_time))
        self._step()

    def next_wakeup(self):
        """When tick() should next be called if no feedback arrives (None: only on feedback)."""
        if self.finished:
            return None
        times = []
        if self.policy.uses_timeouts:
            t = self.earliest_timeout()
            if t is not None:
                times.append(t)
        if not self.stopping:
            t = self.policy.wakeup(self)
            if t is not None:
                times.append(t)
        return min(times) if times else None

    # ------------------------------------------------------------ internals
    def _fail(self, kind, why):
        if not self.stopping:
            self.stopping, self.failure_kind, self.failure = True, kind, "%s: %s" % (kind, why)
            self.log.warning("plan %d failed: %s", self.plan_id, self.failure)
            self._cancel_running()

    def _cancel_running(self):
        """cancel_sink for every action still running at the robots: the active ones, and the
        timed-out ones (the dispatcher gave up on them, a slow robot has not). Each once."""
        if self.cancel_sink is None:
            return
        now = self.clock.now()
        for item in self.items:
            rec = self.records[item.action_id]
            if rec.status not in ACTIVE + ("timed_out",) or item.action_id in self.cancelled_ids:
                continue
            if rec.status in ACTIVE:
                rec.status, rec.end_time, rec.reason = "cancelled", now, "cancelled"
            self.cancelled_ids.append(item.action_id)
            self.log.info("plan %d: cancel action %d (%s %s)", self.plan_id, item.action_id,
                          item.step.name, " ".join(item.step.args))
            self.cancel_sink(item)

    def _step(self):
        if self.finished:
            return
        now = self.clock.now()
        while not self.stopping:
            item = self.policy.next_ready(self, now)
            if item is None:
                break
            self._dispatch(item, now)
        active = self.active_items()
        if self.stopping:
            if not active:
                self.outcome = FAILED
            return
        if self.first_waiting() is None and not active:
            self.outcome = SUCCEEDED
            self._state = None
            self.goal_achieved = self.goal.holds(self.state()) if self.goal is not None else True
            self.log.info("plan %d complete (goal %s)", self.plan_id,
                          "achieved" if self.goal_achieved else "NOT achieved")
        elif not active and self.policy.checks_conditions:
            # Nothing runs, so nothing we dispatched can make the blocked conditions true:
            # waiting would be forever (upstream's graph dispatcher defect).
            self._fail("dead_end", self.policy.blocked_reason(self) or "no action can start")
            self.outcome = FAILED

    def _dispatch(self, item, now):
        rec = self.records[item.action_id]
        rec.status, rec.dispatch_time = "dispatched", now
        self.log.info("plan %d: dispatch action %d %s %s at %.3f", self.plan_id, item.action_id,
                      item.step.name, " ".join(item.step.args), now - self.start_time)
        self._state = None
        self.sink(item)
