"""The scenario tool's command line.

    python -m rosplan_multirobot.scenario validate SCENARIO.yaml
    python -m rosplan_multirobot.scenario generate SCENARIO.yaml --out DIR
    python -m rosplan_multirobot.scenario run SCENARIO.yaml --out DIR [--timeout S] [NAME:=VALUE ...]

`run` generates and checks the files here, then hands over to the ROS runner (ros/nodes/scenario_run.py),
which starts the launch file with roslaunch on a private master (a free port, never 11311) and
prints progress (actions done / total, robots arrived) until the mission ends (the generated
launch file's mission_runner starts the mission; with autostart:=false pass --trigger), then the
analysis of the run's bag (recorded unless record:=false: goal, arrivals, contacts, makespan,
plots in DIR/analysis). Without --timeout the run may take as long as its plans allow
(scenario/outcome.py). Exit status 0 when the goal was achieved, 1 when the mission failed or
timed out, 2 for an invalid scenario or launch argument.
"""
import argparse
import os
import sys
from typing import List, Optional, Sequence

from .generate import capabilities, generate
from .load import load_scenario
from .model import ScenarioError
from .outcome import with_recording

# The module that runs a generated launch file on its own master (a ROS node).
ROS_RUNNER = "rosplan_multirobot.ros.nodes.scenario_run"


def cmd_validate(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    print("%s: valid (%d robots, %d waypoints, %d doors)"
          % (args.scenario, len(scenario.robots), len(scenario.world.waypoints),
             len(scenario.world.doors)))
    if scenario.objects or scenario.init or scenario.goals.facts:
        types = sorted(set(scenario.objects.values()))
        print("  of its own: %d objects%s, %d init facts and values, %d goal facts"
              % (len(scenario.objects), " (%s)" % ", ".join(types) if types else "",
                 len(scenario.init), len(scenario.goals.facts)))
    # capabilities are a planning fact: say which operators the generated domain restricts
    for rule in capabilities(scenario).restrictions.values():
        print("  %s: planned only for robots listing it in capabilities (not %s)"
              % (rule.operator, " ".join(rule.lacking)))
    return 0


def cmd_generate(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    for kind, path in generate(scenario, args.out).items():
        print("%-9s %s" % (kind, path))
    return 0


def launch_arguments(launch_path: str) -> List[str]:
    """The top-level <arg> names of a generated launch file (what NAME:=VALUE may set)."""
    import xml.etree.ElementTree as ET
    names = (a.get("name") for a in ET.parse(launch_path).getroot().findall("arg"))
    return [n for n in names if n is not None]


def check_cli_launch_args(pairs: List[str], known: List[str]) -> List[str]:
    """NAME:=VALUE pairs checked: the name must be one of the generated launch's arguments and a
    value of a scenario launch argument must fit its type and bounds (scenario/launch_args.py);
    ScenarioError naming the known arguments otherwise. The pairs, values normalised."""
    from .launch_args import LAUNCH_ARGS, LaunchArgError, launch_text
    out = []
    for pair in pairs:
        name, _, value = pair.partition(":=")
        if name not in known:
            raise ScenarioError("unknown launch argument %r (known: %s)"
                                % (name, ", ".join(sorted(known))))
        if name in LAUNCH_ARGS:
            try:
                value = launch_text(LAUNCH_ARGS[name].check(value))
            except LaunchArgError as e:
                raise ScenarioError("launch argument %s" % e) from e
        out.append("%s:=%s" % (name, value))
    return out


def cmd_run(args: argparse.Namespace) -> int:
    """Generate and check everything, then hand the process over to the ROS runner
    (rosplan_multirobot.ros.nodes.scenario_run: the roslaunch, the master, the progress); its exit
    status is this command's."""
    scenario = load_scenario(args.scenario)
    paths = generate(scenario, args.out)
    launch_args = check_cli_launch_args(args.launch_args, launch_arguments(paths["launch"]))
    launch_args = with_recording(launch_args, scenario.launch)   # the analysis reads the bag
    argv = [sys.executable, "-m", ROS_RUNNER, args.scenario, "--launch", paths["launch"],
            "--out", args.out, "--port", str(args.port)]
    argv += ["--timeout", repr(args.timeout)] if args.timeout is not None else []
    argv += (["--trigger"] if args.trigger else []) + launch_args
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(sys.executable, argv)   # replaces this process: does not return


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rosplan_multirobot.scenario",
                                     description="Scenario files -> launch, waypoint and problem files; run them.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("validate", help="check a scenario file")
    p.add_argument("scenario")
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser("generate", help="write the launch, waypoint, world and problem files")
    p.add_argument("scenario")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=cmd_generate)
    p = sub.add_parser("run", help="generate, roslaunch on a private master, print progress")
    p.add_argument("scenario")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--port", type=int, default=0, help="master port (default: a free one)")
    p.add_argument("--timeout", type=float, default=None,
                   help="wall seconds before giving up (default: as long as the plans allow, "
                        "by their makespans and the drives' path timeouts, 300 s to plan)")
    p.add_argument("--trigger", action="store_true",
                   help="call /rosplan_mission/run_mission yourself (with autostart:=false)")
    p.set_defaults(launch_args=[])
    p.set_defaults(func=cmd_run)
    # roslaunch arguments (NAME:=VALUE) may come anywhere after the scenario
    args, extra = parser.parse_known_args(argv)
    stray = [a for a in extra if ":=" not in a]
    if stray or (extra and args.command != "run"):
        parser.error("unrecognized arguments: %s" % " ".join(stray or extra))
    if extra:
        args.launch_args = list(args.launch_args) + extra
    try:
        status: int = args.func(args)
        return status
    except ScenarioError as e:
        print("error: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
