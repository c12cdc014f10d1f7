"""Fleet benchmark: random missions on the warehouse (worlds/warehouse.yaml) with 8, 16 and 32
robots, both nav backends, driven through the robots' executor in the simulator core without ROS
(execution/simulated.run_fleet: path followers with speeds +-30 %, a 20 Hz loop, progress
reports 0.1 s late, local repair, yield moves, contacts counted by the physics).

Per backend and fleet size, over the seeded missions: success rate (every robot reached every
goal), makespan against the lower bound (the slowest robot's single-robot time: its shortest
path on the grid, alone, at its own speed), the sum of arrival times against the sum of those
single-robot times, local repairs, replans (a goal handed out again after its goto gave up),
yield moves, robot-robot and robot-wall contacts, and wall-clock planning time per request.

  python bench/fleet.py --out build/bench/fleet.json [--sizes 8,16,32] [--missions 20]
      [--backends grid,roadmap] [--first 0] [--worlds warehouse,generated:20] [--stopped 0,2]
  python bench/fleet.py --out build/bench/fleet.json --merge part1.json part2.json

`--worlds generated:K` adds K generated warehouses (scenario/warehouses.py, seeds 0..K-1, one
world per seed and fleet size, issue 26): rack blocks, one-cell aisles, dead ends, a one-cell
door corridor to rooms; each runs its generated scenario's mission (starts in the staging area
and the rooms, at least five robots crossing the corridor, some each way; the door open, as no
robot here works it), summarised over the K worlds per backend, size and number of stopped
drives. `--stopped 0,2` runs every mission as it is and with two drives stopped half-way (each
robot's first drive; in a generated world two of the robots crossing the door, one each way).
bench/fleet_generated.py (make bench-fleet-generated) runs the generated worlds alone.

Also writes the table as Markdown next to the JSON (fleet.md). Both files are rewritten after
every mission, so a run stopped part-way keeps the rows it finished (the row of a size still
running has "complete": false and counts the missions it has).
"""
import argparse
import json
import math
import os
import random
import statistics
import sys
import time
from typing import Any, List, Optional, Sequence, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

from rosplan_multirobot.angles import heading_of_yaw  # noqa: E402
from rosplan_multirobot.execution.fleet import FleetOptions, Mission, random_mission  # noqa: E402
from rosplan_multirobot.execution.simulated import run_fleet  # noqa: E402
from rosplan_multirobot.nav.grid.navigator import GridNavigator  # noqa: E402
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator  # noqa: E402
from rosplan_multirobot.scenario.warehouses import crossing_robots, generate_warehouse, warehouse_scenario  # noqa: E402
from rosplan_multirobot.world import World, load_world  # noqa: E402

SAFETY = 0.46     # m between robot centres for the roadmap: two 0.18 m discs and 5 cm each
SPEED = 0.5       # m/s, nominal maximum speed of the robots


def navigator(backend: str, world: World, robots: List[str], cache: RoadmapCache) -> Any:
    if backend == "grid":
        return GridNavigator.from_world(world, robots=robots, doors_passable=False,
                                        open_doors=list(world.doors))
    return RoadmapNavigator(world, cache=cache, safety_distance=SAFETY, robots=robots,
                            open_doors=list(world.doors))


def single_robot_time(world: World, start: Tuple[int, int], goals: List[Tuple[int, int]],
                      speed: float) -> float:
    """Seconds a robot alone needs for its goals: the cells of the shortest grid paths at its
    maximum speed (a lower bound: no turns, no acceleration)."""
    cells, here = 0, start
    for goal in goals:
        cells += world.move_distances(here)[goal]
        here = goal
    return cells * world.resolution / speed


def generated_mission(seed: int, size: int) -> Tuple[World, Mission, List[str]]:
    """The generated warehouse of (seed, size), its scenario as a mission (each robot from its
    start waypoint, facing its yaw, to its goal waypoint) and the robots crossing the door
    corridor, those going in and out alternating."""
    house = generate_warehouse(seed, size)
    scenario = warehouse_scenario(house)
    world = house.world
    starts = {r: (world.waypoints[spec["start"]], heading_of_yaw(0.0))
              for r, spec in scenario["robots"].items()}
    goals = {r: [world.waypoints[w]] for r, w in scenario["goals"]["robots"].items()}
    ways = crossing_robots(house, scenario)
    ins = [r for r, d in ways.items() if d == "in"]
    outs = [r for r, d in ways.items() if d == "out"]
    pairs = zip(ins[:len(outs)], outs[:len(ins)], strict=True)
    order = [r for pair in pairs for r in pair] + ins[len(outs):] + outs[len(ins):]
    return world, Mission(starts, goals), order


def run_one(backend: str, world: World, size: int, seed: int, cache: RoadmapCache,
            stopped: int = 0, mission: Optional[Mission] = None,
            stop_first: Sequence[str] = (), label: str = "warehouse") -> dict:
    """One mission: the random mission of `seed` on `world`, or `mission` when given; `stopped`
    robots (the first of `stop_first`, then drawn with the seed) stop half-way on their first
    drive."""
    rng = random.Random(seed)
    if mission is None:
        mission = random_mission(world, size, rng)
    factors = {r: 1.0 + 0.3 * rng.uniform(-1, 1) for r in mission.starts}
    victims = list(stop_first)[:stopped]
    others = sorted(r for r in mission.starts if r not in victims)
    victims += random.Random(seed + 7).sample(others, max(0, stopped - len(victims)))
    nav = navigator(backend, world, list(mission.starts), cache)
    options = FleetOptions(speed=SPEED, speed_factors=factors, physics_step=0.01,
                           control_period=0.05, report_delay=0.1, until=600.0,
                           fail_drives={r: 1 for r in victims})
    began = time.perf_counter()
    report = run_fleet(world, nav, mission, options)
    wall = time.perf_counter() - began
    alone = {r: single_robot_time(world, mission.starts[r][0], mission.goals[r],
                                  SPEED * factors[r]) for r in mission.starts}
    row = {"world": label, "map": world.name, "stopped": stopped, "stopped_robots": victims,
           "backend": backend, "robots": size, "seed": seed, "success": report.all_arrived,
           "arrived": sum(report.arrived.values()), "robot_robot": report.robot_robot,
           "robot_wall": report.robot_wall, "repairs": report.repairs, "replans": report.replans,
           "yields": report.yields, "requests": report.requests,
           "planning_ms_per_request": 1000 * statistics.mean(report.planning_seconds)
           if report.planning_seconds else 0.0,
           "planning_ms_max": 1000 * max(report.planning_seconds, default=0.0),
           "lower_bound_s": max(alone.values()), "sum_lower_bounds_s": sum(alone.values()),
           "makespan_s": report.makespan if report.all_arrived else None,
           "sum_arrivals_s": sum(report.arrivals.values()) if report.all_arrived else None,
           "wall_s": wall, "failures": dict(list(report.failures.items())[:3])}
    return row


def summarise(rows: List[dict]) -> dict:
    ok = [r for r in rows if r["success"]]
    ratio = [r["makespan_s"] / r["lower_bound_s"] for r in ok if r["lower_bound_s"] > 0]
    sum_ratio = [r["sum_arrivals_s"] / r["sum_lower_bounds_s"] for r in ok
                 if r["sum_lower_bounds_s"] > 0]
    times = [r["planning_ms_per_request"] for r in rows]
    return {
        "world": rows[0].get("world", "warehouse"), "stopped": rows[0].get("stopped", 0),
        "backend": rows[0]["backend"], "robots": rows[0]["robots"], "missions": len(rows),
        "success_rate": len(ok) / len(rows),
        "makespan_s": statistics.mean([r["makespan_s"] for r in ok]) if ok else math.nan,
        "makespan_over_lb": statistics.mean(ratio) if ratio else math.nan,
        "sum_over_lb": statistics.mean(sum_ratio) if sum_ratio else math.nan,
        "repairs": statistics.mean(r["repairs"] for r in rows),
        "replans": statistics.mean(r["replans"] for r in rows),
        "yields": statistics.mean(r["yields"] for r in rows),
        "robot_robot": sum(r["robot_robot"] for r in rows),
        "robot_wall": sum(r["robot_wall"] for r in rows),
        "planning_ms_per_request": statistics.mean(times),
        "planning_ms_max": max(r["planning_ms_max"] for r in rows),
        "wall_s": sum(r["wall_s"] for r in rows),
    }


COLUMNS = [("world", "world", "%s"), ("backend", "backend", "%s"), ("robots", "robots", "%d"),
           ("stopped", "stopped drives", "%d"),
           ("missions", "missions", "%d"), ("success_rate", "success", "%.0f %%"),
           ("makespan_s", "makespan s", "%.1f"), ("makespan_over_lb", "makespan / LB", "%.2f"),
           ("sum_over_lb", "sum arrivals / sum LB", "%.2f"),
           ("repairs", "local repairs", "%.1f"), ("replans", "replans", "%.2f"),
           ("yields", "pushes (yield moves)", "%.1f"), ("robot_robot", "contacts r-r", "%d"),
           ("robot_wall", "r-wall", "%d"), ("planning_ms_per_request", "plan ms/req", "%.1f"),
           ("planning_ms_max", "max ms", "%.0f"), ("wall_s", "wall s", "%.0f")]


def fmt(row: dict, key: str, f: str) -> str:
    v = row.get(key, {"world": "warehouse", "stopped": 0}.get(key))
    if key == "success_rate":
        return f % (100 * v)
    return "-" if isinstance(v, float) and math.isnan(v) else f % v


def table(summaries: List[dict]) -> str:
    lines = ["| " + " | ".join(c[1] for c in COLUMNS) + " |",
             "|" + "---|" * len(COLUMNS)]
    for s in summaries:
        lines.append("| " + " | ".join(fmt(s, k, f) for k, _, f in COLUMNS) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "fleet.json"))
    ap.add_argument("--sizes", default="8,16,32")
    ap.add_argument("--missions", type=int, default=20)
    ap.add_argument("--backends", default="grid,roadmap")
    ap.add_argument("--first", type=int, default=0,
                    help="index of the first mission (to split one size over several runs)")
    ap.add_argument("--worlds", default="warehouse",
                    help="comma-separated: warehouse (worlds/warehouse.yaml, --missions random "
                         "missions) and/or generated:K (K generated warehouses, seeds 0..K-1)")
    ap.add_argument("--stopped", default="0",
                    help="comma-separated numbers of drives stopped half-way per mission")
    ap.add_argument("--merge", nargs="+", metavar="JSON",
                    help="only summarise the missions of these earlier outputs into --out")
    args = ap.parse_args()
    if args.merge:
        merge(args.merge, args.out)
        return
    cache = RoadmapCache(os.path.join(ROOT, "build", "cache", "roadmap"))
    rows: List[dict] = []
    summaries: List[dict] = []
    stopped_counts = [int(s) for s in args.stopped.split(",")]
    for kind in args.worlds.split(","):
        for backend in args.backends.split(","):
            for size in (int(s) for s in args.sizes.split(",")):
                for stopped in stopped_counts:
                    runs = missions_of(kind, size, args.first, args.missions)
                    batch: List[dict] = []
                    for label, seed, world, mission, stop_first in runs:
                        row = run_one(backend, world, size, seed, cache, stopped, mission,
                                      stop_first, label)
                        batch.append(row)
                        print("%s %s %2d robots, %d stopped, mission %d (%s): %s, %d/%d arrived, "
                              "contacts %d+%d, repairs %d, replans %d, %.1f ms/request, %.0f s wall"
                              % (label, backend, size, stopped, seed, world.name,
                                 "ok" if row["success"] else "FAILED", row["arrived"], size,
                                 row["robot_robot"], row["robot_wall"], row["repairs"],
                                 row["replans"], row["planning_ms_per_request"], row["wall_s"]),
                              flush=True)
                        # after every mission: a run stopped part-way keeps what it measured
                        partial = dict(summarise(batch), complete=len(batch) == len(runs))
                        write(args.out, summaries + [partial], rows + batch)
                    rows += batch
                    summaries.append(dict(summarise(batch), complete=True))
                    print(table(summaries[-1:]), flush=True)
    print()
    print(table(summaries))


def missions_of(kind: str, size: int, first: int, count: int) -> List[Tuple[str, int, World, Optional[Mission], List[str]]]:
    """(world label, seed, world, mission or None for a random one, robots to stop first) of
    each mission of a --worlds entry."""
    if kind == "warehouse":
        world = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
        return [("warehouse", 1000 * size + seed, world, None, [])
                for seed in range(first, first + count)]
    name, _, k = kind.partition(":")
    if name != "generated" or not k.isdigit() or int(k) < 1:
        raise SystemExit("--worlds: expected warehouse or generated:K (K >= 1), got %r" % kind)
    label = "generated (%s)" % k
    out = []
    for seed in range(int(k)):
        world, mission, crossing = generated_mission(seed, size)
        out.append((label, seed, world, mission, crossing))
    return out


def merge(paths: List[str], out: str) -> None:
    """One summary per backend and size over the missions of several outputs (a size split
    over runs with --first), each mission (backend, size, seed) counted once."""
    missions: dict = {}
    for path in paths:
        with open(path) as f:
            for row in json.load(f)["missions"]:
                missions[row.get("world", "warehouse"), row["backend"], row["robots"],
                         row.get("stopped", 0), row["seed"]] = row
    rows = [missions[k] for k in sorted(missions)]
    groups: dict = {}
    for row in rows:
        groups.setdefault((row.get("world", "warehouse"), row["backend"], row["robots"],
                           row.get("stopped", 0)), []).append(row)
    summaries = [dict(summarise(g), complete=True) for g in groups.values()]
    write(out, summaries, rows)
    print(table(summaries))


def write(out: str, summaries: List[dict], rows: List[dict]) -> None:
    """The JSON (summaries and missions) and the Markdown table, each replaced atomically; a
    row of a size still running says how many of its missions are in."""
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    for path, text in ((out, json.dumps({"summary": summaries, "missions": rows}, indent=1)),
                       (os.path.splitext(out)[0] + ".md", table(summaries) + "\n")):
        tmp = "%s.tmp%d" % (path, os.getpid())
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, path)


if __name__ == "__main__":
    main()
