"""Dispatch modes compared offline on any domain: makespan, replans, violations, idle time,
lower bound.

    python -m rosplan_multirobot.dispatch.compare DOMAIN PROBLEM [--plan FILE] [--noise 0.5]
        [--runs 200] [--robot-key v] [--modes multirobot,graph] [--json OUT]

The plan (a planner's output: LPG, POPF or Kairos text; without --plan the configured planner,
LPG by default, is run on the problem) runs in every dispatch mode in the discrete-event
simulator (dispatch/simulation.py), with realised duration = planned x factor: exact (factor 1,
one deterministic run) and noisy (factor uniform[1 - noise, 1 + noise], `runs` runs with seeds
0..runs-1; every mode sees the same factors in a run). The lower bound is the longest path
through the plan's partial order with the realised durations. The robot of each action is its
parameter named --robot-key (idle time is counted per robot): a key no operator of the domain
has is an error, and an operator without it that has a parameter of a robot type (a misspelt
key: its actions would belong to no robot) is named in a warning before anything runs.
`make bench-dispatch` is this comparison on the shipped simulations' plans.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import random
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from typing import Any, Callable, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple

from ..pddl import (
    Domain,
    GroundAction,
    PddlError,
    PlanStep,
    Problem,
    ground_action,
    load_domain,
    load_problem,
)
from ..pddl.grounding import HasObjects
from ..pddl.vocabulary import robot_key_problems
from ..planning.graph import build_plan_graph
from ..planning.readers import PlanReadError, read_plan_output
from ..planning.steps import to_plan_steps
from ..textfile import TextFileError, read_text
from .graph_order import precedences_from_plan_graph
from .modes import MODES
from .plan import DEFAULT_ROBOT_KEY, Precedence, robot_of_args
from .simulation import DispatchSimulation, RunResult

Row = Dict[str, Any]     # one line of the table: column name -> value (also its JSON)

MODE_ORDER = ["concurrent_on_completion", "sequential_on_completion", "sequential_timed",
              "concurrent_timed", "multirobot", "graph"]
EXACT = "exact"


class CompareError(ValueError):
    """The comparison cannot run: unreadable domain, problem or plan, or bad options."""


@dataclass
class Case:
    """One plan to compare: what the table calls it and what the simulator needs."""
    label: str
    domain: Domain
    problem: Problem
    steps: List[PlanStep]
    robot_key: str = DEFAULT_ROBOT_KEY
    warnings: Tuple[str, ...] = ()      # operators that seem to misspell the robot key


def read_steps(domain: Domain, problem: Problem, plan_path: str) -> List[PlanStep]:
    try:
        text = read_text(plan_path)
    except TextFileError as e:     # missing, not a regular file, not UTF-8 (with its line)
        raise CompareError("cannot read plan %s" % e) from e
    try:
        steps = to_plan_steps(domain, problem, read_plan_output(text))
    except (PlanReadError, ValueError) as e:
        raise CompareError("plan %s: %s" % (plan_path, e)) from e
    if not steps:
        raise CompareError("plan %s has no actions" % plan_path)
    return steps


def plan_with_planner(domain: Domain, problem: Problem, domain_path: str, problem_path: str, planner: str,
                      timeout: float) -> List[PlanStep]:
    from ..planning.planner import plan_problem
    with tempfile.TemporaryDirectory(prefix="dispatch-compare-") as data:
        # LPG -quality now and then prints an empty plan: its first-solution mode is the fallback
        result = plan_problem(domain, problem, domain_path, problem_path, planner, timeout, data,
                              fallback_command="lpg_first" if planner == "lpg" else "")
    if not result.ok:
        raise CompareError("planner '%s' found no plan for %s: %s"
                           % (planner, problem_path, result.reason))
    return result.steps


def load_case(domain_path: str, problem_path: str, plan_path: Optional[str] = None,
              robot_key: str = DEFAULT_ROBOT_KEY, label: Optional[str] = None,
              planner: str = "lpg", planner_timeout: float = 60.0) -> Case:
    try:
        domain = load_domain(domain_path)
        problem = load_problem(problem_path, domain)
    except (OSError, PddlError) as e:
        raise CompareError(str(e)) from e
    errors, warnings = robot_key_problems(domain, robot_key)
    if errors:     # before planning: a wrong key would make every robot's idle time nobody's
        raise CompareError("%s: %s (give --robot-key)" % (domain_path, errors[0]))
    steps = (read_steps(domain, problem, plan_path) if plan_path else
             plan_with_planner(domain, problem, domain_path, problem_path, planner, planner_timeout))
    return Case(label or "%s/%s" % (domain.name, problem.name), domain, problem, steps, robot_key,
                tuple(warnings))


def robots_of(case: Case) -> List[str]:
    found = []
    for step in case.steps:
        robot = robot_of_args(case.domain.actions[step.name.lower()].parameters, step.args,
                              case.robot_key)
        if robot is not None and robot not in found:
            found.append(robot)
    return found


class GraphCache:
    """The plan graph of the original plan is the same in every run: build it once."""

    def __init__(self, problem: Problem, steps: Sequence[PlanStep]) -> None:
        self.problem, self.steps = problem, steps
        self.first: Optional[List[Precedence]] = None

    def __call__(self, domain: Domain, problem: Problem, steps: Sequence[PlanStep]) -> List[Precedence]:
        if problem is self.problem and list(steps) == list(self.steps):
            if self.first is None:
                self.first = precedences_from_plan_graph(build_plan_graph(domain, problem, steps))
            return self.first
        return precedences_from_plan_graph(build_plan_graph(domain, problem, steps))


class GroundingCache:
    """Ground actions depend on the operator and the objects only, never on the state, and every
    run (replans included) grounds the same steps: build each once for all runs."""

    def __init__(self) -> None:
        self.actions: Dict[Tuple[int, str, Tuple[str, ...]], GroundAction] = {}

    def __call__(self, domain: Domain, problem: HasObjects, name: str, args: Sequence[str]) -> GroundAction:
        key = (id(domain), name, tuple(args))
        action = self.actions.get(key)
        if action is None:
            action = self.actions[key] = ground_action(domain, problem, name, args)
        return action


def noise_factors(seed: int, n: int, noise: float = 0.5) -> List[float]:
    rng = random.Random(seed)
    return [rng.uniform(1.0 - noise, 1.0 + noise) for _ in range(n)]


def noise_label(noise: float) -> str:
    return EXACT if noise == 0 else "uniform[%g,%g]" % (1.0 - noise, 1.0 + noise)


def p95(values: Sequence[float]) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]


def summarise(runs: Sequence[RunResult], bounds: Sequence[float]) -> Row:
    """Makespans over the runs that reached the goal (a failed run's end time means nothing)."""
    makespans = [r.makespan for r in runs if r.succeeded and r.goal_achieved]
    return {
        "runs": len(runs),
        "success_rate": len(makespans) / len(runs),
        "makespan_mean": statistics.fmean(makespans) if makespans else None,
        "makespan_p95": p95(makespans) if makespans else None,
        "replans_mean": statistics.fmean(r.replans for r in runs),
        "violations_mean": statistics.fmean(r.violations for r in runs),
        "idle_mean": statistics.fmean(r.idle_time for r in runs),
        "lower_bound_mean": statistics.fmean(bounds),
        "at_lower_bound": sum(r.succeeded and abs(r.makespan - b) < 1e-6
                              for r, b in zip(runs, bounds, strict=True)) / len(runs),
    }


def compare(case: Case, noises: Iterable[float] = (0.0, 0.5), runs: int = 200,
            modes: Sequence[str] = MODE_ORDER, late_tolerance: float = 1.0,
            timeout_factor: float = 2.0, max_replans: int = 10, replan_time: float = 0.0,
            log: Optional[logging.Logger] = None,
            progress: Optional[Callable[[Row], None]] = None) -> List[Row]:
    """One row per (noise, mode): the summary of its runs (noise 0: one exact run)."""
    unknown = [m for m in modes if m not in MODES]
    if unknown:
        raise CompareError("unknown dispatch mode(s) %s (known: %s)" % (", ".join(unknown),
                                                                       ", ".join(MODE_ORDER)))
    if runs < 1:
        raise CompareError("--runs must be at least 1")
    if log is None:
        log = logging.getLogger("dispatch.compare")
        log.setLevel(logging.CRITICAL)
    steps = case.steps
    graph = build_plan_graph(case.domain, case.problem, steps)
    cache, grounding = GraphCache(case.problem, steps), GroundingCache()
    rows: List[Row] = []
    for noise in noises:
        if not 0.0 <= noise < 1.0:
            raise CompareError("noise must be in [0, 1), got %g" % noise)
        factor_sets = ([[1.0] * len(steps)] if noise == 0 else
                       [noise_factors(seed, len(steps), noise) for seed in range(runs)])
        bounds = [graph.critical_path_length([s.duration * f for s, f in zip(steps, fs, strict=True)])
                  for fs in factor_sets]
        for mode in modes:
            t0 = time.perf_counter()
            outs = [DispatchSimulation(case.domain, case.problem, steps, mode, grounding,
                                       factors=fs, precedences_for=cache,
                                       late_tolerance=late_tolerance,
                                       action_timeout_factor=timeout_factor,
                                       max_replans=max_replans, replan_time=replan_time,
                                       log=log, robot_key=case.robot_key).run()
                    for fs in factor_sets]
            row = {"scenario": case.label, "actions": len(steps), "noise": noise_label(noise),
                   "mode": mode, "planned_makespan": max(s.start + s.duration for s in steps)}
            row.update(summarise(outs, bounds))
            row["wall_s"] = time.perf_counter() - t0
            rows.append(row)
            if progress is not None:
                progress(row)
    return rows


HEADER = ["scenario", "noise", "mode", "ok %", "makespan mean", "p95", "lower bound",
          "at LB %", "replans", "violations", "idle s"]


def _number(value: Optional[float]) -> str:
    return "-" if value is None else "%.2f" % value


def table_rows(results: Iterable[Row]) -> Iterator[List[str]]:
    for r in results:
        yield [r["scenario"], r["noise"], r["mode"], "%.0f" % (100 * r["success_rate"]),
               _number(r["makespan_mean"]), _number(r["makespan_p95"]),
               "%.2f" % r["lower_bound_mean"], "%.0f" % (100 * r["at_lower_bound"]),
               "%.2f" % r["replans_mean"], "%.2f" % r["violations_mean"], "%.1f" % r["idle_mean"]]


def text_table(results: Sequence[Row]) -> str:
    rows = [HEADER] + list(table_rows(results))
    widths = [max(len(row[i]) for row in rows) for i in range(len(HEADER))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) for row in rows)


def markdown_table(results: Sequence[Row]) -> str:
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(row) + " |" for row in table_rows(results)]
    return "\n".join(lines) + "\n"


def _modes(text: str) -> List[str]:
    return [m.strip() for m in text.split(",") if m.strip()]


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rosplan_multirobot.dispatch.compare",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("domain")
    parser.add_argument("problem")
    parser.add_argument("--plan", help="planner output to dispatch (default: run --planner)")
    parser.add_argument("--planner", default="lpg",
                        help="planner template or command line when no --plan is given")
    parser.add_argument("--planner-timeout", type=float, default=60.0)
    parser.add_argument("--noise", type=float, default=0.5,
                        help="noisy rows: duration x uniform[1-noise, 1+noise]; 0: exact only")
    parser.add_argument("--runs", type=int, default=200, help="runs per noisy row")
    parser.add_argument("--robot-key", default=DEFAULT_ROBOT_KEY,
                        help="the operator parameter naming the robot (default v)")
    parser.add_argument("--modes", type=_modes, default=MODE_ORDER,
                        help="comma-separated dispatch modes (default: all six)")
    parser.add_argument("--label", help="scenario name in the table (default DOMAIN/PROBLEM)")
    parser.add_argument("--late-tolerance", type=float, default=1.0)
    parser.add_argument("--action-timeout-factor", type=float, default=2.0)
    parser.add_argument("--max-replans", type=int, default=10)
    parser.add_argument("--replan-time", type=float, default=0.0)
    parser.add_argument("--json", help="also write the rows as JSON to this file")
    args = parser.parse_args(argv)
    try:
        case = load_case(args.domain, args.problem, args.plan, args.robot_key, args.label,
                         args.planner, args.planner_timeout)
        robots = robots_of(case)
        for warning in case.warnings:
            print("warning: %s: %s" % (args.domain, warning), file=sys.stderr)
        if not robots:
            print("warning: no action of the plan has a parameter ?%s: idle time counts no "
                  "robot (give --robot-key)" % args.robot_key, file=sys.stderr)
        noises = [0.0] + ([args.noise] if args.noise > 0 else [])
        rows = compare(case, noises, args.runs, args.modes, args.late_tolerance,
                       args.action_timeout_factor, args.max_replans, args.replan_time)
    except CompareError as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    print(text_table(rows))
    print("\n%s: %d actions, robots (?%s) %s; %d runs per noisy row"
          % (case.label, len(case.steps), args.robot_key, ", ".join(robots) or "none", args.runs))
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as f:
            json.dump({"config": vars(args), "robots": robots, "results": rows}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
