"""The complete search (nav/complete: LaCAM over PIBT) on MovingAI instances, and LaCAM3
(Okumura, AAMAS 2024; C++, built outside the project) on the same instances for comparison.

Every solution, ours and the peer's, goes through the same independent checker
(nav/grid/checker.py) plus a start/goal check, and its sum of costs and makespan are computed here
from the paths, so the rows compare like with like: a solution that fails the check is a
failure whatever the solver says.

  python -m rosplan_multirobot.bench.mapf_complete --map M.map --scen M.scen -n 400 [--budget 30]
      [--lacam /path/to/lacam3/build/main]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from rosplan_multirobot.nav.cells import Cell, Grid
from rosplan_multirobot.nav.complete import MapfGraph, SearchParams, solve
from rosplan_multirobot.nav.grid.checker import check_result_paths

from .movingai import read_map, read_scen

# LaCAM3's command lines: its defaults without the anytime part (stop at the first solution,
# like ours), and vanilla LaCAM (--no-all: no Monte-Carlo generator, threads, scatter,
# refiner), the same algorithm as ours
LACAM3_VARIANTS = {"lacam3": ["--no-star"], "lacam3-vanilla": ["--no-all"]}
_CELL = re.compile(r"\((\d+),(\d+)\)")
Row = Dict[str, Any]    # one solver's row of the table


def judge(paths: Optional[Sequence[Sequence[Cell]]], starts: Sequence[Cell], goals: Sequence[Cell],
          grid: Grid, lower_bound: Optional[int]) -> Row:
    """Check `paths` (cells per agent, from step 0) and measure them. Returns success,
    conflicts (the checker's findings and wrong endpoints), sum of costs, SoC/LB, makespan."""
    problems = check_result_paths(paths, grid.is_free) if paths is not None else ["no paths"]
    if paths is not None:
        if len(paths) != len(starts):
            problems.append("%d paths for %d agents" % (len(paths), len(starts)))
        for a, (p, s, g) in enumerate(zip(paths, starts, goals, strict=False)):
            if not p or tuple(p[0]) != tuple(s) or tuple(p[-1]) != tuple(g):
                problems.append("agent %d: path runs %s -> %s, instance says %s -> %s"
                                % (a, p[0] if p else None, p[-1] if p else None, s, g))
                if len(problems) >= 20:
                    break
    ok = not problems
    soc: Optional[int] = None
    makespan: Optional[int] = None
    if ok and paths is not None:      # no problems: there are paths
        lengths = [len(trim(p, g)) - 1 for p, g in zip(paths, goals, strict=True)]
        soc, makespan = sum(lengths), max(lengths, default=0)
    return {"success": ok, "conflicts": problems[:20], "sum_of_costs": soc,
            "soc_ratio": soc / lower_bound if soc is not None and lower_bound else None,
            "makespan": makespan}


def trim(path: Sequence[Cell], goal: Cell) -> Sequence[Cell]:
    """The path without the waits at its goal at the end (they cost nothing)."""
    end = len(path)
    while end > 1 and tuple(path[end - 1]) == tuple(goal) and tuple(path[end - 2]) == tuple(goal):
        end -= 1
    return path[:end]


def load(map_path: str, scen_path: str, n: int) -> Tuple[Grid, List[Cell], List[Cell]]:
    grid = read_map(map_path)
    scen = read_scen(scen_path)
    if n > len(scen):
        raise ValueError("%s has %d agents, asked for %d" % (scen_path, len(scen), n))
    return grid, [a.start for a in scen[:n]], [a.goal for a in scen[:n]]


def run_ours(map_path: str, scen_path: str, n: int, budget: float = 30.0, seed: int = 0,
             clock: Callable[[], float] = time.perf_counter) -> Row:
    """Our complete search on the first n agents; time = graph, distance tables and search."""
    grid, starts, goals = load(map_path, scen_path, n)
    began = clock()
    graph = MapfGraph.from_grid(grid)
    result = solve(graph, [graph.vertex(c) for c in starts], [graph.vertex(c) for c in goals],
                   SearchParams(seed=seed, time_limit=budget), clock=clock)
    elapsed = clock() - began
    paths = None if result.paths is None else [graph.cells(p) for p in result.paths]
    row = {"solver": "ours", "time_s": elapsed, "lower_bound": result.lower_bound,
           "status": result.status.value, "explored": result.explored,
           "iterations": result.iterations, "reason": result.reason}
    row.update(judge(paths, starts, goals, grid, result.lower_bound))
    if row["success"] and elapsed > budget:
        row["success"], row["timed_out"] = False, True
    return row


def parse_lacam3_result(text: str, n: int) -> Tuple[Dict[str, str], Optional[List[List[Cell]]]]:
    """LaCAM3's result file -> (fields, per-agent cell paths or None). The solution is one line
    per timestep, `t:(x,y),(x,y),...` with one cell per agent."""
    fields, configs, in_solution = {}, [], False
    for line in text.splitlines():
        if in_solution:
            head, sep, rest = line.partition(":")
            if sep and head.strip().isdigit():
                configs.append([(int(x), int(y)) for x, y in _CELL.findall(rest)])
            continue
        if line.startswith("solution="):
            in_solution = True
            continue
        key, sep, value = line.partition("=")
        if sep:
            fields[key.strip()] = value.strip()
    if not configs or any(len(c) != n for c in configs):
        return fields, None
    return fields, [[c[a] for c in configs] for a in range(n)]


def run_lacam3(binary: str, map_path: str, scen_path: str, n: int, budget: float = 30.0,
               variant: str = "lacam3", lower_bound: Optional[int] = None) -> Row:
    """Run the LaCAM3 binary on the first n agents; time = its own comp_time (solver only, as
    ours). The solution is read back from its output file and checked like ours."""
    grid, starts, goals = load(map_path, scen_path, n)
    with tempfile.TemporaryDirectory(prefix="lacam3_") as tmp:
        out = os.path.join(tmp, "result.txt")
        cmd = [binary, "-m", map_path, "-i", scen_path, "-N", str(n), "-t", str(int(budget)),
               "-o", out, "-v", "0"] + LACAM3_VARIANTS[variant]
        began = time.perf_counter()
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=budget + 30)
        except subprocess.TimeoutExpired:
            return {"solver": variant, "success": False, "timed_out": True,
                    "time_s": time.perf_counter() - began, "wall_s": time.perf_counter() - began}
        except OSError as err:
            return {"solver": variant, "success": False, "time_s": None, "error": str(err)}
        wall = time.perf_counter() - began
        text = ""
        if os.path.exists(out):
            with open(out) as f:
                text = f.read()
    fields, paths = parse_lacam3_result(text, n)
    row: Row = {"solver": variant, "wall_s": wall, "returncode": done.returncode}
    try:
        row["time_s"] = float(fields["comp_time"]) / 1000.0
    except (KeyError, ValueError):
        row["time_s"] = None
    if fields.get("solved") != "1" or paths is None:
        row.update({"success": False, "conflicts": [],
                    "error": "not solved (rc %d) %s" % (done.returncode, done.stderr.strip()[-200:])})
        return row
    if lower_bound is None:
        lower_bound = int(fields.get("soc_lb", 0)) or None
    row["lower_bound"] = lower_bound
    row.update(judge(paths, starts, goals, grid, lower_bound))
    if row["success"] and row["time_s"] is not None and row["time_s"] > budget:
        row["success"], row["timed_out"] = False, True
    return row


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--map", required=True)
    ap.add_argument("--scen", required=True)
    ap.add_argument("-n", "--agents", type=int, default=10)
    ap.add_argument("--budget", type=float, default=30.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--lacam", default=os.environ.get("LACAM"), help="LaCAM3 binary (or $LACAM)")
    ap.add_argument("--json", help="write the rows here")
    args = ap.parse_args(argv)
    try:
        rows = [run_ours(args.map, args.scen, args.agents, args.budget, args.seed)]
        if args.lacam:
            for variant in LACAM3_VARIANTS:
                rows.append(run_lacam3(args.lacam, args.map, args.scen, args.agents, args.budget,
                                       variant, rows[0]["lower_bound"]))
    except (OSError, ValueError) as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    for r in rows:
        print("%-15s solved=%s time=%s SoC/LB=%s makespan=%s%s" % (
            r["solver"], r["success"], "%.3fs" % r["time_s"] if r.get("time_s") is not None else "-",
            "%.3f" % r["soc_ratio"] if r.get("soc_ratio") else "-", r.get("makespan"),
            (" CONFLICTS: " + "; ".join(r["conflicts"])) if r.get("conflicts") else ""))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0 if rows[0]["success"] else 1


if __name__ == "__main__":
    sys.exit(main())
