"""The automatic mission loop: problem generation -> planning -> parsing -> dispatch, replanning
from the current knowledge after a failure, up to max_replans times.

Upstream ROSPlan users chain these four services by hand. The stages are injected callables
(the ROS node wires them to service proxies), each returning (ok, detail); `report` receives
every attempt's status; `settle` is called after a dispatched plan failed and before the next
attempt generates its problem (the ROS node waits there for the cancelled actions' feedback,
and leaves out of the problem the robots it cannot plan for); what it returns, when not empty,
is named among the next attempt's changes.
`goal_holds` is asked before each attempt: a goal the knowledge already holds ends the mission
successfully without calling the planner (an empty plan is not "no plan"). `stop` is asked
after a failed attempt that would be replanned: a reason ends the mission there (a node every
plan needs is dead: no replan can run), the reason added to the attempt's detail.

Replans learn (issue 26): the ground action a dispatched plan failed on (an action's own failure
at the robots, read from the dispatcher's reason: dispatch/repeats.py) is remembered with the
facts its cause depends on. When `plan_actions` is given, each parsed plan is checked: one that
holds a remembered failed action while those facts are unchanged is not dispatched; `avoid` is
asked for a change that makes a different plan possible (the n-th for this attempt, at most
`max_avoid`) and the problem is generated and planned again; `restore` undoes the changes once
the attempt's plan is chosen (they hold for that planning call only). When `avoid` has no
change left, the repeat is dispatched again, at most `max_repeats` times per ground action (what
it failed on may pass: a robot parked in the way moves on with its next action, which the plan
does not order before it); after that the mission ends with the repeated action named.
Every change made is in the attempt's detail and in MissionResult.changes.
"""
from dataclasses import dataclass, field
from typing import AbstractSet, Callable, List, Optional, Sequence, Tuple

from .repeats import Fact, GroundAction, Remembered, RepeatMemory, failure_of

STAGES = ("goal", "problem", "planning", "parsing", "dispatch")

Stage = Callable[[], Tuple[bool, str]]     # one stage's call: (ok, detail)


@dataclass
class Attempt:
    number: int
    stage: str = ""          # the stage reached
    ok: bool = False
    goal_achieved: bool = False
    detail: str = ""
    changes: List[str] = field(default_factory=list)   # what was changed to avoid a repeat


@dataclass
class MissionResult:
    succeeded: bool
    goal_achieved: bool
    replans: int
    attempts: List[Attempt] = field(default_factory=list)

    @property
    def last(self) -> Optional[Attempt]:
        return self.attempts[-1] if self.attempts else None

    @property
    def changes(self) -> List[str]:
        """Every change made to avoid repeating a failed action, in order."""
        return [c for a in self.attempts for c in a.changes]


class MissionLoop:
    def __init__(self, generate_problem: Stage, plan: Stage, parse: Stage,
                 dispatch: Callable[[], Tuple[bool, bool, str]], max_replans: int = 3,
                 report: Optional[Callable[[Attempt, bool], None]] = None,
                 cancelled: Callable[[], bool] = lambda: False, settle: Callable[[], Optional[str]] = lambda: None,
                 goal_holds: Callable[[], Tuple[Optional[bool], str]] = lambda: (False, ""),
                 stop: Callable[[Attempt], str] = lambda attempt: "",
                 plan_actions: Optional[Callable[[], Optional[Sequence[GroundAction]]]] = None,
                 state: Callable[[], Optional[AbstractSet[Fact]]] = lambda: None,
                 avoid: Callable[[Remembered, int], str] = lambda repeat, n: "",
                 restore: Callable[[], None] = lambda: None, max_avoid: int = 2,
                 max_repeats: int = 1) -> None:
        """dispatch() -> (success, goal_achieved, detail); the others -> (ok, detail);
        goal_holds() -> (True when the goal already holds, None when unknown, detail);
        stop(attempt) -> why not to replan after it ('' to replan);
        plan_actions() -> the parsed plan's ground actions (None: unknown, not checked);
        state() -> the facts now (None: unknown); avoid(repeat, n) -> what the n-th change made
        for the next planning call ('' when there is none); restore() undoes the changes."""
        self.stages: List[Tuple[str, Stage]] = [("problem", generate_problem), ("planning", plan), ("parsing", parse)]
        self.dispatch = dispatch
        self.max_replans = max_replans
        self.report: Callable[[Attempt, bool], None] = report or (lambda attempt, final: None)
        self.cancelled = cancelled
        self.settle = settle
        self.goal_holds = goal_holds
        self.stop = stop
        self.plan_actions = plan_actions
        self.state = state
        self.avoid = avoid
        self.restore = restore
        self.max_avoid = max(0, int(max_avoid))
        self.max_repeats = max(0, int(max_repeats))
        self._settled = ""     # what settle() changed before the next attempt
        self.memory = RepeatMemory()
        self.plans = 0          # plans parsed in this mission, for the details

    def run(self) -> MissionResult:
        self.memory, self.plans = RepeatMemory(), 0
        attempts: List[Attempt] = []
        for number in range(self.max_replans + 1):
            if self.cancelled():
                break
            attempt = self._attempt(number)
            attempts.append(attempt)
            finished = attempt.ok and attempt.goal_achieved
            # A planner that finds no plan will not find one from the same knowledge either.
            hopeless = attempt.stage in ("problem", "planning", "parsing") and not attempt.ok
            if not (finished or hopeless) and number < self.max_replans:
                why = self.stop(attempt)
                if why:
                    attempt.detail = "%s; not replanning: %s" % (attempt.detail, why)
                    hopeless = True
            final = finished or hopeless or number == self.max_replans
            self.report(attempt, final)
            if final:
                break
            if attempt.stage == "dispatch":
                self._settled = self.settle() or ""
        done = bool(attempts) and attempts[-1].ok and attempts[-1].goal_achieved
        return MissionResult(done, done, max(0, len(attempts) - 1), attempts)

    def _attempt(self, number: int) -> Attempt:
        attempt = Attempt(number)
        if self._settled:
            attempt.changes.append(self._settled)
            self._settled = ""
        holds, detail = self.goal_holds()
        if holds:
            attempt.stage, attempt.ok, attempt.goal_achieved = "goal", True, True
            attempt.detail = detail or "the goal already holds: nothing to plan"
            return attempt
        facts = self.state() if self.plan_actions is not None and self.memory.remembered else None
        self.memory.observe(facts)
        try:
            if not self._plan_anew(attempt, facts):
                return attempt
        finally:
            if attempt.changes:
                self.restore()
        attempt.stage = "dispatch"
        success, goal, detail = self.dispatch()
        attempt.ok, attempt.goal_achieved = bool(success), bool(goal)
        attempt.detail = detail or ("plan executed" if success else "dispatch failed")
        if success and not goal:
            attempt.detail = "plan executed but the goal does not hold: replanning"
        if not success:
            failure = failure_of(detail)
            if failure is not None:
                self.memory.remember(failure, attempt.number)
        if attempt.changes:
            attempt.detail = "%s; %s" % ("; ".join(attempt.changes), attempt.detail)
        return attempt

    def _plan_anew(self, attempt: Attempt, facts: Optional[AbstractSet[Fact]]) -> bool:
        """Problem, planning and parsing until the plan repeats no remembered failure (True),
        or a stage fails or no change is left to avoid the repeat (False, attempt filled in)."""
        for tries in range(self.max_avoid + 1):
            for stage, call in self.stages:
                attempt.stage = stage
                ok, detail = call()
                if not ok:
                    attempt.detail = "%s failed: %s" % (stage, detail)
                    if attempt.changes:
                        attempt.detail = "%s; %s" % ("; ".join(attempt.changes), attempt.detail)
                    return False
            self.plans += 1
            plan = (self.plan_actions() if self.plan_actions is not None and self.memory.remembered
                    else None)
            repeat = self.memory.repeated(plan, facts) if plan is not None else None
            if repeat is None:
                return True
            what = "plan %d repeated %s, which failed in attempt %d (%s)" % (
                self.plans, repeat.failure.text(), repeat.attempt, repeat.failure.cause or "no cause given")
            change = self.avoid(repeat, tries + 1) if tries < self.max_avoid else ""
            if not change and self.memory.redispatch(repeat.failure.action, self.max_repeats):
                attempt.changes.append("%s: no different plan, dispatched again (repeat %d of "
                                       "at most %d)" % (what, self.memory.redispatched[
                                           repeat.failure.action], self.max_repeats))
                return True
            if not change:
                # it was given its repeats: once more would fail for the same cause
                attempt.stage, attempt.ok = "planning", False
                attempt.detail = "; ".join(attempt.changes + [
                    "%s: no different plan%s, not dispatched again" % (
                        what, " after %d change%s" % (tries, "s" if tries > 1 else "") if tries else "")])
                return False
            attempt.changes.append("%s: planned again %s" % (what, change))
        return True   # not reached: the last try returns above
