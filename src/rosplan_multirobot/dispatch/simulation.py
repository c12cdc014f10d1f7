"""Offline discrete-event dispatch: the real dispatcher core against simulated robots.

Each action's realised duration is its planned duration times a noise factor given per plan step
(the same factors for every mode: common random numbers make the modes comparable run by run).
A failure cancels the running actions that depend on the failed one (the dispatcher's failure
policy) and lets the others run to their end. A failed plan is "replanned" by plan repair: the actions that have not succeeded are dispatched
again as a new plan from the current state, their start times shifted so the first is at 0.
That stands in for a planner call (no planner runs offline) and is conservative for the
comparison: a replan costs `replan_time` seconds (0 by default), far less than problem
generation + planning do on the robots.
"""
import copy
import dataclasses
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Set, Tuple

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.pddl import Domain, PlanStep, Problem, State
from rosplan_multirobot.planning.graph import build_plan_graph

from .clock import ManualClock
from .dispatcher import SUCCEEDED, DispatchLog, PlanDispatcher
from .executor import EventQueue, Interval, SimulatedRobots, same_instant_or_before
from .graph_order import precedences_from_plan_graph
from .knowledge import StateKnowledge
from .plan import DEFAULT_ROBOT_KEY, ActionStatus, GroundingFunction, PlanItem, Precedence, robot_of_args

PrecedencesFor = Callable[[Domain, Problem, Sequence[PlanStep]], List[Precedence]]


@dataclass
class RunResult:
    mode: str
    succeeded: bool
    makespan: float
    replans: int
    violations: int
    idle_time: float
    goal_achieved: bool
    failures: List[str] = field(default_factory=list)       # failure text of every failed attempt
    dispatch_times: Dict[object, float] = field(default_factory=dict)  # origin -> last dispatch time
    enable_times: Dict[object, Optional[float]] = field(default_factory=dict)  # origin -> its successful start
    end_times: Dict[object, Optional[float]] = field(default_factory=dict)     # origin -> time it succeeded
    violation_log: List[Tuple[float, str]] = field(default_factory=list)   # every violation


def rebased(steps: Sequence[PlanStep]) -> List[PlanStep]:
    t0 = min(s.start for s in steps)
    return [dataclasses.replace(s, start=s.start - t0) for s in steps]


def idle_time(intervals: Sequence[Interval], robots: Iterable[Optional[str]], makespan: float) -> float:
    """Sum over robots of the time in [0, makespan] during which the robot runs no action."""
    total = 0.0
    for robot in robots:
        spans = sorted((s, e) for r, s, e, _ in intervals if r == robot)
        busy, reach = 0.0, 0.0
        for s, e in spans:
            s, e = max(s, reach), min(e, makespan)
            if e > s:
                busy += e - s
                reach = e
        total += makespan - busy
    return total


class DispatchSimulation:
    """One simulated execution of a plan in one mode."""

    def __init__(self, domain: Domain, problem: Problem, steps: Sequence[PlanStep], mode: str,
                 ground_action: GroundingFunction, factors: Optional[Sequence[float]] = None,
                 precedences_for: Optional[PrecedencesFor] = None, late_tolerance: float = 1.0,
                 action_timeout_factor: Optional[float] = 2.0, max_replans: int = 10,
                 replan_time: float = 0.0, log: Optional[DispatchLog] = None,
                 robot_key: str = DEFAULT_ROBOT_KEY) -> None:
        """ground_action: the PDDL core's; precedences_for(problem, steps) -> [Precedence]
        (graph mode only); factors[i]: realised / planned duration of steps[i]; robot_key: the
        operator parameter naming the robot (the robots' idle time is counted per robot)."""
        self.domain, self.problem, self.steps, self.mode = domain, problem, list(steps), mode
        self.ground_action = ground_action
        self.factors = list(factors) if factors is not None else [1.0] * len(self.steps)
        self.precedences_for = precedences_for
        self.late_tolerance, self.action_timeout_factor = late_tolerance, action_timeout_factor
        self.max_replans, self.replan_time = max_replans, replan_time
        self.log = log
        self.robot_key = robot_key

    def run(self) -> RunResult:
        clock, events = ManualClock(0.0), EventQueue()
        state = self.problem.init.copy()
        current: Dict[str, PlanDispatcher] = {}
        robots = SimulatedRobots(state, clock, events, self._realised,
                                 lambda plan_id, action_id, status:
                                 self._report(current, plan_id, action_id, status))
        result = RunResult(self.mode, False, 0.0, 0, 0, 0.0, False)
        remaining = list(range(len(self.steps)))
        attempt = 0
        while True:
            dispatcher = self._dispatcher(attempt, remaining, state, clock, robots)
            current["dispatcher"] = dispatcher
            dispatcher.start()
            self._run_until_finished(dispatcher, clock, events)
            for item, rec in zip(dispatcher.items, dispatcher.records, strict=True):
                if rec.dispatch_time is not None:
                    result.dispatch_times[item.origin] = rec.dispatch_time
                if rec.status == ActionStatus.DONE:
                    result.enable_times[item.origin] = rec.enable_time
                    result.end_times[item.origin] = rec.end_time
            if dispatcher.outcome == SUCCEEDED:
                result.succeeded, result.goal_achieved = True, dispatcher.goal_achieved
                break
            result.failures.append(dispatcher.failure)
            left = [k for k in remaining if k not in robots.completed]
            if not left:   # the replan finds the goal already reached: an empty plan
                attempt += 1
                result.succeeded = result.goal_achieved = self.problem.goal.holds(state)
                break
            if attempt >= self.max_replans or len(left) == len(remaining):
                break      # no progress: repairing the same plan again cannot help
            remaining = left
            attempt += 1
            clock.t += self.replan_time
        # let actions still running after a final failure finish, so the state is consistent
        next_time = events.next_time()
        while next_time is not None:
            clock.t = max(clock.t, next_time)
            events.pop()()
            next_time = events.next_time()
        result.replans = attempt
        result.violations = len(robots.violations)
        result.violation_log = list(robots.violations)
        result.makespan = max([e for _, _, e, _ in robots.intervals] + [0.0])
        result.idle_time = idle_time(robots.intervals, self.robots(), result.makespan)
        return result

    def robots(self) -> Set[str]:
        """The robots of the plan's actions (by the robot rule of dispatch/plan.py)."""
        found: Set[str] = set()
        for step in self.steps:
            action = self.domain.actions.get(step.name.lower())
            robot = robot_of_args(action.parameters, step.args, self.robot_key) if action else None
            if robot is not None:
                found.add(robot)
        return found

    # ------------------------------------------------------------ internals
    def _realised(self, item: PlanItem) -> float:
        assert isinstance(item.origin, int)     # the index in self.steps
        return item.step.duration * self.factors[item.origin]

    def _dispatcher(self, attempt: int, remaining: Sequence[int], state: State, clock: ManualClock,
                    robots: SimulatedRobots) -> PlanDispatcher:
        steps = [self.steps[k] for k in remaining]
        if attempt:
            steps = rebased(steps)
        problem = self.problem
        if attempt:   # the repaired plan starts from the current state
            problem = copy.copy(self.problem)
            problem.init = state.copy()
        items = [PlanItem(i, step, self.ground_action(self.domain, problem, step.name, step.args),
                          origin=k, robot_key=self.robot_key)
                 for i, (k, step) in enumerate(zip(remaining, steps, strict=True))]
        # the plan graph decides what a failure cancels (and orders the graph mode)
        graph = build_plan_graph(self.domain, problem, steps)
        precedences = None
        if self.mode == "graph":
            precedences = (self.precedences_for(self.domain, problem, steps)
                           if self.precedences_for is not None
                           else precedences_from_plan_graph(graph))
        return PlanDispatcher(items, self.mode, StateKnowledge(state),
                              lambda item: robots.dispatch(item, attempt), clock,
                              precedences=precedences, goal=self.problem.goal, plan_id=attempt,
                              log=self.log, graph=graph,
                              cancel_sink=lambda item: robots.cancel(item, attempt),
                              late_tolerance=self.late_tolerance,
                              action_timeout_factor=self.action_timeout_factor)

    @staticmethod
    def _report(current: Dict[str, PlanDispatcher], plan_id: int, action_id: int,
                status: fb.Feedback) -> None:
        current["dispatcher"].feedback(action_id, status, plan_id=plan_id)

    @staticmethod
    def _run_until_finished(dispatcher: PlanDispatcher, clock: ManualClock, events: EventQueue) -> None:
        while not dispatcher.finished:
            t_event, t_wake = events.next_time(), dispatcher.next_wakeup()
            if t_event is None and t_wake is None:
                raise RuntimeError("dispatcher in mode %s is stuck: no event and no wakeup"
                                   % dispatcher.mode)
            if t_event is not None and (t_wake is None or same_instant_or_before(t_event, t_wake)):
                clock.t = max(clock.t, t_event)
                events.pop()()
            else:
                assert t_wake is not None   # no event: the wakeup is what is left
                clock.t = max(clock.t, t_wake)
                dispatcher.tick()

