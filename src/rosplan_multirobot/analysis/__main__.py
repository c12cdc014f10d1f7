"""python -m rosplan_multirobot.analysis BAG --out DIR [--world WORLD.yaml] [--robot-key KEY]

Writes DIR/metrics.json and the plots that have data (gantt.png; trajectories.png with poses,
paths or a world; distances.png with two robots' poses or more) and prints a summary. The robot
of an action is its parameter named by the dispatcher's robot parameter key, recorded in the bag;
--robot-key overrides it (needed for bags recorded without it)."""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Dict, List, Optional

from .bag import read_bag
from .metrics import ARRIVAL_TOLERANCE, KeySource, compute_metrics
from .palette import natural_sorted


def _distance_line(m: dict) -> str:
    if m["min_robot_distance"] is None:
        n = len(m["robots_with_poses"])
        why = "no robot poses recorded" if n == 0 else "only one robot's poses recorded"
        return "minimum robot distance: n/a (%s)" % why
    gap = m.get("min_robot_gap")
    return "minimum robot distance: %.3f m between centres%s" % (
        m["min_robot_distance"], ", gap %.3f m" % gap if gap is not None else "")


def summary(m: dict) -> str:
    lines = ["goal achieved: %s" % m["goal_achieved"],
             "makespan: %.2f s (first dispatch to last action end)" % m["makespan"],
             "actions: %d succeeded, %d failed, %d cancelled%s, %d plan(s), %d replan(s)" % (
                 m["actions_succeeded"], m["actions_failed"], m["actions_cancelled"],
                 ", %d unfinished" % m["actions_unfinished"] if m["actions_unfinished"] else "",
                 m["plans"], m["replans"]),
             "contacts: %d (robot-robot %d, robot-wall %d, robot-door %d)" % (
                 m["contacts"], m["robot_robot_contacts"], m["robot_wall_contacts"],
                 m["robot_door_contacts"]),
             _distance_line(m)]
    if m["robot_key_source"] == KeySource.DEFAULT.value:
        lines.append("robot parameter key: %s (not recorded in the bag: ROSPlan's default; "
                     "give --robot-key if the domain names its robots otherwise)" % m["robot_key"])
    else:
        lines.append("robot parameter key: %s (%s)" % (m["robot_key"], m["robot_key_source"]))
    if m["arrivals"]:
        lines.append("robots arrived: %d/%d within %.2f m of their last goal" % (
            m["robots_arrived"], len(m["arrivals"]), m["arrival_tolerance"]))
        for robot, a in m["arrivals"].items():
            lines.append("  %-10s %s %s: %.3f m from it" % (
                robot, "arrived at" if a["arrived"] else "NOT at", a["goal"], a["distance"]))
    per_robot: Dict[str, int] = {}
    for r in m["actions"]:
        per_robot[r["robot"]] = per_robot.get(r["robot"], 0) + 1
    lines.append("actions per robot: " + ", ".join(
        "%s %d" % (r, per_robot[r]) for r in natural_sorted(per_robot)))
    for r in m["actions"]:
        lines.append("  %-10s p%-2d %3d %-14s dispatch %7.2f start %7s end %7s %s" % (
            r["robot"], r["plan_id"], r["action_id"], r["name"], r["dispatch"],
            "%.2f" % r["start"] if r["start"] is not None else "-",
            "%.2f" % r["end"] if r["end"] is not None else "-", r["outcome"]))
    return "\n".join(lines)


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rosplan_multirobot.analysis",
                                 description="Metrics and plots of a recorded run")
    ap.add_argument("bag")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--world", help="world file: the map under the trajectories, and the "
                                    "waypoints robots' arrival is measured against")
    ap.add_argument("--robot-key", help="operator parameter naming the robot (default: the one "
                                        "the dispatcher recorded, else v)")
    ap.add_argument("--arrival-tolerance", type=float, default=ARRIVAL_TOLERANCE,
                    help="metres from its last goal within which a robot has arrived")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args(argv)
    if not os.path.exists(args.bag):
        print("error: no such bag: %s" % args.bag, file=sys.stderr)
        return 2
    try:
        run = read_bag(args.bag)
    except Exception as e:
        print("error: cannot read %s: %s" % (args.bag, e), file=sys.stderr)
        return 2
    world = None
    if args.world:
        from ..world import WorldError, load_world
        try:
            world = load_world(args.world)
        except WorldError as e:
            print("error: %s" % e, file=sys.stderr)
            return 2
    m = compute_metrics(run, robot_key=args.robot_key, world=world,
                        arrival_tolerance=args.arrival_tolerance)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "metrics.json"), "w") as f:
        json.dump(m, f, indent=2)
    print(summary(m))
    print("metrics: %s" % os.path.join(args.out, "metrics.json"))
    if not args.no_plots:
        from .plots import draw_all
        files = draw_all(run, args.out, world, robot_key=m["robot_key"])
        print("plots: %s" % ", ".join(files.values()))
        skipped = {"trajectories", "distances"} - set(files)
        if skipped:
            print("not drawn (no data): %s" % ", ".join(sorted(skipped)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
