"""Roadmap backend benchmark: nav_multirobot's roadmap backend (OMPL PRM + prioritized
space-time A* with timed poses) side by side with the grid backend (nav.grid.navigator.GridNavigator,
heading model) on the seed's four-corridor world (simulation 2) and an open world
(worlds/open_plaza.yaml, 8 robots crossing). Per backend: success, planning time per request,
total path length, makespan, the closest two robots came in the plan, and the contacts when the
planned timed poses are driven in the Bullet simulator core (same tracking controller for both).
Then the robots' executor (execution/): each robot's path follower, with the speeds of
sim2.launch's +-30 % perturbation, a 20 Hz control loop and progress reports 0.1 s late, in the
same simulator: whether all arrive, when, and the contacts.
Last, nav_multirobot's case of eight requests arriving at once in a random order (seeded), on
the corridors: planned one by one in arrival order against planned as one batch
(RoadmapNavigator.plan_batch).

  python bench/roadmap.py --out build/bench/roadmap.json

Both backends plan for the same speeds: 0.5 m/s along a path, 1.5 rad/s turning in place. A grid
step then lasts max(cell / speed, (pi/2) / turn speed), the time of its slower move.
Also writes the table as Markdown next to the JSON (roadmap.md).
"""
import argparse
import json
import math
import os
import random
import shutil
import statistics
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

from rosplan_multirobot.angles import HEADING_YAW  # noqa: E402
from rosplan_multirobot.bench.trajectory_drive import drive_in_simulator  # noqa: E402
from rosplan_multirobot.execution.controller import (  # noqa: E402
    SUCCEEDED,
    ControllerGains,
    PathFollower,
)
from rosplan_multirobot.execution.simulated import run_followers  # noqa: E402
from rosplan_multirobot.execution.sync import PlanBoard, Step  # noqa: E402
from rosplan_multirobot.execution.timed import TimedPathFollower  # noqa: E402
from rosplan_multirobot.nav.cells import Grid  # noqa: E402
from rosplan_multirobot.nav.grid.navigator import GridNavigator  # noqa: E402
from rosplan_multirobot.nav.roadmap import (  # noqa: E402
    MotionLimits,
    PlanRequest,
    RoadmapCache,
    RoadmapNavigator,
    RoadmapParams,
    TimedPose,
    Trajectory,
    check_trajectories,
)
from rosplan_multirobot.world import load_world  # noqa: E402

SAFETY = 0.46   # m between robot centres: two 0.18 m discs and 5 cm each
LIMITS = MotionLimits(speed=0.5, turn_speed=1.5, tick=0.2)

# (robot, start cell, goal cell) in request order (= priority)
SCENARIOS = {
    "corridors": ("worlds/corridors.yaml", [
        ("robot3", (1, 4), (9, 4)), ("robot4", (1, 7), (9, 2)), ("robot1", (1, 1), (9, 8)),
        ("robot5", (9, 1), (1, 6)), ("robot7", (9, 5), (1, 4)), ("robot6", (9, 3), (1, 8)),
        ("robot2", (1, 3), (9, 6)), ("robot8", (9, 7), (1, 2))]),
    "open_plaza": ("worlds/open_plaza.yaml", [
        ("robot1", "west_a", "east_d"), ("robot2", "west_b", "east_c"),
        ("robot3", "west_c", "east_b"), ("robot4", "west_d", "east_a"),
        ("robot5", "east_a", "west_d"), ("robot6", "east_b", "west_c"),
        ("robot7", "east_c", "west_b"), ("robot8", "east_d", "west_a")]),
}


# maximum speed of each robot relative to the planned 0.5 m/s (sim2.launch, +-30 %)
SPEED_FACTORS = {"robot1": 1.3, "robot2": 0.7, "robot3": 1.15, "robot4": 0.85, "robot5": 0.7,
                 "robot6": 1.3, "robot7": 0.925, "robot8": 1.225}


def execute(world, paths, timed):
    """The executor on the planned paths (robot -> execution.sync.Step list) in the simulator."""
    board = PlanBoard()
    for robot, steps in paths.items():
        board.set_path(robot, steps)
    followers, starts = {}, {}
    for robot, steps in paths.items():
        gains = ControllerGains(max_linear=LIMITS.speed * SPEED_FACTORS.get(robot, 1.0))
        if timed:
            followers[robot] = TimedPathFollower(robot, steps, board, gains, block_timeout=60.0)
            starts[robot] = steps[0].pose
        else:
            followers[robot] = PathFollower(robot, steps, world.cell_center, board, gains,
                                            block_timeout=60.0)
            starts[robot] = world.cell_center(steps[0].cell) + (HEADING_YAW[steps[0].heading],)
    report = run_followers(world, followers, board, starts)
    return {
        "exec_arrived": "%d/%d" % (sum(s is SUCCEEDED for s in report.statuses.values()),
                                   len(paths)),
        "exec_failures": {r: why for r, why in report.reasons.items() if why},
        "exec_makespan_s": report.makespan if report.all_arrived else None,
        "exec_contacts_robot_robot": report.robot_robot,
        "exec_contacts_robot_wall": report.robot_wall,
        "exec_min_gap_m": report.min_robot_gap,
    }


def facing(world, start, goal):
    """Grid heading (0..3) that points most nearly from start to goal."""
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    if abs(dx) >= abs(dy):
        return 0 if dx >= 0 else 2
    return 1 if dy > 0 else 3


def requests(world, scenario):
    out = []
    for robot, s, g in scenario:
        s = world.waypoints[s] if isinstance(s, str) else s
        g = world.waypoints[g] if isinstance(g, str) else g
        out.append((robot, s, g, facing(world, s, g)))
    return out


def summarise(world, name, backend, times, trajectories, failures, extra=None):
    report = check_trajectories(trajectories, SAFETY) if trajectories else None
    drive = drive_in_simulator(world, trajectories) if trajectories else None
    row = {
        "world": name, "backend": backend,
        "success": "%d/%d" % (len(trajectories), len(trajectories) + len(failures)),
        "failures": failures,
        "plan_ms_mean": 1000 * statistics.mean(times), "plan_ms_max": 1000 * max(times),
        "path_length_m": sum(t.length() for t in trajectories.values()),
        "makespan_s": max((t.end_time for t in trajectories.values()), default=float("nan")),
        "sum_of_arrivals_s": sum(t.end_time for t in trajectories.values()),
        "min_centre_distance_m": report.min_distance if report else None,
        "plan_conflicts": len(report.conflicts) if report else None,
        "sim_contacts_robot_robot": drive.robot_robot if drive else None,
        "sim_contacts_robot_wall": drive.robot_wall if drive else None,
        "sim_min_gap_m": drive.min_robot_gap if drive else None,
        "sim_max_tracking_error_m": drive.max_tracking_error if drive else None,
    }
    row.update(extra or {})
    return row


def run_roadmap(world, name, reqs, cache_dir):
    began = time.perf_counter()
    cold = RoadmapCache(cache_dir).get(world, RoadmapParams())
    build_s = time.perf_counter() - began
    began = time.perf_counter()
    warm_cache = RoadmapCache(cache_dir)
    warm_cache.get(world, RoadmapParams())
    load_s = time.perf_counter() - began
    nav = RoadmapNavigator(world, RoadmapParams(), LIMITS, SAFETY, cache=warm_cache)
    times, failures, paths = [], [], {}
    for robot, s, g, heading in reqs:
        began = time.perf_counter()
        answer = nav.plan(PlanRequest(robot, s, heading, g))
        times.append(time.perf_counter() - began)
        if not answer.success:
            failures.append(answer.message)
        else:
            paths[robot] = [Step(p.step, p.x, p.y, p.heading, p.move, p.time, p.pose)
                            for p in answer.steps]
    extra = {"roadmap_build_s": build_s, "roadmap_cache_load_s": load_s,
             "roadmap_vertices": cold.num_vertices, "roadmap_edges": cold.num_edges}
    extra.update(execute(world, paths, timed=True))
    return summarise(world, name, "roadmap", times, nav.trajectories(), failures, extra)


def grid_trajectory(world, steps, step_duration):
    poses = [TimedPose(s.step * step_duration, *world.cell_center((s.x, s.y)),
                       math.atan2(math.sin(s.heading * math.pi / 2), math.cos(s.heading * math.pi / 2)))
             for s in steps]
    return Trajectory(poses)


def run_grid(world, name, reqs):
    step_duration = max(world.resolution / LIMITS.speed, (math.pi / 2) / LIMITS.turn_speed)
    planner = GridNavigator(Grid.from_world(world), motion_model="heading")
    times, failures, trajectories, paths = [], [], {}, {}
    for robot, s, g, heading in reqs:
        began = time.perf_counter()
        out = planner.plan(PlanRequest(robot, s, heading, g))
        times.append(time.perf_counter() - began)
        if out.success:
            trajectories[robot] = grid_trajectory(world, out.steps, step_duration)
            paths[robot] = [Step(p.step, p.x, p.y, p.heading, p.move) for p in out.steps]
        else:
            failures.append(out.message)
    extra = {"grid_step_s": step_duration}
    extra.update(execute(world, paths, timed=False))
    return summarise(world, name, "grid (heading)", times, trajectories, failures, extra)


def arrival_orders(world, reqs, cache_dir, orders=20, seed=0):
    """Requests arriving together in `orders` random orders: one by one vs as a batch."""
    rng = random.Random(seed)
    rows = []
    for _ in range(orders):
        order = list(reqs)
        rng.shuffle(order)
        row = {"order": [r[0] for r in order]}
        for mode in ("one by one", "batch"):
            nav = RoadmapNavigator(world, RoadmapParams(), LIMITS, SAFETY,
                                   cache=RoadmapCache(cache_dir))
            for robot, s, _, heading in reqs:
                nav.park_on(robot, s, heading)
            began = time.perf_counter()
            if mode == "batch":
                answers = nav.plan_batch([PlanRequest(r, s, h, g) for r, s, g, h in order])
            else:
                answers = [nav.plan(PlanRequest(r, s, h, g)) for r, s, g, h in order]
            row[mode] = {"planned": sum(a.success for a in answers),
                         "seconds": time.perf_counter() - began}
        rows.append(row)
    summary = {}
    for mode in ("one by one", "batch"):
        times = [r[mode]["seconds"] for r in rows]
        summary[mode] = {"orders_all_planned": sum(r[mode]["planned"] == len(reqs) for r in rows),
                         "orders": len(rows), "mean_s": statistics.mean(times),
                         "max_s": max(times)}
    return {"summary": summary, "orders": rows}


COLUMNS = [("world", "world", "%s"), ("backend", "backend", "%s"), ("success", "ok", "%s"),
           ("plan_ms_mean", "plan ms/req", "%.1f"), ("plan_ms_max", "max ms", "%.1f"),
           ("path_length_m", "length m", "%.1f"), ("makespan_s", "makespan s", "%.1f"),
           ("sum_of_arrivals_s", "sum arr. s", "%.1f"),
           ("min_centre_distance_m", "min dist m", "%.2f"),
           ("sim_contacts_robot_robot", "contacts r-r", "%s"),
           ("sim_contacts_robot_wall", "r-wall", "%s"),
           ("exec_arrived", "executed: arrived", "%s"), ("exec_makespan_s", "makespan s", "%.1f"),
           ("exec_contacts_robot_robot", "contacts r-r", "%s"),
           ("exec_contacts_robot_wall", "r-wall", "%s"), ("exec_min_gap_m", "min gap m", "%.3f")]


def fmt(row, key, f):
    v = row.get(key)
    return "-" if v is None else f % v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "roadmap.json"))
    args = ap.parse_args()
    rows = []
    cache_dir = tempfile.mkdtemp(prefix="roadmap_bench_")   # cold build measured every run
    try:
        for name, (path, scenario) in SCENARIOS.items():
            world = load_world(os.path.join(ROOT, path))
            reqs = requests(world, scenario)
            rows.append(run_grid(world, name, reqs))
            rows.append(run_roadmap(world, name, reqs, cache_dir))
            if name == "corridors":
                orders = arrival_orders(world, reqs, cache_dir)
    finally:
        shutil.rmtree(cache_dir, ignore_errors=True)
    header = [c[1] for c in COLUMNS]
    table = [[fmt(r, k, f) for k, _, f in COLUMNS] for r in rows]
    widths = [max(len(h), *(len(t[i]) for t in table)) for i, h in enumerate(header)]
    print("  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)))
    for t in table:
        print("  ".join(c.ljust(w) for c, w in zip(t, widths, strict=True)))
    md = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(t) + " |" for t in table]
    notes = []
    for r in rows:
        if "roadmap_build_s" in r:
            notes.append("%s roadmap: %d vertices, %d edges, built in %.2f s, cache load %.3f s"
                         % (r["world"], r["roadmap_vertices"], r["roadmap_edges"],
                            r["roadmap_build_s"], r["roadmap_cache_load_s"]))
        if "grid_step_s" in r:
            notes.append("%s grid: one step = %.3f s" % (r["world"], r["grid_step_s"]))
    md.append("")
    md.append("| corridors, 8 requests at once | orders with all 8 planned | mean s | max s |")
    md.append("|---|---|---|---|")
    for mode, v in orders["summary"].items():
        line = "%s: %d/%d orders with all 8 planned, %.2f s mean, %.2f s max" % (
            mode, v["orders_all_planned"], v["orders"], v["mean_s"], v["max_s"])
        notes.append("arrival orders, " + line)
        md.append("| %s | %d/%d | %.2f | %.2f |" % (mode, v["orders_all_planned"], v["orders"],
                                                   v["mean_s"], v["max_s"]))
    for n in notes:
        print(n)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump({"safety_distance_m": SAFETY, "speed_mps": LIMITS.speed,
                   "turn_speed_radps": LIMITS.turn_speed, "tick_s": LIMITS.tick, "rows": rows,
                   "arrival_orders": orders},
                  f, indent=2)
    with open(os.path.splitext(args.out)[0] + ".md", "w") as f:
        f.write("\n".join(md + [""] + ["- " + n for n in notes if not n.startswith("arrival")])
                + "\n")


if __name__ == "__main__":
    main()
