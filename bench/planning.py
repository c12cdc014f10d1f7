"""make bench-planning: planning time and makespan of every shipped problem, then of generated
warehouse problems with 8, 16, 32, 50 and 100 robots, for every planner template, the default
portfolio and `decompose`, plans validated.

    python bench/planning.py [--out build/bench/planning.json] [--fleets 8 16 32 50 100]
                             [--planners lpg_first lpg lpg_bounded kairos kairos_first portfolio
                                         decompose]
                             [--large-planners decompose] [--seed-planners ...] [--no-seeds]

Fleets larger than MONOLITHIC_FLEET (32) robots are planned by --large-planners only: no
planner of the whole problem plans them within its limit (at 32 the portfolio falls back after
a minute), so running them would only add their timeouts. Every row gives the makespan lower
bound (planning/bounds.py), the makespan's ratio to it, and whether the plan is valid for the
whole problem by the project's validator (pddl/validate.py), checked again here. The fleet
target (issue 32): `decompose` plans 32, 50 and 100 robots in at most 5 s wall each with a
makespan within 1.25 x the bound. --door-fleets (32 50 100) adds rows of the same fleets with a
closed dock door per 10 robots, each leading to a loading bay to visit (the coupled part of
the decomposition), planned by the --large-planners.

Warehouse problems come from domains/warehouse/generate.py (written beside the JSON). Each run
goes through plan_problem, so a figure is for a valid plan only; "CPU s" is the planner's own
CPU time (less sensitive than wall time to other load on a shared machine). `lpg_first` and
`kairos_first` are the first plans of the same searches that `lpg` and `kairos` go on improving:
their times are the first-plan latencies. The mission's default planner has to plan 16 robots
in at most 5 s wall with a makespan within 10 % of LPG -quality's (`lpg`), and plan no shipped
problem (travel, doors sim1/sim2, blocks2, rover) worse than `lpg` does.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import tempfile
import time
from types import ModuleType
from typing import Dict, List, Optional, Sequence

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:
    import rosplan_multirobot.planning  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))
from rosplan_multirobot.bench.planner_runs import POPF_ROVER_MAKESPAN, measure  # noqa: E402
from rosplan_multirobot.pddl import load_domain, load_problem, validate_plan  # noqa: E402
from rosplan_multirobot.planning import DEFAULT_COMMAND, TEMPLATES  # noqa: E402
from rosplan_multirobot.planning.bounds import makespan_lower_bound  # noqa: E402
from rosplan_multirobot.planning.decompose import DECOMPOSE  # noqa: E402
from rosplan_multirobot.planning.planner import plan_problem  # noqa: E402

DOMAIN = os.path.join(ROOT, "domains", "doors", "domain.pddl")
LATENCY_TARGET_S = 5.0          # wall seconds at 16 robots
MAKESPAN_TOLERANCE = 0.10       # of LPG -quality's makespan
MONOLITHIC_FLEET = 32           # the largest fleet every planner is run on
FLEET_TARGET = (32, 50, 100)    # issue 32: these fleets planned by `decompose` ...
FLEET_WALL_S = 5.0              # ... in at most this many wall seconds each
FLEET_BOUND_RATIO = 1.25        # ... with a makespan at most this many times the lower bound
DOOR_ROBOTS = 10                # a door row has one dock door (and loading bay) per 10 robots


def _generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "warehouse_generate", os.path.join(ROOT, "domains", "warehouse", "generate.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def default_template() -> str:
    """The name of the planner template or portfolio the planner interface uses by default."""
    from rosplan_multirobot.planning.portfolio import PORTFOLIOS
    if DEFAULT_COMMAND in PORTFOLIOS or DEFAULT_COMMAND in TEMPLATES:
        return DEFAULT_COMMAND
    return next((name for name, text in TEMPLATES.items() if text == DEFAULT_COMMAND),
                DEFAULT_COMMAND)


def valid_for_problem(domain, problem, steps) -> str:
    """'yes' when the plan is valid for the whole problem with the 0.001 s separation of Kairos
    and POPF, 'yes (0.0001 s)' with LPG-td's only, else 'no: why'."""
    verdict = validate_plan(domain, problem, steps, epsilon=0.001)
    if verdict.ok:
        return "yes"
    fine = validate_plan(domain, problem, steps, epsilon=0.0001)
    return "yes (0.0001 s)" if fine.ok else "no: " + verdict.reason


def door_count(robots: int) -> int:
    """The dock doors of a fleet's door row: one per DOOR_ROBOTS robots, at least one."""
    return max(1, robots // DOOR_ROBOTS)


def plan_warehouses(fleets: List[int], planners: List[str], out_dir: str,
                    timeout: float, large_planners: Optional[List[str]] = None,
                    door_fleets: Sequence[int] = ()) -> List[Dict]:
    generate = _generator()
    domain = load_domain(DOMAIN)
    rows = []
    runs = [(robots, 0) for robots in fleets] + [(robots, door_count(robots))
                                                 for robots in door_fleets]
    for robots, doors in runs:
        name = "warehouse_%d" % robots + ("_doors%d" % doors if doors else "")
        path = os.path.join(out_dir, name + ".pddl")
        began = time.monotonic()
        with open(path, "w") as f:
            f.write(generate.warehouse_problem(robots, doors=doors))
        problem = load_problem(path, domain)
        bound = makespan_lower_bound(domain, problem).value
        print("  %s: written and parsed in %.1f s (%d facts), bound %.3f s"
              % (name, time.monotonic() - began, len(problem.init.facts), bound), flush=True)
        chosen_planners = (planners if robots <= MONOLITHIC_FLEET and not doors
                           or large_planners is None
                           else [p for p in planners if p in large_planners])
        for planner in chosen_planners:
            with tempfile.TemporaryDirectory(prefix="bench_planning_") as data_path:
                before = os.times()
                result = plan_problem(domain, problem, DOMAIN, path, planner, timeout, data_path)
                after = os.times()
            cpu = (after.children_user + after.children_system
                   - before.children_user - before.children_system)
            valid = valid_for_problem(domain, problem, result.steps) if result.ok else "no plan"
            rows.append({"problem": name, "robots": robots, "doors": doors,
                         "stations": robots * generate.STATIONS_PER_ROBOT,
                         "planner": planner, "ok": result.ok,
                         "planning_time_s": round(result.planning_time, 3),
                         "cpu_s": round(cpu, 3), "makespan_s": round(result.makespan, 3),
                         "actions": len(result.steps), "reason": result.reason,
                         "chosen": result.chosen, "path": result.path if result.ok else "",
                         "note": result.note, "valid": valid, "lower_bound_s": bound,
                         "bound_ratio": (round(result.makespan / bound, 4)
                                         if result.ok and bound > 0 else None)})
            print("  %-22s %-12s %s" % (
                name, planner, "%.2f s wall, %.2f s CPU, makespan %.3f" % (
                    result.planning_time, cpu, result.makespan) if result.ok
                else "no plan: " + result.reason), flush=True)
            if result.portfolio_summary:
                print("    " + result.portfolio_summary, flush=True)
            if result.note:
                print("    " + result.note, flush=True)
    for row in rows:
        quality = next((r for r in rows if r["problem"] == row["problem"]
                        and r["planner"] == "lpg" and r["ok"]), None)
        row["makespan_vs_lpg_quality"] = (round(row["makespan_s"] / quality["makespan_s"], 3)
                                          if quality and row["ok"] else None)
    return rows


def verdict(rows: List[Dict], planner: str) -> Dict:
    """The latency target of the default planner at 16 robots."""
    row = next((r for r in rows if r["robots"] == 16 and not r["doors"]
                and r["planner"] == planner), None)
    if row is None:
        return {"planner": planner, "measured": False}
    ratio = row["makespan_vs_lpg_quality"]
    return {"planner": planner, "measured": True, "wall_s": row["planning_time_s"],
            "makespan_vs_lpg_quality": ratio,
            "meets_target": bool(row["ok"] and row["planning_time_s"] <= LATENCY_TARGET_S
                                 and ratio is not None and ratio <= 1 + MAKESPAN_TOLERANCE)}


def fleet_verdict(rows: List[Dict], planner: str = DECOMPOSE) -> Dict:
    """The fleet target of issue 32: FLEET_TARGET robots planned by `planner` within
    FLEET_WALL_S, makespan within FLEET_BOUND_RATIO x the bound, valid for the whole problem."""
    fleets = {}
    for row in rows:
        if row["robots"] not in FLEET_TARGET or row["planner"] != planner:
            continue
        fleets[row["problem"]] = bool(
            row["ok"] and row["valid"].startswith("yes")
            and row["planning_time_s"] <= FLEET_WALL_S
            and row["bound_ratio"] is not None and row["bound_ratio"] <= FLEET_BOUND_RATIO)
    measured = sorted({r["robots"] for r in rows if r["robots"] in FLEET_TARGET
                       and r["planner"] == planner})
    return {"planner": planner, "measured": measured, "meets_target": fleets,
            "all_met": measured == sorted(FLEET_TARGET) and all(fleets.values())}


def shipped_verdict(rows: List[Dict], planner: str) -> Dict:
    """Whether `planner` plans every shipped problem at least as well as LPG -quality (`lpg`)."""
    worse = []
    for row in rows:
        if row["planner"] != planner:
            continue
        quality = next((r for r in rows if r["problem"] == row["problem"]
                        and r["planner"] == "lpg" and r["ok"]), None)
        if quality is None:
            continue
        if not row["ok"] or row["makespan_s"] > quality["makespan_s"] + 0.01:
            worse.append(row["problem"])
    measured = any(r["planner"] == planner for r in rows)
    return {"planner": planner, "measured": measured, "worse_than_lpg": worse,
            "no_worse_plans": measured and not worse}


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "planning.json"))
    parser.add_argument("--fleets", type=int, nargs="*", default=[8, 16, 32, 50, 100])
    parser.add_argument("--planners", nargs="*",
                        default=["lpg_first", "lpg", "lpg_bounded", "kairos", "kairos_first",
                                 "portfolio", DECOMPOSE])
    parser.add_argument("--large-planners", nargs="*", default=[DECOMPOSE],
                        help="the planners (of --planners) run on fleets over %d robots"
                        % MONOLITHIC_FLEET)
    parser.add_argument("--door-fleets", type=int, nargs="*", default=list(FLEET_TARGET),
                        help="fleets also planned with dock doors (one per %d robots) by the "
                        "--large-planners" % DOOR_ROBOTS)
    parser.add_argument("--seed-planners", nargs="*",
                        default=["lpg_first", "lpg", "lpg_bounded", "kairos", "kairos_first",
                                 "portfolio", DECOMPOSE])
    parser.add_argument("--timeout", type=float, default=60.0, help="wall s per planner run")
    parser.add_argument("--no-seeds", action="store_true", help="only the warehouse problems")
    args = parser.parse_args(argv)
    out_dir = os.path.dirname(os.path.abspath(args.out))
    warehouse_dir = os.path.join(out_dir, "warehouse")
    os.makedirs(warehouse_dir, exist_ok=True)

    seed_rows = [] if args.no_seeds else measure(args.seed_planners)
    print("warehouse problems (domains/warehouse/generate.py, %s):" % warehouse_dir)
    rows = plan_warehouses(args.fleets, args.planners, warehouse_dir, args.timeout,
                           args.large_planners, args.door_fleets)
    default = default_template()
    target = verdict(rows, default)
    shipped = shipped_verdict(seed_rows, default)
    fleet = fleet_verdict(rows)
    shipped_decomposed = shipped_verdict(seed_rows, DECOMPOSE)
    with open(args.out, "w") as stream:
        json.dump({"popf_rover_makespan_s": POPF_ROVER_MAKESPAN, "runs": seed_rows,
                   "warehouse": rows, "default_planner": default, "target": target,
                   "shipped_problems": shipped, "fleet_target": fleet,
                   "shipped_problems_decompose": shipped_decomposed}, stream, indent=2)

    if seed_rows:
        print("| problem | planner | valid plan | planning time (s) | makespan (s) | actions |")
        print("|---|---|---|---|---|---|")
        for row in seed_rows:
            status = "yes" if row["ok"] else "no: " + row["reason"]
            print("| %s | %s | %s | %.3f | %.3f | %d |" % (
                row["problem"], row["planner"], status, row["planning_time_s"],
                row["makespan_s"], row["actions"]))
        print("rover: POPF (seed) makespan %.3f s" % POPF_ROVER_MAKESPAN)
        print()
    lines = ["| robots | stations | doors | planner | valid plan | wall s | CPU s | makespan (s) | "
             "bound (s) | / bound | vs -quality | actions | path |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        ok = row["valid"] if row["ok"] else "no: " + row["reason"]
        ratio = "-" if row["makespan_vs_lpg_quality"] is None else "%.2f" % row[
            "makespan_vs_lpg_quality"]
        lines.append("| %d | %s | %d | %s%s | %s | %.2f | %.2f | %s | %.3f | %s | %s | %d | %s |" % (
            row["robots"], row["stations"], row["doors"], row["planner"],
            " (default)" if row["planner"] == default else "", ok, row["planning_time_s"],
            row["cpu_s"], "%.3f" % row["makespan_s"] if row["ok"] else "-",
            row["lower_bound_s"], "-" if row["bound_ratio"] is None else "%.3f" % row[
                "bound_ratio"], ratio, row["actions"], row["path"] or "-"))
    print("\n".join(lines))
    if fleet["measured"]:
        print("%s on %s robots (<= %g s wall, <= %.2f x bound, valid): %s" % (
            DECOMPOSE, ", ".join(map(str, FLEET_TARGET)), FLEET_WALL_S, FLEET_BOUND_RATIO,
            ", ".join("%s %s" % (k, "met" if v else "MISSED")
                      for k, v in fleet["meets_target"].items())))
    if shipped_decomposed["measured"]:
        print("%s on the shipped problems: %s" % (
            DECOMPOSE, "no plan worse than LPG -quality's" if shipped_decomposed["no_worse_plans"]
            else "worse than LPG -quality on " + ", ".join(shipped_decomposed["worse_than_lpg"])))
    if target["measured"] and target["makespan_vs_lpg_quality"] is None:
        print("default planner %s at 16 robots: %.2f s wall (lpg not run or without a plan: "
              "the makespan target is not judged)" % (default, target["wall_s"]))
    elif target["measured"]:
        print("default planner %s at 16 robots: %.2f s wall, makespan %s x LPG -quality's: %s"
              % (default, target["wall_s"], target["makespan_vs_lpg_quality"],
                 "meets the target (<= %g s, <= %.2f x)" % (LATENCY_TARGET_S,
                                                             1 + MAKESPAN_TOLERANCE)
                 if target["meets_target"] else "MISSES the target"))
    if shipped["measured"]:
        print("default planner %s on the shipped problems: %s" % (
            default, "no plan worse than LPG -quality's" if shipped["no_worse_plans"]
            else "worse than LPG -quality on " + ", ".join(shipped["worse_than_lpg"])))
    md = os.path.splitext(args.out)[0] + ".md"
    with open(md, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote %s and %s" % (args.out, md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
