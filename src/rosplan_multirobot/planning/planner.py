"""Plan a problem with an external temporal planner and accept only a valid plan."""
import os
import tempfile
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Tuple

from rosplan_multirobot.pddl import Domain, PddlError, PlanStep, Problem, validate_plan

from .bounds import SEPARATION, MakespanBound, makespan_lower_bound
from .commands import PlannerCommandError, build_argv, resolve_template, uses_plan_file
from .decompose import DECOMPOSE, GROUP_TEMPLATES, GroupPlan, Subproblem, plan_decomposed, plan_text
from .portfolio import PORTFOLIOS, Candidate, Portfolio, best_candidate, portfolio_named, settled, summary
from .readers import PlanReadError, detect_format, read_plan_output
from .runner import PlannerRun, run_planner
from .steps import makespan, to_plan_steps

PLAN_FILE_NAME = "planner_plan.txt"
MEMBER_PLAN_FILE = "planner_plan_%d.txt"   # a portfolio member's, by its index


def planner_files(data_path: str) -> List[str]:
    """Every file a planner run may write in data_path (LPG adds .SOL to its plan file)."""
    most = max(len(p.members) for p in PORTFOLIOS.values())
    names = [PLAN_FILE_NAME] + [MEMBER_PLAN_FILE % i for i in range(most)]
    return [os.path.join(data_path, name + suffix) for name in names for suffix in ("", ".SOL")]
# PDDL 2.1 lets each planner pick its separation of interfering happenings: LPG-td leaves
# 0.0002 s, POPF and Kairos 0.001 s; validating LPG's plans with 0.001 would reject them all.
VALIDATION_EPSILON = {"lpg": 0.0001}
DEFAULT_PORTFOLIO = "portfolio"     # what `decompose` plans with when the problem does not split
DEFAULT_EPSILON = 0.001


# what LPG-td prints once its search has a plan, before it prints the plan
LPG_SOLUTION_FOUND = "Solution found:"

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
    lower_bound: Optional[MakespanBound] = None   # the makespan bound a portfolio stopped on
    decomposition: str = ""                # what `decompose` did (planning/decompose.py)
    decomposed: bool = False               # whether the plan is decomposition's merged plan
    decomposition_failed: str = ""         # why a split problem's merged plan was not taken

    @property
    def path(self) -> str:
        """Which path produced the plan: the decomposition, a portfolio member or the command."""
        if self.decomposed:
            return self.decomposition
        if self.chosen:
            return "portfolio member %s" % self.chosen
        return self.command

    @property
    def portfolio_summary(self) -> str:
        """What `decompose` did, which portfolio member was chosen and what each returned ('' for
        a single template)."""
        parts = [self.decomposition] if self.decomposition else []
        if self.candidates:
            chosen = next((i for i, c in enumerate(self.candidates) if c.command == self.chosen),
                          None)
            parts.append(summary(self.candidates, chosen))
        if parts and self.lower_bound is not None and self.lower_bound.value > 0:
            parts.append("no plan is shorter than %.3f s" % self.lower_bound.value)
        return "; ".join(parts)

    @property
    def note(self) -> str:
        """One line on how the plan was found: '' normally, the fallback and its cause."""
        if self.fallback_reason:
            return "planned by the fallback %r after: %s" % (self.command, self.fallback_reason)
        if self.decomposition_failed and self.ok:
            return "planned by the portfolio after decomposition failed: %s" % (
                self.decomposition_failed)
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
    if (command or "").strip() == DECOMPOSE:
        result = _plan_decomposed(domain, problem, domain_path, problem_path, timeout, data_path,
                                  plan_format, epsilon, clock)
    elif portfolio is not None:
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
    own plan file); the best valid plan by makespan, whatever order they finished in. Members
    still running when the choice is settled by a plan at the problem's makespan lower bound
    are stopped."""
    began = clock()
    members = portfolio.members
    bound = makespan_lower_bound(domain, problem)
    stop = threading.Event()
    with ThreadPoolExecutor(max_workers=len(members)) as pool:
        futures = [pool.submit(_plan_once, domain, problem, domain_path, problem_path, member,
                               timeout, data_path, plan_format, epsilon, clock,
                               MEMBER_PLAN_FILE % index, stop)
                   for index, member in enumerate(members)]
        pending = set(futures)
        while pending:
            _done, pending = wait(pending, return_when=FIRST_COMPLETED)
            ended = [_candidate(member, future) if future.done() else None
                     for member, future in zip(members, futures, strict=True)]
            if pending and settled(ended, bound) is not None:
                stop.set()          # the members still running cannot change the choice
        results = [future.result() for future in futures]
    candidates = [_candidate(member, future) for member, future in zip(members, futures, strict=True)]
    chosen = best_candidate(candidates, bound)
    if chosen is None:
        started = [r for r in results if r.run is not None and r.run.returncode is not None]
        result = PlanningResult(False, "; ".join("%s: %s" % (c.command, c.reason)
                                                  for c in candidates),
                                run=(started or results)[-1].run)
    else:
        result = results[chosen]
        result.chosen = members[chosen]
    result.candidates = candidates
    result.lower_bound = bound
    result.wall_time = clock() - began
    return result


def _plan_decomposed(domain: Domain, problem: Problem, domain_path: str, problem_path: str,
                     timeout: float, data_path: str, plan_format: str, epsilon: Optional[float],
                     clock: Callable[[], float]) -> PlanningResult:
    """planning/decompose.py's merged plan when the problem splits and the merge is valid;
    otherwise the default portfolio on the whole problem, saying why (``decomposition``,
    ``note``). A part is planned by GROUP_TEMPLATES in turn (the first plan valid for it); a
    coupled part of several robots (doors) also by the portfolio when that plan is longer than
    the whole problem's makespan bound."""
    began = clock()
    bound = makespan_lower_bound(domain, problem)
    base = os.path.abspath(data_path or ".")
    with tempfile.TemporaryDirectory(prefix="decompose_", dir=base) as work:

        def plan_group(part: Subproblem, sub: Problem, path: str, plan_file: str) -> GroupPlan:
            if sub.goal.holds(sub.init):
                return GroupPlan(True, command="the empty plan")
            tried = []
            for template in GROUP_TEMPLATES:
                found = _plan_once(domain, sub, domain_path, path, template, timeout, work,
                                   plan_format, epsilon, clock, plan_file)
                tried.append((template, found))
                if found.ok:
                    break
            # A part of several robots (doors) is planned by the portfolio too, unless its first
            # plan ends within the whole problem's bound: then no better plan of the part could
            # shorten the merged plan.
            if len(part.robots) > 1 and not (found.ok and found.makespan <= bound.value
                                             + SEPARATION * bound.in_a_row):
                found = _plan_portfolio(PORTFOLIOS[DEFAULT_PORTFOLIO], domain, sub, domain_path,
                                        path, timeout, work, plan_format, epsilon, clock)
                tried.append((found.chosen, found))
            name, found = tried[-1]
            if not found.ok:
                return GroupPlan(False, reason="; ".join("%s: %s" % (n or DEFAULT_PORTFOLIO,
                                                                    f.reason) for n, f in tried))
            separation = epsilon if epsilon is not None else VALIDATION_EPSILON.get(
                _format_for(name, plan_format, found.output), DEFAULT_EPSILON)
            label = "%s (%s)" % (DEFAULT_PORTFOLIO, name) if found.candidates else name
            return GroupPlan(True, found.steps, command=label, epsilon=separation)

        outcome = plan_decomposed(domain, problem, plan_group, work, epsilon=epsilon)
        if outcome.ok:
            result = PlanningResult(True, steps=outcome.steps,
                                    output=plan_text(outcome.steps, outcome.summary),
                                    decomposition=outcome.summary, decomposed=True)
        else:
            result = _plan_portfolio(PORTFOLIOS[DEFAULT_PORTFOLIO], domain, problem, domain_path,
                                     problem_path, timeout, data_path, plan_format, epsilon, clock)
            result.decomposition = outcome.summary + "; planned by the portfolio"
            if outcome.groups:
                result.decomposition_failed = outcome.reason
    result.lower_bound = bound
    result.wall_time = clock() - began
    return result


def _candidate(member: str, future: "Future[PlanningResult]") -> Candidate:
    result = future.result()
    return Candidate(member, result.ok, result.makespan if result.ok else 0.0,
                     result.planning_time, result.reason)


def _plan_once(domain: Domain, problem: Problem, domain_path: str, problem_path: str, command: str,
               timeout: float, data_path: str, plan_format: str, epsilon: Optional[float],
               clock: Callable[[], float], plan_file: str = PLAN_FILE_NAME,
               stop: Optional[threading.Event] = None) -> PlanningResult:
    """One planner command on the problem, its plan validated. An LPG-td run that reports a
    solution but prints no plan line anywhere (it happens to a few runs in a hundred on small
    problems, the same command then finding the plan again) is run once more."""
    result = _run_and_read(domain, problem, domain_path, problem_path, command, timeout,
                           data_path, plan_format, epsilon, clock, plan_file, stop)
    if not result.ok and _lost_lpg_plan(command, result):
        result = _run_and_read(domain, problem, domain_path, problem_path, command, timeout,
                               data_path, plan_format, epsilon, clock, plan_file, stop)
    return result


def _lost_lpg_plan(command: str, result: PlanningResult) -> bool:
    """Whether LPG-td ended normally saying it found a solution, and no text held a plan."""
    run = result.run
    return (run is not None and run.returncode == 0 and not result.steps
            and _format_for(command, "auto", run.stdout) == "lpg"
            and LPG_SOLUTION_FOUND in run.stdout)


def _run_and_read(domain: Domain, problem: Problem, domain_path: str, problem_path: str,
                  command: str, timeout: float, data_path: str, plan_format: str,
                  epsilon: Optional[float], clock: Callable[[], float], plan_file: str,
                  stop: Optional[threading.Event]) -> PlanningResult:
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
        _remove_stale(plan_path + ".SOL")
    run = run_planner(argv, timeout, cwd=data_path, clock=clock, stop=stop)
    if run.failure:
        return PlanningResult(False, run.failure, run=run)
    # LPG-td now and then leaves its -out file without the plan, or cut short (an empty file
    # with maximize metrics, a truncated one at random), while the same plan is complete in
    # <out>.SOL or on stdout: each text is tried in turn and the first valid plan is taken.
    texts = [text for text in (_read_text(plan_path), _read_text(plan_path + ".SOL")
                               if plan_path else "", run.stdout) if text]
    failures: List[Tuple[PlanningResult, bool]] = []
    for output in dict.fromkeys(texts or [run.stdout]):
        result, read = _judge(domain, problem, command, output, plan_format, epsilon, run)
        if result.ok:
            return result
        failures.append((result, read))
    # a plan that was read but is wrong says more than a text without a plan
    return next((f for f, read in failures if read), failures[-1][0])


def _judge(domain: Domain, problem: Problem, command: str, output: str, plan_format: str,
           epsilon: Optional[float], run: PlannerRun) -> Tuple[PlanningResult, bool]:
    """The plan in one planner text, read and validated, and whether the text held plan
    lines at all."""
    plan_format = _format_for(command, plan_format, output)
    if epsilon is None:
        epsilon = VALIDATION_EPSILON.get(plan_format, DEFAULT_EPSILON)
    try:
        lines = read_plan_output(output, plan_format)
    except PlanReadError as error:
        return PlanningResult(False, _no_plan_reason(run, error), output=output, run=run), False
    try:
        steps = to_plan_steps(domain, problem, lines)
        verdict = validate_plan(domain, problem, steps, epsilon=epsilon)
    except (PlanReadError, PddlError, ValueError) as error:   # ValueError: GroundActionError
        return PlanningResult(False, f"the planner's plan does not fit the domain: {error}",
                              output=output, run=run), True
    if not verdict.ok:
        return PlanningResult(False, f"the planner's plan is invalid: {verdict.reason}",
                              steps=steps, output=output, run=run), True
    return PlanningResult(True, steps=steps, output=output, run=run), True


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
