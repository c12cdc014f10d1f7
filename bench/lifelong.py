"""Lifelong benchmark (issue 30): missions that never end. Transport orders (pickup waypoint,
then drop waypoint; scenario/orders.py: Poisson arrivals, seeded, some crossing the door
corridor) arrive while the fleet works, driven through the simulator core without ROS
(execution/simulated.run_fleet with execution/lifelong.OrderFeed: nav's grid backend, the
robots' path followers with speeds +-30 %, a 20 Hz loop, reports 0.1 s late, local repair, yield
moves, contacts counted by the physics). Each fleet runs the same order stream, starts and
speeds under two policies:

- splice: an order goes at once to the nearest idle robot, else to the first robot to become
  idle (what rosplan_mission does, its new plans spliced into the running one);
- wait_for_plan: orders arriving while a batch runs wait for every robot of the batch to finish,
  then go out together, one per robot, nearest first (the mission with ~splice_goals false).

Worlds: the shipped warehouse (worlds/warehouse.yaml: pick stations in the rack aisles; drops in
the staging area and the dock behind the dock door) and generated warehouses
(scenario/warehouses.py, seeds 0..K-1: rack faces; drops in the staging strip and the rooms
behind the door corridor); the door stands open (no robot here works it). Per world, fleet size
and policy: tasks per hour (orders completed / sim hours), mean and p95 time from an order's
arrival to its completion (completed orders), robot utilisation (share of robot time with an
order or driving), replans (goals handed out again after a goto gave up), contacts, and on the
splice row the ratio of its tasks per hour to wait_for_plan's.

  python bench/lifelong.py --out build/bench/lifelong.json [--sizes 16,32] [--generated 2]
      [--duration 600] [--rate-per-robot 72] [--backends grid,roadmap] [--quick]

Writes the JSON (rows per run and the table's rows) and the Markdown table (lifelong.md) after
every run, so a run stopped part-way keeps what it measured.
"""
import argparse
import json
import math
import os
import random
import statistics
import sys
import time
from typing import Any, Dict, List, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import fleet  # noqa: E402  (bench/fleet.py: the navigator and the generated worlds' starts)
from rosplan_multirobot.execution.fleet import FleetOptions, Mission, random_mission  # noqa: E402
from rosplan_multirobot.execution.lifelong import POLICIES, SPLICE, WAIT_FOR_PLAN, OrderFeed  # noqa: E402
from rosplan_multirobot.execution.simulated import run_fleet  # noqa: E402
from rosplan_multirobot.nav.roadmap import RoadmapCache  # noqa: E402
from rosplan_multirobot.scenario.orders import order_stream, warehouse_orders  # noqa: E402
from rosplan_multirobot.stats import nearest_rank  # noqa: E402
from rosplan_multirobot.world import World, load_world  # noqa: E402

REPLANS = 20     # goals handed out again for the whole fleet over the run (a mission replans)


def worlds(generated: int, size: int) -> List[Tuple[str, int, World, Mission]]:
    """(label, seed, world, starts as a Mission without goals) of every world of the run."""
    out = []
    house = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
    seed = 1000 * size
    starts = random_mission(house, size, random.Random(seed)).starts
    out.append(("warehouse", seed, house, Mission(starts, {r: [] for r in starts})))
    for k in range(generated):
        world, mission, _ = fleet.generated_mission(k, size)
        out.append(("generated (%d)" % generated, k, world,
                    Mission(mission.starts, {r: [] for r in mission.starts})))
    return out


def run_one(label: str, seed: int, world: World, starts: Mission, size: int, policy: str,
            rate: float, duration: float, cache: RoadmapCache,
            backend: str = "grid") -> Dict[str, Any]:
    pickups, drops = warehouse_orders(world)
    orders = order_stream(world, rate, seed, pickups, drops, duration)
    rng = random.Random(seed)
    factors = {r: 1.0 + 0.3 * rng.uniform(-1, 1) for r in sorted(starts.starts)}
    nav = fleet.navigator(backend, world, sorted(starts.starts), cache)
    options = FleetOptions(speed=fleet.SPEED, speed_factors=factors, physics_step=0.01,
                           control_period=0.05, report_delay=0.1, until=duration,
                           replans=REPLANS)
    feed = OrderFeed(world, orders, policy, options.control_period)
    began = time.perf_counter()
    report = run_fleet(world, nav, starts, options, feed=feed)
    wall = time.perf_counter() - began
    s = feed.summary(duration, size)
    return {"world": label, "map": world.name, "seed": seed, "backend": backend, "robots": size,
            "policy": policy,
            "rate_per_hour": rate, "duration_s": duration, "orders": s.orders,
            "door_orders": sum(1 for o in orders if o.crosses_door),
            "completed": s.completed, "failed": s.failed, "waiting_at_end": s.waiting,
            "in_progress_at_end": s.in_progress, "order_to_completion_s": s.order_to_completion,
            "busy_robot_s": s.busy_robot_seconds, "robot_s": s.robot_seconds,
            "batches": feed.batches, "idle_while_waiting_ticks": feed.idle_while_waiting,
            "replans": report.replans, "repairs": report.repairs, "yields": report.yields,
            "robot_robot": report.robot_robot, "robot_wall": report.robot_wall,
            "failed_robots": sorted(feed.failed_robots),
            "failures": {r: report.failures.get(r, "") for r in sorted(feed.failed_robots)[:3]},
            "sim_s": report.sim_time, "wall_s": wall}


def p95(values: List[float]) -> float:
    return nearest_rank(values, 0.95) if values else math.nan


def summarise(runs: List[Dict[str, Any]]) -> Dict[str, Any]:
    """One table row over the runs of a world label, size and policy (orders pooled)."""
    hours = sum(r["duration_s"] for r in runs) / 3600.0
    times = [t for r in runs for t in r["order_to_completion_s"]]
    first = runs[0]
    return {"world": first["world"], "backend": first["backend"], "robots": first["robots"],
            "policy": first["policy"],
            "worlds": len(runs), "rate_per_hour": first["rate_per_hour"],
            "orders": sum(r["orders"] for r in runs),
            "completed": sum(r["completed"] for r in runs),
            "tasks_per_hour": sum(r["completed"] for r in runs) / hours,
            "mean_s": statistics.mean(times) if times else math.nan, "p95_s": p95(times),
            "utilisation": sum(r["busy_robot_s"] for r in runs) / sum(r["robot_s"] for r in runs),
            "open_at_end": sum(r["waiting_at_end"] + r["in_progress_at_end"] for r in runs),
            "replans": sum(r["replans"] for r in runs),
            "repairs": sum(r["repairs"] for r in runs),
            "failed_robots": sum(len(r["failed_robots"]) for r in runs),
            "robot_robot": sum(r["robot_robot"] for r in runs),
            "robot_wall": sum(r["robot_wall"] for r in runs),
            "wall_s": sum(r["wall_s"] for r in runs)}


def with_ratios(rows: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """The splice rows with the ratio of their tasks per hour to wait_for_plan's."""
    base = {(r["world"], r["backend"], r["robots"]): r["tasks_per_hour"] for r in rows
            if r["policy"] == WAIT_FOR_PLAN}
    out = []
    for r in rows:
        b = base.get((r["world"], r["backend"], r["robots"]))
        ratio = r["tasks_per_hour"] / b if r["policy"] == SPLICE and b else math.nan
        out.append(dict(r, splice_over_wait=ratio))
    return out


COLUMNS = [("world", "world", "%s"), ("backend", "backend", "%s"), ("robots", "robots", "%d"), ("policy", "policy", "%s"),
           ("rate_per_hour", "orders/h offered", "%.0f"), ("orders", "orders", "%d"),
           ("completed", "done", "%d"), ("open_at_end", "open at end", "%d"),
           ("tasks_per_hour", "tasks/h", "%.0f"),
           ("mean_s", "order to done mean s", "%.1f"), ("p95_s", "p95 s", "%.1f"),
           ("utilisation", "utilisation", "%.0f %%"), ("repairs", "local repairs", "%d"),
           ("replans", "replans", "%d"), ("failed_robots", "robots failed", "%d"), ("robot_robot", "contacts r-r", "%d"),
           ("robot_wall", "r-wall", "%d"), ("splice_over_wait", "splice / wait tasks/h", "%.2f"),
           ("wall_s", "wall s", "%.0f")]


def fmt(row: Dict[str, Any], key: str, f: str) -> str:
    v = row.get(key, math.nan)
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return f % (100 * v) if key == "utilisation" else f % v


def table(rows: List[Dict[str, Any]]) -> str:
    lines = ["| " + " | ".join(c[1] for c in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(fmt(r, k, f) for k, _, f in COLUMNS) + " |" for r in rows]
    return "\n".join(lines)


def write(out: str, rows: List[Dict[str, Any]], runs: List[Dict[str, Any]],
          setup: Dict[str, Any]) -> None:
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    text = json.dumps({"setup": setup, "summary": rows, "runs": runs}, indent=1)
    for path, body in ((out, text), (os.path.splitext(out)[0] + ".md", table(rows) + "\n")):
        tmp = "%s.tmp%d" % (path, os.getpid())
        with open(tmp, "w") as f:
            f.write(body)
        os.replace(tmp, path)


def run_size(args: argparse.Namespace, backend: str, size: int, policies: List[str],
             cache: RoadmapCache, runs: List[Dict[str, Any]], rows: List[Dict[str, Any]],
             setup: Dict[str, Any]) -> List[Dict[str, Any]]:
    """Every world and policy at one backend and fleet size (runs appended to `runs`, the
    output rewritten after each); the table rows of this size."""
    rate = args.rate_per_robot * size
    groups: Dict[Tuple[str, str], List[Dict[str, Any]]] = {}
    for label, seed, world, starts in worlds(args.generated, size):
        for policy in policies:
            run = run_one(label, seed, world, starts, size, policy, rate, args.duration, cache,
                          backend)
            runs.append(run)
            groups.setdefault((label, policy), []).append(run)
            print("%s %s %s %2d robots %-13s: %d/%d orders done, %d waiting, %d under way, "
                  "replans %d, contacts %d+%d, %.0f s wall"
                  % (label, world.name, backend, size, policy, run["completed"], run["orders"],
                     run["waiting_at_end"], run["in_progress_at_end"], run["replans"],
                     run["robot_robot"], run["robot_wall"], run["wall_s"]), flush=True)
            write(args.out, with_ratios(rows + [summarise(g) for g in groups.values()]), runs,
                  setup)
    return [summarise(g) for g in groups.values()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "lifelong.json"))
    ap.add_argument("--sizes", default="16,32")
    ap.add_argument("--generated", type=int, default=2,
                    help="generated warehouses (seeds 0..K-1) beside the shipped one")
    ap.add_argument("--duration", type=float, default=600.0, help="s of sim time per run")
    ap.add_argument("--rate-per-robot", type=float, default=72.0,
                    help="orders per hour offered per robot of the fleet")
    ap.add_argument("--policies", default=",".join(POLICIES))
    ap.add_argument("--backends", default="grid",
                    help="comma-separated nav backends: grid and/or roadmap (far slower)")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: 16 robots, the shipped warehouse only, 300 s of sim time")
    args = ap.parse_args()
    if args.quick:
        args.sizes, args.generated, args.duration = "16", 0, 300.0
    policies = args.policies.split(",")
    for p in policies:
        if p not in POLICIES:
            raise SystemExit("--policies: expected some of %s, got %r" % (",".join(POLICIES), p))
    backends = args.backends.split(",")
    for backend in backends:
        if backend not in ("grid", "roadmap"):
            raise SystemExit("--backends: expected grid and/or roadmap, got %r" % backend)
    setup = {"duration_s": args.duration, "rate_per_robot_per_hour": args.rate_per_robot,
             "generated": args.generated, "backends": backends, "replans": REPLANS,
             "physics_step": 0.01, "control_period": 0.05, "report_delay": 0.1}
    cache = RoadmapCache(os.path.join(ROOT, "build", "cache", "roadmap"))
    runs: List[Dict[str, Any]] = []
    rows: List[Dict[str, Any]] = []
    for backend in backends:
        for size in (int(s) for s in args.sizes.split(",")):
            rows += run_size(args, backend, size, policies, cache, runs, rows, setup)
    rows = with_ratios(rows)
    write(args.out, rows, runs, setup)
    print()
    print(table(rows))


if __name__ == "__main__":
    main()
