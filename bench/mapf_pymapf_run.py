"""Baseline runner for bench/mapf.py: plan the first N agents of a MovingAI scenario with
pymapf 0.9.0 and print one JSON line. Run in a subprocess so the caller can stop it at the time
budget.

  python bench/mapf_pymapf_run.py MAP SCEN N [pp|pibt|lacam] [BUDGET_S]

pp: PrioritizedPlanning (fixed order, the default); pibt: PIBT; lacam: LaCAM (first solution),
both given the budget as their own time limit too."""
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from pymapf.algorithms import PIBT, LaCAM, PrioritizedPlanning  # noqa: E402
from pymapf.core import Agent, GridMap, MAPFProblem  # noqa: E402

from rosplan_multirobot.bench.movingai import read_map, read_scen  # noqa: E402


def make_solver(algorithm, budget):
    if algorithm == "pp":
        return PrioritizedPlanning()
    if algorithm == "pibt":
        return PIBT(time_limit=budget)
    if algorithm == "lacam":
        return LaCAM(time_limit=budget)
    raise SystemExit("unknown pymapf algorithm %r (pp, pibt, lacam)" % algorithm)


def main(map_path, scen_path, n, algorithm="pp", budget=None):
    solver = make_solver(algorithm, budget)
    grid = read_map(map_path)
    rows = [[0 if grid.free[y * grid.width + x] else 1 for x in range(grid.width)]
            for y in range(grid.height)]
    agents = [Agent("a%d" % i, (a.start[1], a.start[0]), (a.goal[1], a.goal[0]))
              for i, a in enumerate(read_scen(scen_path)[:n])]
    began = time.perf_counter()
    solution = solver.solve(MAPFProblem(GridMap(rows), agents))
    elapsed = time.perf_counter() - began
    out = {"success": solution is not None, "time_s": elapsed}
    if solution is not None:
        # back to (x, y) cells, agent order, for the independent checker
        out["paths"] = [[(c, r) for r, c in solution.paths["a%d" % i]] for i in range(n)]
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), *sys.argv[4:5],
         *(float(b) for b in sys.argv[5:6]))
