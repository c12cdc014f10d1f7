"""Batch runs on MovingAI instances.

  python -m rosplan_multirobot.bench.mapf_batch --map M.map --scen M.scen -n 100 [--model four_connected]
      [--restarts 50] [--seed 0] [--budget 30] [--json out.json]

Plans the first N agents of the scenario, checks the result with the independent conflict
checker and prints success, planning time, sum of costs / lower bound and makespan.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any, Callable, Dict, Optional, Sequence

from rosplan_multirobot.nav.grid.batch import BatchAgent, plan_batch
from rosplan_multirobot.nav.grid.checker import check_result_paths
from rosplan_multirobot.nav.grid.motion import make_model

from .movingai import read_map, read_scen


def run_instance(map_path: str, scen_path: str, n: int, model_name: str = "four_connected",
                 restarts: int = 50, seed: int = 0, budget: float = 30.0,
                 clock: Callable[[], float] = time.perf_counter) -> Dict[str, Any]:
    grid = read_map(map_path)
    scen = read_scen(scen_path)
    if n > len(scen):
        raise ValueError("%s has %d agents, asked for %d" % (scen_path, len(scen), n))
    model = make_model(model_name, grid)
    agents = [BatchAgent(a.start, a.goal) for a in scen[:n]]
    result = plan_batch(model, agents, restarts=restarts, seed=seed, clock=clock, budget=budget)
    lower = sum(model.distances_to(a.goal)[0][model.state(a.start, a.heading)] for a in agents)
    cells = [None if p is None else [(x, y) for x, y, _ in p] for p in result.paths]
    problems = check_result_paths(cells, grid.is_free) if result.success else []
    return {
        "map": grid.name, "agents": n, "model": model_name,
        "success": result.success and not problems, "time_s": result.planning_time,
        "attempts": result.attempts, "first_attempt_success": result.first_attempt_success,
        "sum_of_costs": result.sum_of_costs if result.success else None,
        "lower_bound": lower,
        "soc_ratio": result.sum_of_costs / lower if result.success and lower else None,
        "makespan": result.makespan if result.success else None,
        "expansions": result.expansions, "conflicts": problems,
        "reason": result.reason,
    }


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--map", required=True)
    ap.add_argument("--scen", required=True)
    ap.add_argument("-n", "--agents", type=int, default=10)
    ap.add_argument("--model", default="four_connected", choices=["four_connected", "heading"])
    ap.add_argument("--restarts", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--budget", type=float, default=30.0)
    ap.add_argument("--json", help="write the result here")
    args = ap.parse_args(argv)
    try:
        row = run_instance(args.map, args.scen, args.agents, args.model, args.restarts,
                           args.seed, args.budget)
    except (OSError, ValueError) as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    print("%s N=%d %s: success=%s time=%.3fs attempts=%d SoC/LB=%s makespan=%s" % (
        row["map"], row["agents"], row["model"], row["success"], row["time_s"], row["attempts"],
        "%.3f" % row["soc_ratio"] if row["soc_ratio"] else "-", row["makespan"]))
    if row["conflicts"]:
        print("CONFLICTS: %s" % "; ".join(row["conflicts"]))
    elif not row["success"]:
        print("failed: %s" % row["reason"])
    if args.json:
        with open(args.json, "w") as f:
            json.dump(row, f, indent=1)
    return 0 if row["success"] else 1


if __name__ == "__main__":
    sys.exit(main())
