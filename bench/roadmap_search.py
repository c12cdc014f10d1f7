"""Roadmap search benchmark: the roadmap backend's prioritized planning by safe intervals
(RoadmapPlanner, safe_intervals=True, the default) side by side with the tick-by-tick search it
replaced (safe_intervals=False), on the same batches in one run.

A batch is every robot of a random mission on the warehouse (worlds/warehouse.yaml,
execution/fleet.random_mission) asking at once, parked on its start: RoadmapNavigator.plan_batch
with the complete search off and no time budget, so that the time is prioritized planning's
alone. Per search and fleet size, over the seeded missions: requests planned, wall time per
batch and per request, expansions per request, the sum of planned arrival times, and whether
every reserved trajectory passes the sampled checker.

  python bench/roadmap_search.py --out build/bench/roadmap_search.json [--sizes 8,16]
      [--missions 5]

Also writes the table as Markdown next to the JSON (roadmap_search.md).
"""
import argparse
import json
import os
import random
import statistics
import sys
import time
from typing import Any, Dict, List

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

from rosplan_multirobot.execution.fleet import random_mission  # noqa: E402
from rosplan_multirobot.nav.navigator import PlanRequest  # noqa: E402
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator, check_trajectories  # noqa: E402
from rosplan_multirobot.world import World, load_world  # noqa: E402

SAFETY = 0.46
SEARCHES = {"intervals": True, "ticks": False}


def run_batch(world: World, size: int, seed: int, intervals: bool, cache: RoadmapCache) -> Dict[str, Any]:
    mission = random_mission(world, size, random.Random(seed))
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY, robots=list(mission.starts),
                           open_doors=list(world.doors))
    nav.planner.safe_intervals = intervals
    nav.complete.enabled = False
    nav.prioritized_time_limit = 0.0
    for robot, (cell, heading) in mission.starts.items():
        assert nav.park_on(robot, cell, heading).success
    requests = [PlanRequest(r, mission.starts[r][0], mission.starts[r][1], mission.goals[r][0])
                for r in mission.starts]
    began = time.perf_counter()
    answers = nav.plan_batch(requests)
    seconds = time.perf_counter() - began
    planned = [a for a in answers if a.success]
    safe = check_trajectories(nav.trajectories(), SAFETY, sample_step=0.05,
                              free=nav.roadmap.free).ok
    return {"robots": size, "seed": seed, "planned": len(planned), "seconds": seconds,
            "expansions": sum(a.expansions for a in answers),
            "sum_arrival_s": sum(a.duration for a in planned), "checker_ok": safe}


def summarise(search: str, rows: List[Dict[str, Any]]) -> Dict[str, Any]:
    requests = sum(r["robots"] for r in rows)
    return {"search": search, "robots": rows[0]["robots"], "missions": len(rows),
            "planned": "%d/%d" % (sum(r["planned"] for r in rows), requests),
            "batch_s": statistics.mean(r["seconds"] for r in rows),
            "ms_per_request": 1000 * sum(r["seconds"] for r in rows) / requests,
            "expansions_per_request": sum(r["expansions"] for r in rows) / requests,
            "sum_arrival_s": statistics.mean(r["sum_arrival_s"] for r in rows),
            "checker_ok": all(r["checker_ok"] for r in rows)}


def table(summary: List[Dict[str, Any]]) -> str:
    lines = ["| search | robots | missions | planned | s per batch | ms per request | "
             "expansions per request | sum of arrivals s | checker |",
             "|---|---|---|---|---|---|---|---|---|"]
    for s in summary:
        lines.append("| %s | %d | %d | %s | %.2f | %.1f | %.0f | %.1f | %s |" % (
            s["search"], s["robots"], s["missions"], s["planned"], s["batch_s"],
            s["ms_per_request"], s["expansions_per_request"], s["sum_arrival_s"],
            "ok" if s["checker_ok"] else "CONFLICT"))
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "roadmap_search.json"))
    ap.add_argument("--sizes", default="8,16")
    ap.add_argument("--missions", type=int, default=5)
    args = ap.parse_args()
    world = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
    cache = RoadmapCache(os.path.join(ROOT, "build", "cache", "roadmap"))
    rows, summary = [], []
    for size in [int(s) for s in args.sizes.split(",")]:
        for search, intervals in SEARCHES.items():
            done = []
            for seed in range(args.missions):
                row = dict(run_batch(world, size, seed, intervals, cache), search=search)
                print("%-9s %2d robots mission %d: %s planned, %.2f s" % (
                    search, size, seed, row["planned"], row["seconds"]), flush=True)
                done.append(row)
            rows += done
            summary.append(summarise(search, done))
    text = table(summary)
    print(text)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump({"summary": summary, "rows": rows}, f, indent=1)
    with open(os.path.splitext(args.out)[0] + ".md", "w") as f:
        f.write(text + "\n")
    return 0 if all(s["checker_ok"] for s in summary) else 1


if __name__ == "__main__":
    sys.exit(main())
