"""Plan a problem with an external temporal planner and accept only a valid plan."""
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Callable, List, Optional

from rosplan_multirobot.pddl import Domain, PddlError, PlanStep, Problem, validate_plan

from .commands import PlannerCommandError, build_argv, resolve_template, uses_plan_file
from .portfolio import Candidate, Portfolio, best_candidate, portfolio_named, summary
from .readers import PlanReadError, detect_format, read_plan_output
from .runner import PlannerRun, run_planner
from .steps import makespan, to_plan_steps

PLAN_FILE_NAME = "planner_plan.txt"
# PDDL 2.1 lets each planner pick its separation of interfering happenings: LPG-td leaves
# 0.0002 s, POPF and Kairos 0.001 s; validating LPG's plans with 0.001 would reject them all.
VALIDATION_EPSILON = {"lpg": 0.0001}
DEFAULT_EPSILON = 0.001


EMPTY_PLAN_OUTPUT = "; the goal holds in the initial state: the empty plan\n"


@dataclass
class PlanningResult:
    ok: bool
    reason: str = ""                       # why no plan was accepted ('' when ok)
    steps: List[PlanStep] = field(default_factory=list)
    output: str = ""                       # the planner text the plan was read from
    run: Optional[PlannerRun] = None
    command: str = ""                      # the command (or template) whose plan this is
    fallback_reason: str = ""              # why the first command gave no plan, when a fallback did
    chosen: str = ""                       # a portfolio's member whose plan this is ('' otherwise)
    candidates: List[Candidate] = field(default_factory=list)   # what each portfolio member returned
    wall_time: Optional[float] = None      # a portfolio's whole wall time (its members ran at once)

    @property
    def portfolio_summary(self) -> str:
        """Which portfolio member was chosen and what each returned ('' without a portfolio)."""
        if not self.candidates:
            return ""
        chosen = next((i for i, c in enumerate(self.candidates) if c.command == self.chosen), None)
        return summary(self.candidates, chosen)

    @property
    def note(self) -> str:
        """One line on how the plan was found: '' normally, the fallback and its cause."""
        if self.fallback_reason:
            return "planned by the fallback %r after: %s" % (self.command, self.fallback_reason)
        return ""

    @property
    def makespan(self) -> float:
        return makespan(self.steps)

    @property
    def planning_time(self) -> float:
        """Wall seconds the planner (or the whole portfolio) took."""
        if self.wall_time is not None:
            return self.wall_time
        return self.run.elapsed if self.run else 0.0


def plan_problem(domain: Domain, problem: Problem, domain_path: str, problem_path: str, command: str,
                 timeout: float, data_path: str, plan_format: str = "auto",
                 epsilon: Optional[float] = None, clock: Callable[[], float] = time.monotonic,
                 fallback_command: str = "") -> PlanningResult:
    """Run the planner on the two files; ``domain``/``problem`` are their parsed forms.

    ``fallback_command`` gets one more try when the planner gave no valid plan or ran out of
    time (LPG -quality now and then prints an empty plan for a solvable problem, and its
    improvement phase can outlast the timeout on a busy machine); it is not tried when the
    planner is missing (also behind ``timeout``) or the template is bad: those are errors. A
    plan found by the fallback says so (``fallback_reason``, ``note``).

    ``command`` may name a portfolio (planning/portfolio.py): its members run side by side,
    each plan validated, and the valid plan with the shortest makespan is the result
    (``chosen``, ``candidates``).

    A goal that already holds in the problem's initial state gets the empty plan without
    running the planner (LPG crashes on such problems; an empty plan is not "no plan")."""
    if problem.goal.holds(problem.init):
        return PlanningResult(True, output=EMPTY_PLAN_OUTPUT, command=command)
    portfolio = portfolio_named(command)
    if portfolio is not None:
        result = _plan_portfolio(portfolio, domain, problem, domain_path, problem_path, timeout,
                                 data_path, plan_format, epsilon, clock)
    else:
        result = _plan_once(domain, problem, domain_path, problem_path, command, timeout,
                            data_path, plan_format, epsilon, clock)
    result.command = command
    started = result.run is not None and (result.run.returncode is not None
                                          or result.run.failure.startswith("planner timed out"))
    if (result.ok or not fallback_command or not started
            or resolve_template(fallback_command) == resolve_template(command)):
        return result
    retry = _plan_once(domain, problem, domain_path, problem_path, fallback_command, timeout,
                       data_path, plan_format, epsilon, clock)
    retry.command = fallback_command
    if retry.ok:
        retry.fallback_reason = f"'{command}': {result.reason}"
    else:
        retry.reason = f"{result.reason}; fallback '{fallback_command}': {retry.reason}"
    return retry


def _plan_portfolio(portfolio: Portfolio, domain: Domain, problem: Problem, domain_path: str,
                    problem_path: str, timeout: float, data_path: str, plan_format: str,
                    epsilon: Optional[float], clock: Callable[[], float]) -> PlanningResult:
    """Every member at once (one thread each waiting on its planner process; each writes its
    own plan file); the best valid plan by makespan, whatever order they finished in."""
    began = clock()
    members = portfolio.members
    with ThreadPoolExecutor(max_workers=len(members)) as pool:
        futures = [pool.submit(_plan_once, domain, problem, domain_path, problem_path, member,
                               timeout, data_path, plan_format, epsilon, clock,
                               "planner_plan_%d.txt" % index)
                   for index, member in enumerate(members)]
        results = [future.result() for future in futures]
    candidates = [Candidate(member, r.ok, r.makespan if r.ok else 0.0, r.planning_time, r.reason)
                  for member, r in zip(members, results, strict=True)]
    chosen = best_candidate(candidates)
    if chosen is None:
        started = [r for r in results if r.run is not None and r.run.returncode is not None]
        result = PlanningResult(False, "; ".join("%s: %s" % (c.command, c.reason)
                                                  for c in candidates),
                                run=(started or results)[-1].run)
    else:
        result = results[chosen]
        result.chosen = members[chosen]
    result.candidates = candidates
    result.wall_time = clock() - began
    return result


def _plan_once(domain: Domain, problem: Problem, domain_path: str, problem_path: str, command: str,
               timeout: float, data_path: str, plan_format: str, epsilon: Optional[float],
               clock: Callable[[], float], plan_file: str = PLAN_FILE_NAME) -> PlanningResult:
    # the planner runs inside data_path, so relative paths must not reach it
    domain_path, problem_path = os.path.abspath(domain_path), os.path.abspath(problem_path)
    data_path = os.path.abspath(data_path or ".")
    plan_path = os.path.join(data_path, plan_file) if uses_plan_file(command) else ""
    try:
        argv = build_argv(command, domain_path, problem_path, plan_path)
    except PlannerCommandError as error:
        return PlanningResult(False, str(error))
    if plan_path:
        _remove_stale(plan_path)
    run = run_planner(argv, timeout, cwd=data_path, clock=clock)
    if run.failure:
        return PlanningResult(False, run.failure, run=run)
    output = _read_text(plan_path) or run.stdout
    plan_format = _format_for(command, plan_format, output)
    if epsilon is None:
        epsilon = VALIDATION_EPSILON.get(plan_format, DEFAULT_EPSILON)
    try:
        lines = read_plan_output(output, plan_format)
    except PlanReadError as error:
        if output is run.stdout or not run.stdout:
            return PlanningResult(False, _no_plan_reason(run, error), output=output, run=run)
        # LPG sometimes writes an empty plan file (seen with maximize metrics): try its stdout
        try:
            output = run.stdout
            lines = read_plan_output(output, plan_format)
        except PlanReadError as stdout_error:
            return PlanningResult(False, _no_plan_reason(run, stdout_error), output=output, run=run)
    try:
        steps = to_plan_steps(domain, problem, lines)
        verdict = validate_plan(domain, problem, steps, epsilon=epsilon)
    except (PlanReadError, PddlError, ValueError) as error:   # ValueError: GroundActionError
        return PlanningResult(False, f"the planner's plan does not fit the domain: {error}",
                              output=output, run=run)
    if not verdict.ok:
        return PlanningResult(False, f"the planner's plan is invalid: {verdict.reason}",
                              steps=steps, output=output, run=run)
    return PlanningResult(True, steps=steps, output=output, run=run)


def _format_for(command: str, plan_format: str, output: str) -> str:
    if plan_format != "auto":
        return plan_format
    words = resolve_template(command).split()
    program = os.path.basename(words[0]).lower() if words else ""
    return program if program in ("lpg", "kairos") else detect_format(output)


def _no_plan_reason(run: PlannerRun, error: Exception) -> str:
    if run.returncode is not None and run.returncode < 0:
        return f"planner crashed (signal {-run.returncode}): {_tail(run.stderr)}"
    if run.returncode:
        return f"planner exited with code {run.returncode} and no plan: {_tail(run.stderr or run.stdout)}"
    return f"planner found no plan ({error})"


def _tail(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "no output"


def _read_text(path: str) -> str:
    if not path or not os.path.isfile(path):
        return ""
    with open(path, encoding="utf-8", errors="replace") as stream:
        return stream.read()


def _remove_stale(path: str) -> None:
    # a plan left by an earlier run must never pass for this run's answer
    if os.path.exists(path):
        os.remove(path)
