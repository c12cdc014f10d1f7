"""Metrics and plots of a recorded run.

    python -m rosplan_multirobot.analysis BAG --out DIR [--scenario S.yaml | --domain D.pddl]
        [--world WORLD.yaml] [--robot-key KEY]

Writes DIR/metrics.json and the plots that have data (gantt.png; trajectories.png with poses,
paths or a world; distances.png with two robots' poses or more) and prints a summary. The robot
of an action is its parameter named by the dispatcher's robot parameter key, recorded in the bag;
--robot-key overrides it (needed for bags recorded without it). Which operator drives (and so a
robot's last goal) is the domain's vocabulary: the scenario's (--scenario, which also gives the
world), one resolved from --domain, else the doors domain's (goto_waypoint, destination `to`)."""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Dict, List, Optional

from ..pddl.vocabulary import Vocabulary
from ..world import World
from .bag import Run, read_bag
from .metrics import KeySource, Outcome, compute_metrics, resolve_robot_key
from .palette import natural_sorted

Metrics = Dict[str, Any]     # compute_metrics' answer


def _distance_line(m: Metrics) -> str:
    if m["min_robot_distance"] is None:
        n = len(m["robots_with_poses"])
        why = "no robot poses recorded" if n == 0 else "only one robot's poses recorded"
        return "minimum robot distance: n/a (%s)" % why
    gap = m.get("min_robot_gap")
    return "minimum robot distance: %.3f m between centres%s" % (
        m["min_robot_distance"], ", gap %.3f m" % gap if gap is not None else "")


def _arrival_line(robot: str, a: Dict[str, Any]) -> str:
    if a["arrived"]:
        return "  %-10s arrived at %s: %.3f m from its nearest slot" % (robot, a["goal"], a["distance"])
    where = " (at %s)" % a["at"] if a.get("at") else ""
    return "  %-10s NOT at %s: %.3f m from it%s; its last drive %s" % (
        robot, a["goal"], a["distance"], where, a.get("action", ""))


def failed_lines(m: Metrics) -> List[str]:
    """One line per failed action: robot, plan, action, the interface's reason."""
    return ["  failed: %s p%d %d (%s %s)%s" % (
        r["robot"], r["plan_id"], r["action_id"], r["name"], " ".join(r["parameters"].values()),
        ": %s" % r["reason"] if r.get("reason") else "")
        for r in m["actions"] if r["outcome"] == Outcome.FAILED.value]


def headline(m: Metrics) -> List[str]:
    """The summary without the per-action table: goal, makespan, action counts and failures,
    contacts, distances, robot key, arrivals (what `scenario run` prints)."""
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
    lines += failed_lines(m)
    if m["robot_key_source"] == KeySource.DEFAULT.value:
        lines.append("robot parameter key: %s (not recorded in the bag: ROSPlan's default; "
                     "give --robot-key if the domain names its robots otherwise)" % m["robot_key"])
    else:
        lines.append("robot parameter key: %s (%s)" % (m["robot_key"], m["robot_key_source"]))
    if m["arrivals"]:
        lines.append("robots arrived: %d/%d within %.2f m of their last goal" % (
            m["robots_arrived"], len(m["arrivals"]), m["arrival_tolerance"]))
        lines += [_arrival_line(robot, a) for robot, a in m["arrivals"].items()]
    elif m["actions"] and not m.get("drive_in_plan", True):
        lines.append("robots arrived: n/a (no %s action in the plan: if the domain drives with "
                     "another operator, give --scenario or --domain)" % m.get("drive", "drive"))
    return lines


def summary(m: Metrics) -> str:
    lines = headline(m)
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
    ap.add_argument("--scenario", help="the run's scenario file: its domain's vocabulary (which "
                                       "operator drives) and its world")
    ap.add_argument("--domain", help="the run's domain file: which operator drives is read from it")
    ap.add_argument("--world", help="world file: the map under the trajectories, and the "
                                    "waypoints robots' arrival is measured against")
    ap.add_argument("--robot-key", help="operator parameter naming the robot (default: the one "
                                        "the dispatcher recorded, else v)")
    ap.add_argument("--arrival-tolerance", type=float, default=None,
                    help="metres from a slot of its last goal within which a robot has arrived "
                         "(default: half a cell of the world)")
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
    if args.scenario and args.domain:
        print("error: give --scenario or --domain, not both", file=sys.stderr)
        return 2
    world, vocabulary = None, None
    if args.scenario:
        from ..scenario import ScenarioError, load_scenario
        try:
            scenario = load_scenario(args.scenario)
        except ScenarioError as e:
            print("error: %s" % e, file=sys.stderr)
            return 2
        world, vocabulary = scenario.world, scenario.vocabulary
    elif args.domain:
        try:
            vocabulary = domain_vocabulary(args.domain, resolve_robot_key(run, args.robot_key)[0])
        except ValueError as e:     # PddlError, VocabularyError
            print("error: %s: %s" % (args.domain, e), file=sys.stderr)
            return 2
    if args.world:
        from ..world import WorldError, load_world
        try:
            world = load_world(args.world)
        except WorldError as e:
            print("error: %s" % e, file=sys.stderr)
            return 2
    report(run, args.out, world, vocabulary, robot_key=args.robot_key,
           arrival_tolerance=args.arrival_tolerance, plots=not args.no_plots)
    return 0


def domain_vocabulary(domain_path: str, robot_key: str) -> Vocabulary:
    """The vocabulary of the domain file for robots named by robot_key: its robot types are the
    types of the operators' ?robot_key parameters (doors are not required)."""
    from ..pddl import load_domain
    from ..pddl.vocabulary import VocabularyError, resolve
    domain = load_domain(domain_path)
    types = sorted({t for a in domain.actions.values() for n, t in a.parameters
                    if n.lstrip("?") == robot_key and isinstance(t, str)})
    if not types:
        raise VocabularyError("no operator has a parameter ?%s (the robot key; give --robot-key)"
                              % robot_key)
    return resolve(domain, {"robot_key": robot_key}, types, doors=False)


def report(run: Run, out: str, world: Optional[World] = None, vocabulary: Optional[Vocabulary] = None,
           robot_key: Optional[str] = None, arrival_tolerance: Optional[float] = None,
           plots: bool = True, full: bool = True) -> Metrics:
    """Write out/metrics.json and the plots, print the summary (full: with every action, else
    the headline); the metrics."""
    m = compute_metrics(run, robot_key=robot_key, world=world,
                        arrival_tolerance=arrival_tolerance, vocabulary=vocabulary)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "metrics.json"), "w") as f:
        json.dump(m, f, indent=2)
    print(summary(m) if full else "\n".join(headline(m)))
    print("metrics: %s" % os.path.join(out, "metrics.json"))
    if plots:
        from .plots import draw_all
        files = draw_all(run, out, world, robot_key=m["robot_key"])
        print("plots: %s" % ", ".join(files.values()))
        skipped = {"trajectories", "distances"} - set(files)
        if skipped:
            print("not drawn (no data): %s" % ", ".join(sorted(skipped)))
    return m


if __name__ == "__main__":
    sys.exit(main())
