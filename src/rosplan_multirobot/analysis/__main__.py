"""python -m rosplan_multirobot.analysis BAG --out DIR [--world worlds/doors.yaml]

Writes DIR/metrics.json and DIR/{gantt,trajectories,distances}.png and prints a summary."""
import argparse
import json
import os
import sys

from .bag import read_bag
from .metrics import compute_metrics


def summary(m) -> str:
    lines = ["goal achieved: %s" % m["goal_achieved"],
             "makespan: %.2f s (first dispatch to last action end)" % m["makespan"],
             "actions: %d succeeded, %d failed, %d plan(s), %d replan(s)" % (
                 m["actions_succeeded"], m["actions_failed"], m["plans"], m["replans"]),
             "contacts: %d (robot-robot %d)" % (m["contacts"], m["robot_robot_contacts"]),
             "minimum robot distance: %s m between centres, gap %s m" % (
                 m["min_robot_distance"], m.get("min_robot_gap"))]
    per_robot = {}
    for r in m["actions"]:
        per_robot[r["robot"]] = per_robot.get(r["robot"], 0) + 1
    lines.append("actions per robot: " + ", ".join("%s %d" % kv for kv in sorted(per_robot.items())))
    for r in m["actions"]:
        lines.append("  %-8s %3d %-14s dispatch %7.2f start %7s end %7s %s" % (
            r["robot"], r["action_id"], r["name"], r["dispatch"],
            "%.2f" % r["start"] if r["start"] is not None else "-",
            "%.2f" % r["end"] if r["end"] is not None else "-", r["outcome"]))
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m rosplan_multirobot.analysis",
                                 description="Metrics and plots of a recorded run")
    ap.add_argument("bag")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--world", help="world file, to draw the map under the trajectories")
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
    m = compute_metrics(run)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "metrics.json"), "w") as f:
        json.dump(m, f, indent=2)
    print(summary(m))
    print("metrics: %s" % os.path.join(args.out, "metrics.json"))
    if not args.no_plots:
        from .plots import draw_all
        files = draw_all(run, args.out, world)
        print("plots: %s" % ", ".join(files.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
