"""The automatic mission loop: problem generation -> planning -> parsing -> dispatch, replanning
from the current knowledge after a failure, up to max_replans times.

Upstream ROSPlan users chain these four services by hand. The stages are injected callables
(the ROS node wires them to service proxies), each returning (ok, detail); `report` receives
every attempt's status; `settle` is called after a dispatched plan failed and before the next
attempt generates its problem (the ROS node waits there for the cancelled actions' feedback).
`goal_holds` is asked before each attempt: a goal the knowledge already holds ends the mission
successfully without calling the planner (an empty plan is not "no plan"). `stop` is asked
after a failed attempt that would be replanned: a reason ends the mission there (a node every
plan needs is dead: no replan can run), the reason added to the attempt's detail.
"""
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Tuple

STAGES = ("goal", "problem", "planning", "parsing", "dispatch")

Stage = Callable[[], Tuple[bool, str]]     # one stage's call: (ok, detail)


@dataclass
class Attempt:
    number: int
    stage: str = ""          # the stage reached
    ok: bool = False
    goal_achieved: bool = False
    detail: str = ""


@dataclass
class MissionResult:
    succeeded: bool
    goal_achieved: bool
    replans: int
    attempts: List[Attempt] = field(default_factory=list)

    @property
    def last(self) -> Optional[Attempt]:
        return self.attempts[-1] if self.attempts else None


class MissionLoop:
    def __init__(self, generate_problem: Stage, plan: Stage, parse: Stage,
                 dispatch: Callable[[], Tuple[bool, bool, str]], max_replans: int = 3,
                 report: Optional[Callable[[Attempt, bool], None]] = None,
                 cancelled: Callable[[], bool] = lambda: False, settle: Callable[[], None] = lambda: None,
                 goal_holds: Callable[[], Tuple[Optional[bool], str]] = lambda: (False, ""),
                 stop: Callable[[Attempt], str] = lambda attempt: "") -> None:
        """dispatch() -> (success, goal_achieved, detail); the others -> (ok, detail);
        goal_holds() -> (True when the goal already holds, None when unknown, detail);
        stop(attempt) -> why not to replan after it ('' to replan)."""
        self.stages: List[Tuple[str, Stage]] = [("problem", generate_problem), ("planning", plan), ("parsing", parse)]
        self.dispatch = dispatch
        self.max_replans = max_replans
        self.report: Callable[[Attempt, bool], None] = report or (lambda attempt, final: None)
        self.cancelled = cancelled
        self.settle = settle
        self.goal_holds = goal_holds
        self.stop = stop

    def run(self) -> MissionResult:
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
                self.settle()
        done = bool(attempts) and attempts[-1].ok and attempts[-1].goal_achieved
        return MissionResult(done, done, max(0, len(attempts) - 1), attempts)

    def _attempt(self, number: int) -> Attempt:
        attempt = Attempt(number)
        holds, detail = self.goal_holds()
        if holds:
            attempt.stage, attempt.ok, attempt.goal_achieved = "goal", True, True
            attempt.detail = detail or "the goal already holds: nothing to plan"
            return attempt
        for stage, call in self.stages:
            attempt.stage = stage
            ok, detail = call()
            if not ok:
                attempt.detail = "%s failed: %s" % (stage, detail)
                return attempt
        attempt.stage = "dispatch"
        success, goal, detail = self.dispatch()
        attempt.ok, attempt.goal_achieved = bool(success), bool(goal)
        attempt.detail = detail or ("plan executed" if success else "dispatch failed")
        if success and not goal:
            attempt.detail = "plan executed but the goal does not hold: replanning"
        return attempt
