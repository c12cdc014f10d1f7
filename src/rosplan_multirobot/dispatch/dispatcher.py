"""The plan dispatcher core: event driven, no ROS, time from an injected clock.

Calls in: start(), feedback(action_id, status), tick(), cancel(), and from the node's liveness
watch interface_lost(action_id, why) and abort(kind, why). Calls out: sink(item) for each
dispatched action; cancel_sink(item) for each action cancelled at the robots (upstream ROSPlan's
cancel_action). The mode's policy decides what goes when; this class keeps the books (what is
waiting, executing, done), handles feedback, timeouts and lateness, and decides the outcome.

Every mode checks an action's at-start and over-all conditions against the knowledge before it
dispatches it, as upstream's dispatchers do: in ROSPlan's four modes a false condition ends the
plan (ACTION_PRECONDITION_FALSE, the mission replans); multirobot and graph wait for it.

Failure policy. When an action fails (ACTION_FAILED or ACTION_PRECONDITION_FALSE from its
interface, a timeout, its interface found dead), nothing more is dispatched, and of the actions
still running only those that depend on the failed one are cancelled: the ones the plan graph
reaches from it (a causal link, an interference or an ordering through other actions). Every
other running action runs to its end, bounded by its own timeout, because stopping a robot
mid-aisle that does not need the failed action gains nothing and leaves it in the way; the plan
then ends FAILED and the mission replans from the state they leave. Without a plan graph every
running action is cancelled. A cancel, a dead knowledge base or a dead required node end the
plan at once and cancel everything still running.

Liveness: knowledge that cannot be read (KnowledgeUnavailable) is retried at every call in;
unreadable for knowledge_timeout seconds, it aborts the plan with the reason.
"""
import logging
from enum import Enum
from typing import Callable, Dict, List, Optional, Protocol, Sequence, Tuple, Union

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.pddl import Condition, State
from rosplan_multirobot.planning.graph import PlanGraph

from .clock import Clock
from .graph_order import precedences_from_plan_graph
from .interference import Conditions, Effects, conditions_of, effects_of, first_negation, protected_whens
from .knowledge import KnowledgeBase, KnowledgeUnavailable, start_conditions_unsatisfied
from .modes import make_policy
from .plan import ActionRecord, ActionStatus, PlanItem, Precedence
from .splice import busy_robots, projected_state, splice


class PlanOutcome(str, Enum):
    """How the dispatch of one plan ended (RUNNING while it has not)."""
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


class FailureKind(str, Enum):
    """Why a plan failed: the first cause, which decides how the mission goes on."""
    ACTION_FAILED = "action_failed"
    PRECONDITION_FALSE = "precondition_false"
    TIMEOUT = "timeout"
    LATE = "late"
    DEAD_END = "dead_end"
    INTERFACE_LOST = "interface_lost"
    KNOWLEDGE_BASE = "knowledge_base"
    NODE_LOST = "node_lost"
    CONFIGURATION = "configuration"
    CANCELLED = "cancelled"


RUNNING, SUCCEEDED, FAILED, CANCELLED = (PlanOutcome.RUNNING, PlanOutcome.SUCCEEDED,
                                         PlanOutcome.FAILED, PlanOutcome.CANCELLED)
ACTIVE = (ActionStatus.DISPATCHED, ActionStatus.EXECUTING)

ItemSink = Callable[[PlanItem], None]


class DispatchLog(Protocol):
    """What the core logs through: a logging.Logger, or the ROS node's rospy wrapper."""

    def info(self, text: str, /, *args: object) -> None: ...

    def warning(self, text: str, /, *args: object) -> None: ...


class PlanDispatcher:
    def __init__(self, items: Sequence[PlanItem], mode: str, knowledge: KnowledgeBase, sink: ItemSink,
                 clock: Clock, precedences: Optional[Sequence[Precedence]] = None,
                 goal: Optional[Condition] = None, late_tolerance: float = 1.0,
                 action_timeout_factor: Optional[float] = 2.0, min_timeout: float = 1.0,
                 plan_id: int = 0, log: Optional[DispatchLog] = None,
                 cancel_sink: Optional[ItemSink] = None, graph: Optional[PlanGraph] = None,
                 describe_unaccepted: Optional[Callable[[PlanItem], str]] = None,
                 knowledge_timeout: float = 5.0) -> None:
        """graph: the plan's PlanGraph (its dependencies decide what a failure cancels);
        describe_unaccepted(item): why nobody has accepted a dispatched action, for the
        failure text of one that times out without an ACTION_ENABLED."""
        self.items = list(items)
        self.mode = mode
        self.policy = make_policy(mode, precedences, graph)
        self.knowledge = knowledge
        self.sink = sink
        self.cancel_sink = cancel_sink
        self.cancelled_ids: List[int] = []     # actions cancel_sink was called for, in order
        self.clock = clock
        self.goal = goal
        self.late_tolerance = late_tolerance
        self.action_timeout_factor = action_timeout_factor
        self.min_timeout = min_timeout
        self.plan_id = plan_id
        self.log: DispatchLog = log or logging.getLogger(__name__)
        self.graph = graph
        self.describe_unaccepted = describe_unaccepted or (lambda item: "")
        self.records = [ActionRecord() for _ in self.items]
        self.outcome = RUNNING
        self.failure = ""           # why the plan failed: 'action_failed: ...', 'timeout: ...'
        self.failure_kind: Optional[FailureKind] = None    # set once the plan fails
        self.stopping = False       # failed: dispatch nothing more, wait for active actions
        self.start_time: Optional[float] = None
        self.goal_achieved = False
        self.lost_interfaces: Dict[int, str] = {}   # action_id -> why its interface is considered dead
        self.knowledge_timeout = knowledge_timeout
        self.knowledge_down_since: Optional[float] = None
        self._state: Optional[State] = None
        # the interference check's sets, per action (and for conditions, started or not)
        self._effects: Dict[int, Effects] = {}
        self._protected: Dict[Tuple[int, bool], Conditions] = {}

    # ------------------------------------------------------------ queries used by the policies
    def state(self) -> State:
        if self._state is None:
            self._state = self.knowledge.state()
        return self._state

    def planned_start(self, item: PlanItem) -> float:
        assert self.start_time is not None, "planned_start before start()"
        return self.start_time + item.step.start

    def _dispatched_at(self, item: PlanItem) -> float:
        dispatch_time = self.records[item.action_id].dispatch_time
        assert dispatch_time is not None, "action %d is not dispatched" % item.action_id
        return dispatch_time

    def late_deadline(self, item: PlanItem) -> float:
        return self._dispatched_at(item) + item.step.duration + self.late_tolerance

    def timeout_deadline(self, item: PlanItem) -> Optional[float]:
        """When an active item times out; None when timeouts are off (factor None)."""
        if self.action_timeout_factor is None:
            return None
        return self._dispatched_at(item) + max(item.step.duration * self.action_timeout_factor,
                                               self.min_timeout)

    def earliest_timeout(self) -> Optional[float]:
        times = [t for t in map(self.timeout_deadline, self.active_items()) if t is not None]
        return min(times) if times else None

    def waiting_items(self) -> List[PlanItem]:
        return [i for i in self.items if self.records[i.action_id].status == ActionStatus.WAITING]

    def first_waiting(self) -> Optional[PlanItem]:
        for item in self.items:
            if self.records[item.action_id].status == ActionStatus.WAITING:
                return item
        return None

    def active_items(self) -> List[PlanItem]:
        return [i for i in self.items if self.records[i.action_id].status in ACTIVE]

    def conflict(self, candidate: PlanItem) -> str:
        """Why candidate may not start now, or '': one of its effects would negate a condition an
        active action still needs (the multirobot mode's interference check)."""
        effects = self._effects.get(candidate.action_id)
        if effects is None:
            effects = self._effects[candidate.action_id] = effects_of(candidate.action)
        for item in self.active_items():
            started = self.records[item.action_id].enable_time is not None
            key = (item.action_id, started)
            conditions = self._protected.get(key)
            if conditions is None:
                conditions = self._protected[key] = conditions_of(item.action,
                                                                  protected_whens(started))
            broken = first_negation(effects, conditions)
            if broken:
                return "%s: would break action %d (%s)" % (broken, item.action_id, item.step.name)
        return ""

    def why_not(self, item: PlanItem) -> str:
        missing = start_conditions_unsatisfied(item.action, self.state())
        if missing:
            return "action %d: false condition %s" % (item.action_id, ", ".join(missing))
        return self.conflict(item)

    def dependents(self, action_id: int) -> List[int]:
        """Actions that depend on action_id: those the plan graph reaches from it (every action
        when there is no graph)."""
        if self.graph is None:
            return [i.action_id for i in self.items if i.action_id != action_id]
        return sorted(self.graph.descendant_actions(action_id))

    def describe(self, item: PlanItem) -> str:
        return "action %d (%s)" % (item.action_id, " ".join((item.step.name,) + tuple(item.step.args)))

    # ------------------------------------------------------------ calls in
    def start(self) -> None:
        self.start_time = self.clock.now()
        self.log.info("dispatching plan %d: %d actions, mode %s",
                      self.plan_id, len(self.items), self.mode)
        self._safe_step()

    # ------------------------------------------------------------ splicing (issue 30)
    SPLICE_MODES = ("multirobot", "graph")

    def splice_refusal(self) -> str:
        """Why no plan can be spliced into this one now ('' when one can)."""
        if self.start_time is None:
            return "plan %d has not started" % self.plan_id
        if self.finished:
            return "plan %d has ended (%s)" % (self.plan_id, self.outcome.value)
        if self.stopping:
            return "plan %d is failing (%s)" % (self.plan_id, self.failure)
        if self.mode not in self.SPLICE_MODES:
            return ("dispatch mode %s runs actions at planned times: only %s take a spliced plan"
                    % (self.mode, " and ".join(self.SPLICE_MODES)))
        return ""

    def projection(self) -> Tuple[State, State, List[str]]:
        """(the knowledge's state now, the state once every unfinished action has ended, the
        robots with an unfinished action)."""
        now = self.state().copy()
        return now, projected_state(self.items, self.records, now), sorted(busy_robots(self.items, self.records))

    def extend(self, items: Sequence[PlanItem], graph: Optional[PlanGraph] = None,
               goal: Optional[Condition] = None) -> List[PlanItem]:
        """Append a plan planned from `projection()`'s state (its items numbered 0..n-1, its
        graph or None) to this one while it runs; its goal replaces this plan's (the caller's
        goal covers both). Returns the items as numbered here; ValueError (splice_refusal's
        reason, or a malformed plan) with nothing changed."""
        why = self.splice_refusal()
        if why:
            raise ValueError(why)
        assert self.start_time is not None
        added, merged = splice(self.items, self.records, self.graph, items, graph,
                               self.clock.now() - self.start_time)
        policy = make_policy(self.mode, precedences_from_plan_graph(merged)
                             if self.mode == "graph" and merged is not None else None, merged)
        self.items.extend(added)
        self.records.extend(ActionRecord() for _ in added)
        self.graph, self.policy = merged, policy
        if goal is not None:
            self.goal = goal
        self.log.info("plan %d: %d actions spliced in (now %d)", self.plan_id, len(added), len(self.items))
        self._state = None
        self._safe_step()
        return added

    def cancel(self) -> None:
        if self.outcome == RUNNING:
            self.log.info("plan %d: dispatch cancelled", self.plan_id)
            self._end_now(FailureKind.CANCELLED, "cancelled", CANCELLED)

    def abort(self, kind: FailureKind, why: str) -> None:
        """End the plan now (a dead knowledge base or required node): cancel every running
        action; the outcome is FAILED with the reason."""
        if self.outcome == RUNNING:
            self.log.warning("plan %d aborted: %s: %s", self.plan_id, kind.value, why)
            self._end_now(kind, "%s: %s" % (kind.value, why), FAILED)

    def interface_lost(self, action_id: int, why: str) -> bool:
        """The interface running action_id is gone: the action counts as failed."""
        if self.finished or not 0 <= action_id < len(self.items):
            return False
        rec, item = self.records[action_id], self.items[action_id]
        if rec.status not in ACTIVE:
            return False
        self.lost_interfaces[action_id] = why
        # cancel_action all the same: a node that only looks dead must not drive on
        self._action_failed(item, FailureKind.INTERFACE_LOST, "%s: %s" % (self.describe(item), why),
                            at_robot=True)
        rec.status, rec.end_time, rec.reason = ActionStatus.FAILED, self.clock.now(), why
        self._safe_step()
        return True

    @property
    def finished(self) -> bool:
        return self.outcome != RUNNING

    def feedback(self, action_id: int, status: Union[int, str], plan_id: Optional[int] = None,
                 reason: str = "") -> bool:
        """Handle one ActionFeedback; returns False (and logs why) when it is ignored.

        plan_id 0 is upstream's interfaces' (they do not set it): it counts as this plan's."""
        if self.finished:
            return False
        if plan_id is not None and plan_id not in (0, self.plan_id):
            self.log.info("ignoring feedback for plan %s (dispatching plan %d)", plan_id, self.plan_id)
            return False
        code = fb.status_code(status)
        if code is None:
            self.log.warning("ignoring feedback for action %r: %s", action_id, fb.status_text(status))
            return False
        if not 0 <= action_id < len(self.records):
            self.log.warning("ignoring %s for unknown action %r (plan %d has actions 0..%d)",
                             fb.status_text(code), action_id, self.plan_id, len(self.records) - 1)
            return False
        rec, item = self.records[action_id], self.items[action_id]
        now = self.clock.now()
        if rec.status not in ACTIVE or (code == fb.ENABLED and rec.enable_time is not None):
            self.log.warning("ignoring duplicate or late %s for action %d (%s)",
                             fb.NAMES[code], action_id, rec.status.value)
            return False
        self._state = None
        if code == fb.ENABLED:
            rec.enable_time, rec.status = now, ActionStatus.EXECUTING
        elif code == fb.SUCCEEDED:
            if rec.enable_time is None:
                rec.enable_time = now
            rec.status, rec.end_time = ActionStatus.DONE, now
        else:
            kind = (FailureKind.PRECONDITION_FALSE if code == fb.PRECONDITION_FALSE
                    else FailureKind.ACTION_FAILED)
            rec.status, rec.end_time, rec.reason = ActionStatus.FAILED, now, reason or fb.NAMES[code]
            self._action_failed(item, kind, "%s: %s%s" % (self.describe(item), fb.NAMES[code],
                                                          (" (%s)" % reason) if reason else ""),
                                at_robot=False)
        self._safe_step()
        return True

    def tick(self) -> None:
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
                never = rec.enable_time is None
                rec.status, rec.end_time, rec.reason = ActionStatus.TIMED_OUT, now, "timeout"
                why = "%s still running after %.1f s" % (self.describe(item), now - self._dispatched_at(item))
                if never:
                    unaccepted = self.describe_unaccepted(item)
                    why = "%s: no interface accepted it%s" % (
                        self.describe(item), ("; " + unaccepted) if unaccepted else "")
                self._action_failed(item, FailureKind.TIMEOUT, why, at_robot=True)
            elif (self.policy.fails_when_late and not self.stopping
                  and now >= self.late_deadline(item) - 1e-9):
                self._fail(FailureKind.LATE, "%s late: planned %.3f s, running %.3f s"
                           % (self.describe(item), item.step.duration, now - self._dispatched_at(item)))
        self._safe_step()

    def next_wakeup(self) -> Optional[float]:
        """When tick() should next be called if no feedback arrives (None: only on feedback)."""
        if self.finished:
            return None
        times: List[float] = []
        if self.policy.uses_timeouts:
            t = self.earliest_timeout()
            if t is not None:
                times.append(t)
        if not self.stopping:
            t = self.policy.wakeup(self)
            if t is not None:
                times.append(t)
        t = self.next_knowledge_retry()
        if t is not None:
            times.append(t)
        return min(times) if times else None

    # ------------------------------------------------------------ internals
    def _fail(self, kind: FailureKind, why: str) -> None:
        """The plan has failed: dispatch nothing more (the first failure is the plan's reason)."""
        if not self.stopping:
            self.stopping, self.failure_kind = True, kind
            self.failure = "%s: %s" % (kind.value, why)
            self.log.warning("plan %d failed: %s", self.plan_id, self.failure)

    def _action_failed(self, item: PlanItem, kind: FailureKind, why: str, at_robot: bool) -> None:
        """One action failed: the plan fails, and the running actions that depend on it are
        cancelled (with the failed one itself when it may still run at the robot)."""
        self._fail(kind, why)
        if at_robot:
            self._cancel(item)
        for action_id in self.dependents(item.action_id):
            if self.records[action_id].status in ACTIVE:
                self._cancel(self.items[action_id])

    def _end_now(self, kind: FailureKind, failure: str, outcome: PlanOutcome) -> None:
        if not self.stopping or self.failure_kind is None:
            self.failure_kind, self.failure = kind, failure
        elif kind != FailureKind.CANCELLED:
            self.failure = "%s; then %s" % (self.failure, failure)
        self.stopping = True
        for item in self.items:
            if self.records[item.action_id].status in ACTIVE + (ActionStatus.TIMED_OUT,):
                self._cancel(item)
        self.outcome = outcome

    def _cancel(self, item: PlanItem) -> None:
        """cancel_sink for an action still running at the robots (once); an active one is
        recorded cancelled, a timed-out one keeps its status."""
        rec = self.records[item.action_id]
        if item.action_id in self.cancelled_ids or self.cancel_sink is None:
            return   # without a cancel sink nothing can be cancelled: actions end by themselves
        if rec.status in ACTIVE:
            rec.status, rec.end_time, rec.reason = ActionStatus.CANCELLED, self.clock.now(), "cancelled"
        elif rec.status != ActionStatus.TIMED_OUT:
            return
        self.cancelled_ids.append(item.action_id)
        self.log.info("plan %d: cancel %s", self.plan_id, self.describe(item))
        self.cancel_sink(item)

    def _safe_step(self) -> None:
        """_step, with knowledge that cannot be read retried until knowledge_timeout."""
        try:
            self._step()
        except KnowledgeUnavailable as e:
            self._state = None
            now = self.clock.now()
            if self.knowledge_down_since is None:
                self.knowledge_down_since = now
                self.log.warning("plan %d: knowledge unavailable: %s", self.plan_id, e)
            waited = now - self.knowledge_down_since
            if waited >= self.knowledge_timeout:
                self.abort(FailureKind.KNOWLEDGE_BASE, "unreadable for %.1f s: %s" % (waited, e))
            return
        self.knowledge_down_since = None

    def next_knowledge_retry(self) -> Optional[float]:
        """When to tick again while the knowledge cannot be read (None when it can)."""
        if self.knowledge_down_since is None or self.finished:
            return None
        return self.clock.now() + min(0.5, self.knowledge_timeout)

    def _step(self) -> None:
        if self.finished:
            return
        now = self.clock.now()
        while not self.stopping:
            item = self.policy.next_ready(self, now)
            if item is None:
                break
            if not self.policy.checks_conditions:
                # ROSPlan's modes check the conditions at dispatch time; a false one ends the plan
                missing = start_conditions_unsatisfied(item.action, self.state())
                if missing:
                    rec = self.records[item.action_id]
                    rec.status, rec.end_time = ActionStatus.FAILED, now
                    rec.reason = "false condition(s): %s" % ", ".join(missing)
                    self._action_failed(item, FailureKind.PRECONDITION_FALSE, "%s not dispatched: "
                                        "false condition(s) %s" % (self.describe(item),
                                                                   ", ".join(missing)),
                                        at_robot=False)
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
            self._fail(FailureKind.DEAD_END, self.policy.blocked_reason(self) or "no action can start")
            self.outcome = FAILED

    def _dispatch(self, item: PlanItem, now: float) -> None:
        rec = self.records[item.action_id]
        rec.status, rec.dispatch_time = ActionStatus.DISPATCHED, now
        self.log.info("plan %d: dispatch action %d %s %s at %.3f", self.plan_id, item.action_id,
                      item.step.name, " ".join(item.step.args), now - (self.start_time or 0.0))
        self._state = None
        self.sink(item)
