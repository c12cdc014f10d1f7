"""Dispatch modes compared offline: makespan, replans, violations, idle time, lower bound.

Every seed plan (D1 sim1 POPF, D2 blocks POPF, D3 rover LPG -n 1 and LPG -quality) through
rosplan_multirobot.dispatch.compare (what `python -m rosplan_multirobot.dispatch.compare` runs on
a user's own domain): every mode in the discrete-event simulator with realised duration =
planned x factor, exact (factor 1, one run) and noisy (uniform [0.5, 1.5], `--runs` runs with seeds
0..runs-1; every mode sees the same factors in a run). The lower bound is the longest path
through the plan's partial order with the realised durations.
"""
import argparse
import json
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

from rosplan_multirobot.dispatch import MODES  # noqa: E402
from rosplan_multirobot.dispatch.compare import (  # noqa: E402
    MODE_ORDER,
    compare,
    load_case,
    markdown_table,
    text_table,
)

# label, domain, problem, plan (test/unit/data/plans), the operators' robot parameter
SCENARIOS = [
    ("D1 sim1", "doors/domain.pddl", "doors/sim1.pddl", "doors_sim1_popf.plan", "v"),
    ("D2 blocks", "blocks2/domain.pddl", "blocks2/problem.pddl", "blocks2_popf.plan", "r"),
    ("D3 rover", "rover/domain.pddl", "rover/problem.pddl", "rover_lpg_seed1.plan", "rover"),
    # LPG -quality -cputime 10 -seed 1: the plan to hold against POPF's 98.916 s (seed D3)
    ("D3 rover quality", "rover/domain.pddl", "rover/problem.pddl",
     "rover_lpg_quality_seed1.plan", "rover"),
]
NOISE = 0.5


def bench(runs, late_tolerance, timeout_factor, max_replans, replan_time):
    results = []
    for label, domain_file, problem_file, plan_file, robot_key in SCENARIOS:
        case = load_case(os.path.join(ROOT, "domains", domain_file),
                         os.path.join(ROOT, "domains", problem_file),
                         os.path.join(ROOT, "test", "unit", "data", "plans", plan_file),
                         robot_key=robot_key, label=label)
        results += compare(case, (0.0, NOISE), runs, MODE_ORDER, late_tolerance, timeout_factor,
                           max_replans, replan_time)
    return results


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
