"""MAPF benchmark: nav's prioritized planner (space-time A*, exact heuristic, recovery) side
by side with pymapf 0.9.0 (pure-Python prioritized planning, fixed order) on MovingAI
instances, four_connected; plus the heading model's time per request on the seed's 8-robot
corridors map and the gain of recovery; then the complete search (nav/complete: LaCAM over
PIBT) on each map at the size issue 26 asks for, against LaCAM3 (C++, built outside the
project: LACAM=path/to/lacam3/build/main or --lacam), its vanilla LaCAM mode, and pymapf's
pure-Python PIBT and LaCAM, all in the same run.

  python bench/mapf.py --out build/bench/mapf.json [--mapf-dir DIR] [--budget 30] [--quick]
      [--lacam BIN] [--only prioritized|complete]

Maps are read from bench/mapf (copied from the MAPF benchmark, see its README; override with
--mapf-dir or NAV_MAPF_DIR). N grows 10, 50, 100, 200, 300, 400, ... per instance until a
run fails or exceeds the budget; pymapf runs in a subprocess stopped at the budget.
Every solution (ours, pymapf's and LaCAM3's) is checked by nav.grid.checker; one that fails the
check counts as a failure. LaCAM3's time is its own comp_time (solver only; ours likewise
excludes reading the files), the time ratio is a solver's time over LaCAM3's at equal N.
"""
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

from rosplan_multirobot.bench.mapf_batch import run_instance  # noqa: E402
from rosplan_multirobot.bench.mapf_complete import LACAM3_VARIANTS, judge, run_lacam3, run_ours  # noqa: E402
from rosplan_multirobot.bench.movingai import read_map, read_scen  # noqa: E402
from rosplan_multirobot.nav.cells import Grid  # noqa: E402
from rosplan_multirobot.nav.grid.checker import check_result_paths, find_conflicts  # noqa: E402
from rosplan_multirobot.nav.grid.navigator import GridNavigator  # noqa: E402
from rosplan_multirobot.nav.navigator import PlanRequest  # noqa: E402
from rosplan_multirobot.world import load_world  # noqa: E402

INSTANCES = [
    ("random-32-32-10", "random-32-32-10-random-1.scen"),
    ("empty-32-32", "empty-32-32-even-1.scen"),
    ("room-32-32-4", "room-32-32-4-random-1.scen"),
    ("warehouse-10-20-10-2-1", "warehouse-10-20-10-2-1-random-1.scen"),
    ("den520d", "den520d-random-1.scen"),
]
# Issue 26's sizes for the complete search. room-32-32-4's scenario holds 341 agents, fewer
# than the 400 asked: the run takes all of them and the row records the shortfall.
COMPLETE = [
    ("random-32-32-10", "random-32-32-10-random-1.scen", 461),
    ("empty-32-32", "empty-32-32-even-1.scen", 500),
    ("room-32-32-4", "room-32-32-4-random-1.scen", 400),
    ("warehouse-10-20-10-2-1", "warehouse-10-20-10-2-1-random-1.scen", 1000),
    ("den520d", "den520d-random-1.scen", 1000),
]
SIM2 = [("robot3", (1, 4), (9, 4)), ("robot4", (1, 7), (9, 2)), ("robot1", (1, 1), (9, 8)),
        ("robot5", (9, 1), (1, 6)), ("robot7", (9, 5), (1, 4)), ("robot6", (9, 3), (1, 8)),
        ("robot2", (1, 3), (9, 6)), ("robot8", (9, 7), (1, 2))]


def agent_counts(total):
    n = [10, 50, 100, 200, 300]
    while n[-1] + 100 <= total:
        n.append(n[-1] + 100)
    return [k for k in n if k <= total]


def run_pymapf(map_path, scen_path, n, budget, algorithm="pp"):
    cmd = [sys.executable, os.path.join(ROOT, "bench", "mapf_pymapf_run.py"), map_path, scen_path, str(n),
           algorithm, str(budget)]
    began = time.perf_counter()
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=budget + 5)
    except subprocess.TimeoutExpired:
        return {"success": False, "time_s": time.perf_counter() - began, "timed_out": True}
    if done.returncode != 0:
        return {"success": False, "time_s": None, "error": done.stderr.strip()[-300:]}
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if out["time_s"] > budget:
        out["success"], out["timed_out"] = False, True
    if out.get("paths"):
        grid = read_map(map_path)
        out["conflicts"] = check_result_paths(out.pop("paths"), grid.is_free)
        out["success"] = out["success"] and not out["conflicts"]
    return out


def bench_instances(mapf_dir, budget, quick):
    rows = []
    for name, scen in INSTANCES:
        map_path, scen_path = os.path.join(mapf_dir, name + ".map"), os.path.join(mapf_dir, scen)
        counts = agent_counts(len(read_scen(scen_path)))
        if quick:
            counts = counts[:2]
        ours_on, base_on = True, True
        for n in counts:
            if not (ours_on or base_on):
                break
            row = {"map": name, "agents": n}
            if ours_on:
                r = run_instance(map_path, scen_path, n, budget=budget)
                row["ours"] = {k: r[k] for k in ("success", "time_s", "attempts", "first_attempt_success",
                                                 "soc_ratio", "makespan", "conflicts", "reason")}
                ours_on = r["success"] and r["time_s"] <= budget
            if base_on:
                row["pymapf"] = run_pymapf(map_path, scen_path, n, budget)
                base_on = row["pymapf"]["success"]
            rows.append(row)
            print_row(row)
    return rows


def run_pymapf_judged(map_path, scen_path, n, budget, algorithm, lower_bound):
    """pymapf's PIBT or LaCAM on the first n agents, its paths judged like ours."""
    cmd = [sys.executable, os.path.join(ROOT, "bench", "mapf_pymapf_run.py"), map_path, scen_path, str(n),
           algorithm, str(budget)]
    row = {"solver": "pymapf-" + algorithm}
    began = time.perf_counter()
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=budget + 10)
    except subprocess.TimeoutExpired:
        row.update({"success": False, "time_s": time.perf_counter() - began, "timed_out": True})
        return row
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        row.update({"success": False, "time_s": None, "error": done.stderr.strip()[-300:]})
        return row
    out = json.loads(lines[-1])
    row["time_s"] = out["time_s"]
    if not out.get("paths"):
        row.update({"success": False, "conflicts": [], "error": "no solution"})
        return row
    grid, scen = read_map(map_path), read_scen(scen_path)[:n]
    paths = [[tuple(c) for c in p] for p in out["paths"]]
    row.update(judge(paths, [a.start for a in scen], [a.goal for a in scen], grid, lower_bound))
    if row["success"] and row["time_s"] > budget:
        row["success"], row["timed_out"] = False, True
    return row


def bench_complete(mapf_dir, budget, lacam, quick):
    """One block of rows per map at issue 26's size: ours, then each peer on the same agents."""
    rows = []
    for name, scen, target in COMPLETE:
        map_path, scen_path = os.path.join(mapf_dir, name + ".map"), os.path.join(mapf_dir, scen)
        n = min(target, len(read_scen(scen_path)))
        if quick:
            n = min(n, 100)
        block = [run_ours(map_path, scen_path, n, budget=budget)]
        lower = block[0]["lower_bound"]
        if lacam:
            for variant in LACAM3_VARIANTS:
                block.append(run_lacam3(lacam, map_path, scen_path, n, budget, variant, lower))
        for algorithm in ("pibt", "lacam"):
            block.append(run_pymapf_judged(map_path, scen_path, n, budget, algorithm, lower))
        ref = next((r for r in block if r["solver"] == "lacam3" and r["success"] and r.get("time_s")), None)
        for r in block:
            r.update({"map": name, "agents": n, "target_agents": target, "lower_bound": lower})
            r["ratio_vs_lacam3"] = (r["time_s"] / ref["time_s"] if ref and r["success"] else None)
            rows.append(r)
            print_complete_row(r)
    return rows


COMPLETE_HEADER = "%-24s %5s | %-15s %-6s %8s %6s %5s | %s" % (
    "map", "N", "solver", "solved", "time s", "SoC/LB", "mksp", "time / LaCAM3")


def print_complete_row(r):
    note = "" if r["agents"] >= r["target_agents"] else "  (scenario has %d of %d agents)" % (
        r["agents"], r["target_agents"])
    if r.get("timed_out"):
        note += "  (timed out)"
    elif not r["success"] and r.get("conflicts"):
        note += "  (check failed: %s)" % r["conflicts"][0]
    print("%-24s %5d | %-15s %-6s %8s %6s %5s | %s%s" % (
        r["map"], r["agents"], r["solver"], "yes" if r["success"] else "NO", fmt(r, "time_s", "%.3f"),
        fmt(r, "soc_ratio", "%.3f"), fmt(r, "makespan", "%d"), fmt(r, "ratio_vs_lacam3", "%.2fx"), note),
        flush=True)


def fmt(res, key, spec):
    if not res or res.get(key) is None:
        return "-"
    return spec % res[key]


def print_row(row):
    o, p = row.get("ours"), row.get("pymapf")
    ratio = "-"
    if o and p and o["success"] and p["success"] and o["time_s"] > 0:
        ratio = "%.0fx" % (p["time_s"] / o["time_s"])
    print("%-24s %5d | %-5s %8s %3s %6s %4s | %-5s %8s | %s" % (
        row["map"], row["agents"],
        fmt(o, "success", "%s"), fmt(o, "time_s", "%.3f"), fmt(o, "attempts", "%d"),
        fmt(o, "soc_ratio", "%.3f"), fmt(o, "makespan", "%d"),
        fmt(p, "success", "%s") + ("(timeout)" if p and p.get("timed_out") else ""),
        fmt(p, "time_s", "%.3f"), ratio), flush=True)


def bench_heading_corridors(repeats=20, clock=time.perf_counter):
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    times, cold, arrivals, problems = [], None, None, []
    for rep in range(repeats):
        planner = GridNavigator(Grid.from_world(world), motion_model="heading")
        outcomes = {}
        for robot, start, goal in SIM2:
            began = clock()
            outcomes[robot] = planner.plan(PlanRequest(robot, start, 0 if start[0] < 5 else 2, goal, 0))
            elapsed = clock() - began
            if rep == 0:
                cold = (cold or 0.0) + elapsed
            else:
                times.append(elapsed)
        if rep == 0:
            arrivals = {r: o.arrival_step for r, o in outcomes.items()}
            problems = find_conflicts({r: [(s.x, s.y) for s in o.steps] for r, o in outcomes.items()},
                                      is_free=planner.grid.is_free)
            if not all(o.success for o in outcomes.values()):
                problems.append("not all robots planned")
    return {"requests": len(SIM2), "mean_ms_per_request": 1000 * sum(times) / len(times),
            "max_ms_per_request": 1000 * max(times),
            "cold_ms_per_request": 1000 * cold / len(SIM2),
            "arrival_steps": arrivals, "makespan": max(arrivals.values()), "conflicts": problems}


def markdown(data):
    lines = []
    if data.get("complete"):
        lines += ["Complete search (LaCAM over PIBT, pure Python) against LaCAM3 (C++, `--no-star`: "
                  "first solution; `lacam3-vanilla`: `--no-all`) and pymapf, same instances, %.0f s "
                  "budget each." % data["budget_s"], "",
                  "| map | N | solver | solved | s | SoC/LB | makespan | time / LaCAM3 |",
                  "| --- | ---: | --- | --- | ---: | ---: | ---: | ---: |"]
        for r in data["complete"]:
            lines.append("| %s | %d | %s | %s | %s | %s | %s | %s |" % (
                r["map"], r["agents"], r["solver"], "yes" if r["success"] else "no",
                fmt(r, "time_s", "%.3f"), fmt(r, "soc_ratio", "%.3f"), fmt(r, "makespan", "%d"),
                fmt(r, "ratio_vs_lacam3", "%.2fx")))
        lines.append("")
    if not data.get("instances"):
        return "\n".join(lines) + "\n"
    lines += ["| map | N | ours ok | ours s | attempts | SoC/LB | makespan | pymapf ok | pymapf s | speed-up |",
             "| --- | ---: | --- | ---: | ---: | ---: | ---: | --- | ---: | ---: |"]
    for row in data["instances"]:
        o, p = row.get("ours"), row.get("pymapf")
        ratio = "-"
        if o and p and o["success"] and p["success"] and o["time_s"] > 0:
            ratio = "%.0fx" % (p["time_s"] / o["time_s"])
        lines.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            row["map"], row["agents"], fmt(o, "success", "%s"), fmt(o, "time_s", "%.3f"),
            fmt(o, "attempts", "%d"), fmt(o, "soc_ratio", "%.3f"), fmt(o, "makespan", "%d"),
            fmt(p, "success", "%s") + (" (timeout)" if p and p.get("timed_out") else ""),
            fmt(p, "time_s", "%.3f"), ratio))
    h = data["heading_corridors"]
    lines += ["", "Heading model, seed simulation 2 (8 robots, corridors): %.2f ms per request "
              "(max %.2f, first run incl. heuristics %.2f), makespan %d, conflicts %d." % (
                  h["mean_ms_per_request"], h["max_ms_per_request"], h["cold_ms_per_request"],
                  h["makespan"], len(h["conflicts"]))]
    rec = data["recovery"]
    lines += ["", "Batch recovery: %d of %d solved runs needed it (first attempt failed)." % (
        rec["batch_runs_rescued"], rec["batch_runs_solved"])]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "mapf.json"))
    ap.add_argument("--mapf-dir", default=os.environ.get("NAV_MAPF_DIR",
                                                         os.path.join(ROOT, "bench", "mapf")))
    ap.add_argument("--budget", type=float, default=30.0)
    ap.add_argument("--quick", action="store_true", help="two agent counts per map only")
    ap.add_argument("--lacam", default=os.environ.get("LACAM"),
                    help="LaCAM3 binary, built outside the project (default: $LACAM)")
    ap.add_argument("--only", choices=["prioritized", "complete"],
                    help="run one part only (default: both)")
    args = ap.parse_args()
    if args.lacam and not os.access(args.lacam, os.X_OK):
        ap.error("LaCAM3 binary %s is not an executable file" % args.lacam)
    data = {"budget_s": args.budget, "lacam3": args.lacam}
    if args.only != "complete":
        print("%-24s %5s | %-5s %8s %3s %6s %4s | %-5s %8s | %s" % (
            "map", "N", "ours", "time s", "att", "SoC/LB", "mksp", "pymapf", "time s", "speed-up"))
        instances = bench_instances(args.mapf_dir, args.budget, args.quick)
        solved = [r for r in instances if r.get("ours", {}).get("success")]
        data.update({
            "instances": instances,
            "heading_corridors": bench_heading_corridors(),
            "recovery": {"batch_runs_solved": len(solved),
                         "batch_runs_rescued": sum(1 for r in solved if not r["ours"]["first_attempt_success"])},
        })
        h = data["heading_corridors"]
        print("heading model, corridors (8 robots): %.2f ms/request (max %.2f, cold %.2f), makespan %d, "
              "conflicts %d" % (h["mean_ms_per_request"], h["max_ms_per_request"],
                                h["cold_ms_per_request"], h["makespan"], len(h["conflicts"])))
        print("recovery: %(batch_runs_rescued)d of %(batch_runs_solved)d solved batch runs needed it"
              % data["recovery"])
    if args.only != "prioritized":
        if not args.lacam:
            print("no LaCAM3 binary given (LACAM=path or --lacam): the complete search runs without it")
        print(COMPLETE_HEADER)
        data["complete"] = bench_complete(args.mapf_dir, args.budget, args.lacam, args.quick)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(data, f, indent=1)
    with open(os.path.splitext(args.out)[0] + ".md", "w") as f:
        f.write(markdown(data))
    print("wrote %s and %s" % (args.out, os.path.splitext(args.out)[0] + ".md"))


if __name__ == "__main__":
    main()
