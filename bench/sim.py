"""Real-time factor of the Bullet simulator core with 1, 8 and 50 robots driving, headless.

1 and 8 robots drive in the corridors world (the 8 start where simulation 2 starts them); 50
robots need more room, so they drive in a 20 m x 20 m open world built in code. Every robot gets
a new cmd_vel every 0.1 s of sim time (as a 10 Hz controller would): full speed ahead with a
slowly varying turn, so robots sweep the map, meet walls and each other.

    python bench/sim.py --out build/bench/sim.json [--seconds 20]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))
from rosplan_multirobot.sim import RobotSpec, SimConfig, Simulator  # noqa: E402
from rosplan_multirobot.world import load_world, open_world  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SIM2_STARTS = [(1, 1), (1, 3), (1, 4), (1, 7), (9, 1), (9, 3), (9, 5), (9, 7)]


def corridor_robots(world, count):
    return [RobotSpec("robot%d" % (i + 1), *world.cell_center(c), 0.0 if c[0] == 1 else math.pi)
            for i, c in enumerate(SIM2_STARTS[:count])]


def grid_robots(world, count, spacing=4):
    cells = [(x, y) for y in range(3, world.height - 2, spacing)
             for x in range(3, world.width - 2, spacing)]
    return [RobotSpec("robot%d" % (i + 1), *world.cell_center(c), (i * 2.4) % (2 * math.pi))
            for i, c in enumerate(cells[:count])]


def run_case(name, world, robots, seconds, config):
    sim = Simulator(world, robots, config)
    steps_per_command = max(1, int(round(0.1 / config.physics_step)))
    phases = np.arange(len(robots)) * 0.7
    steps = int(round(seconds / config.physics_step))
    start = time.perf_counter()
    for k in range(0, steps, steps_per_command):
        t = sim.time
        turns = 1.2 * np.sin(0.4 * t + phases)
        for i, robot in enumerate(sim.names):
            sim.set_command(robot, 0.5, turns[i])
        sim.step(steps_per_command)
    wall = time.perf_counter() - start
    summary = sim.contacts.summary()
    sim.close()
    return {"case": name, "robots": len(robots), "world": world.name,
            "sim_seconds": round(steps * config.physics_step, 3), "wall_seconds": round(wall, 3),
            "real_time_factor": round(steps * config.physics_step / wall, 1),
            "step_us": round(wall / steps * 1e6, 1), "contacts": summary["contacts"],
            "min_robot_distance": summary["min_robot_distance"]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "sim.json"))
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds per case")
    parser.add_argument("--physics-step", type=float, default=0.01)
    args = parser.parse_args(argv)
    config = SimConfig(physics_step=args.physics_step)
    corridors = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    big = open_world(40, 40, name="open40x40")
    cases = [("1 robot, corridors", corridors, corridor_robots(corridors, 1)),
             ("8 robots, corridors", corridors, corridor_robots(corridors, 8)),
             ("50 robots, open 20x20 m", big, grid_robots(big, 50))]
    targets = {1: None, 8: 50.0, 50: 10.0}
    results = []
    for name, world, robots in cases:
        r = run_case(name, world, robots, args.seconds, config)
        r["target"] = targets[r["robots"]]
        r["meets_target"] = r["target"] is None or r["real_time_factor"] >= r["target"]
        results.append(r)

    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    report = {"benchmark": "sim", "physics_step": args.physics_step,
              "command_rate_hz": 10, "results": results}
    with open(args.out, "w") as f:
        json.dump(report, f, indent=2)
    header = ["case", "robots", "sim s", "wall s", "RTF", "target", "us/step", "contacts"]
    rows = [[r["case"], r["robots"], r["sim_seconds"], r["wall_seconds"], r["real_time_factor"],
             "-" if r["target"] is None else ">= %g" % r["target"], r["step_us"], r["contacts"]]
            for r in results]
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    print("Bullet simulator core, headless, physics step %g s" % args.physics_step)
    for row in [header] + rows:
        print("  ".join(str(x).ljust(w) for x, w in zip(row, widths)))
    md = os.path.splitext(args.out)[0] + ".md"
    with open(md, "w") as f:
        f.write("| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n")
        for row in rows:
            f.write("| " + " | ".join(str(x) for x in row) + " |\n")
    print("wrote %s and %s" % (args.out, md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
