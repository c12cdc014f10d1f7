"""Dispatch modes compared offline: makespan, replans, violations, idle time, lower bound.

Every seed plan (D1 sim1 POPF, D2 blocks POPF, D3 rover LPG -n 1 and LPG -quality) runs in every mode in the
discrete-event simulator with realised duration = planned x factor: exact (factor 1, one run,
deterministic) and noisy (uniform [0.5, 1.5], `--runs` runs with seeds 0..runs-1; every mode sees
the same factors in a run). The lower bound is the longest path through the plan's partial order
with the realised durations.
"""
import argparse
import json
import logging
import os
import random
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

from rosplan_multirobot.dispatch import MODES  # noqa: E402
from rosplan_multirobot.dispatch.graph_order import precedences_from_plan_graph  # noqa: E402
from rosplan_multirobot.dispatch.simulation import DispatchSimulation  # noqa: E402
from rosplan_multirobot.pddl import ground_action, load_domain, load_problem  # noqa: E402
from rosplan_multirobot.planning.graph import build_plan_graph  # noqa: E402
from rosplan_multirobot.planning.readers import read_plan_output  # noqa: E402
from rosplan_multirobot.planning.steps import to_plan_steps  # noqa: E402

SCENARIOS = [
    ("D1 sim1", "doors/domain.pddl", "doors/sim1.pddl", "doors_sim1_popf.plan"),
    ("D2 blocks", "blocks2/domain.pddl", "blocks2/problem.pddl", "blocks2_popf.plan"),
    ("D3 rover", "rover/domain.pddl", "rover/problem.pddl", "rover_lpg_seed1.plan"),
    # LPG -quality -cputime 10 -seed 1: the plan to hold against POPF's 98.916 s (seed D3)
    ("D3 rover quality", "rover/domain.pddl", "rover/problem.pddl", "rover_lpg_quality_seed1.plan"),
]
MODE_ORDER = ["concurrent_on_completion", "sequential_on_completion", "sequential_timed",
              "concurrent_timed", "multirobot", "graph"]


def load(domain_file, problem_file, plan_file):
    domain = load_domain(os.path.join(ROOT, "domains", domain_file))
    problem = load_problem(os.path.join(ROOT, "domains", problem_file), domain)
    with open(os.path.join(ROOT, "test", "unit", "data", "plans", plan_file)) as f:
        steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
    return domain, problem, steps


class GraphCache:
    """The plan graph of the original plan is the same in every run: build it once."""

    def __init__(self, problem, steps):
        self.problem, self.steps = problem, steps
        self.first = None

    def __call__(self, domain, problem, steps):
        if problem is self.problem and list(steps) == list(self.steps):
            if self.first is None:
                self.first = precedences_from_plan_graph(build_plan_graph(domain, problem, steps))
            return self.first
        return precedences_from_plan_graph(build_plan_graph(domain, problem, steps))


class GroundingCache:
    """Ground actions depend on the operator and the objects only, never on the state, and every
    run (replans included) grounds the same steps: build each once for all 200 x 6 runs."""

    def __init__(self):
        self.actions = {}

    def __call__(self, domain, problem, name, args):
        key = (id(domain), name, tuple(args))
        action = self.actions.get(key)
        if action is None:
            action = self.actions[key] = ground_action(domain, problem, name, args)
        return action


def noise_factors(seed, n):
    rng = random.Random(seed)
    return [rng.uniform(0.5, 1.5) for _ in range(n)]


def p95(values):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]


def summarise(runs, bounds):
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


def bench(runs, late_tolerance, timeout_factor, max_replans, replan_time):
    quiet = logging.getLogger("bench.dispatch")
    quiet.setLevel(logging.CRITICAL)
    results = []
    for label, domain_file, problem_file, plan_file in SCENARIOS:
        domain, problem, steps = load(domain_file, problem_file, plan_file)
        graph = build_plan_graph(domain, problem, steps)
        cache = GraphCache(problem, steps)
        grounding = GroundingCache()
        for noise in ("exact", "uniform[0.5,1.5]"):
            n = 1 if noise == "exact" else runs
            factor_sets = [[1.0] * len(steps)] if noise == "exact" else [
                noise_factors(seed, len(steps)) for seed in range(n)]
            bounds = [graph.critical_path_length([s.duration * f for s, f in zip(steps, fs, strict=True)])
                      for fs in factor_sets]
            for mode in MODE_ORDER:
                t0 = time.perf_counter()
                outs = [DispatchSimulation(domain, problem, steps, mode, grounding, factors=fs,
                                           precedences_for=cache, late_tolerance=late_tolerance,
                                           action_timeout_factor=timeout_factor,
                                           max_replans=max_replans, replan_time=replan_time,
                                           log=quiet).run()
                        for fs in factor_sets]
                row = {"scenario": label, "actions": len(steps), "noise": noise, "mode": mode,
                       "planned_makespan": max(s.start + s.duration for s in steps)}
                row.update(summarise(outs, bounds))
                row["wall_s"] = time.perf_counter() - t0
                results.append(row)
    return results


HEADER = ["scenario", "noise", "mode", "ok %", "makespan mean", "p95", "lower bound",
          "at LB %", "replans", "violations", "idle s"]


def number(value):
    return "-" if value is None else "%.2f" % value


def table_rows(results):
    for r in results:
        yield [r["scenario"], r["noise"], r["mode"], "%.0f" % (100 * r["success_rate"]),
               number(r["makespan_mean"]), number(r["makespan_p95"]),
               "%.2f" % r["lower_bound_mean"], "%.0f" % (100 * r["at_lower_bound"]),
               "%.2f" % r["replans_mean"], "%.2f" % r["violations_mean"], "%.1f" % r["idle_mean"]]


def text_table(results):
    rows = [HEADER] + list(table_rows(results))
    widths = [max(len(row[i]) for row in rows) for i in range(len(HEADER))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) for row in rows)


def markdown_table(results):
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(row) + " |" for row in table_rows(results)]
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "dispatch.json"))
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--late-tolerance", type=float, default=1.0)
    parser.add_argument("--action-timeout-factor", type=float, default=2.0)
    parser.add_argument("--max-replans", type=int, default=10)
    parser.add_argument("--replan-time", type=float, default=0.0)
    args = parser.parse_args(argv)
    assert set(MODE_ORDER) == set(MODES)
    t0 = time.perf_counter()
    results = bench(args.runs, args.late_tolerance, args.action_timeout_factor,
                    args.max_replans, args.replan_time)
    config = {"runs": args.runs, "late_tolerance_s": args.late_tolerance,
              "action_timeout_factor": args.action_timeout_factor,
              "max_replans": args.max_replans, "replan_time_s": args.replan_time,
              "replanning": "plan repair (remaining actions re-dispatched from the current state)",
              "wall_s": time.perf_counter() - t0}
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump({"config": config, "results": results}, f, indent=2)
    md_path = os.path.splitext(args.out)[0] + ".md"
    with open(md_path, "w") as f:
        f.write(markdown_table(results))
    print(text_table(results))
    print("\n%d runs per noisy row; late tolerance %.1f s; timeout factor %.1f; wrote %s and %s "
          "(%.1f s)" % (args.runs, args.late_tolerance, args.action_timeout_factor, args.out,
                        md_path, config["wall_s"]))


if __name__ == "__main__":
    main()
