"""The scenario tool's command line.

    python -m rosplan_multirobot.scenario validate SCENARIO.yaml
    python -m rosplan_multirobot.scenario generate SCENARIO.yaml --out DIR
    python -m rosplan_multirobot.scenario run SCENARIO.yaml --out DIR [--timeout S] [-- ARG:=VALUE ...]

`run` generates the files, starts the launch file with roslaunch on a private master (a free port,
never 11311), starts the mission through /rosplan_mission/run_mission and prints progress
(actions done / total, robots arrived) until the mission ends. Exit status 0 when the goal was
achieved, 1 when the mission failed or timed out, 2 for an invalid scenario.
"""
import argparse
import os
import signal
import socket
import subprocess
import sys
import threading
import time

from .generate import generate
from .model import ScenarioError, load_scenario


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def cmd_validate(args) -> int:
    scenario = load_scenario(args.scenario)
    print("%s: valid (%d robots, %d waypoints, %d doors)"
          % (args.scenario, len(scenario.robots), len(scenario.world.waypoints),
             len(scenario.world.doors)))
    return 0


def cmd_generate(args) -> int:
    scenario = load_scenario(args.scenario)
    for kind, path in generate(scenario, args.out).items():
        print("%-9s %s" % (kind, path))
    return 0


def _wait_for_master(timeout: float) -> bool:
    import rosgraph
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if rosgraph.is_master_online():
            return True
        time.sleep(0.2)
    return False


def _stop(proc: subprocess.Popen, grace: float = 15.0):
    if proc.poll() is not None:
        return
    os.killpg(proc.pid, signal.SIGINT)  # roslaunch shuts its nodes down cleanly on SIGINT
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def cmd_run(args) -> int:
    scenario = load_scenario(args.scenario)
    paths = generate(scenario, args.out)
    port = args.port or _free_port()
    os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d/" % port
    os.environ.setdefault("ROS_HOSTNAME", "127.0.0.1")
    log_path = os.path.join(args.out, "roslaunch.log")
    print("scenario %s: %d robots, files in %s" % (scenario.name, len(scenario.robots), args.out))
    print("roslaunch on a private master at %s (output in %s)" % (os.environ["ROS_MASTER_URI"], log_path))
    with open(log_path, "w") as log:
        proc = subprocess.Popen(["roslaunch", "-p", str(port), paths["launch"]] + args.launch_args,
                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        return _watch(scenario, proc, args)
    finally:
        _stop(proc)


def _watch(scenario, proc, args) -> int:
    if not _wait_for_master(30.0):
        print("error: the master did not come up; see %s/roslaunch.log" % args.out)
        return 1
    import rospy
    from rosplan_multirobot.ros.scenario_gui import MissionMonitor
    from rosplan_multirobot.srv import RunMission
    rospy.init_node("scenario_run", anonymous=True, disable_signals=True)
    monitor = MissionMonitor(list(scenario.robots), scenario.goals.robots)
    result = {}

    def trigger():
        # The mission node may start the mission itself; then this call answers "already
        # running" and the status topic still tells us when it ends.
        try:
            rospy.wait_for_service("/rosplan_mission/run_mission", args.timeout)
            r = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
            result.update(success=r.success, goal_achieved=r.goal_achieved, detail=r.detail)
        except (rospy.ROSException, rospy.ServiceException) as e:
            result.update(success=False, goal_achieved=False, detail=str(e), error=True)

    if not args.no_trigger:
        threading.Thread(target=trigger, daemon=True).start()
    start, last_line, last_print = time.monotonic(), None, 0.0
    while True:
        line = monitor.line()
        now = time.monotonic()
        if line != last_line or now - last_print > 10.0:
            print("[%6.1fs] %s" % (now - start, line), flush=True)
            last_line, last_print = line, now
        if monitor.finished:
            break
        if result and "already running" not in result.get("detail", ""):
            time.sleep(0.5)  # the service answered at the mission's end: let the last messages in
            break
        if proc.poll() is not None:
            print("error: roslaunch exited with status %d; see %s/roslaunch.log"
                  % (proc.returncode, args.out))
            return 1
        if now - start > args.timeout:
            print("error: the mission did not end within %.0f s" % args.timeout)
            return 1
        time.sleep(0.25)
    print("[%6.1fs] %s" % (time.monotonic() - start, monitor.line()))
    snap = monitor.snapshot()
    achieved = snap["goal_achieved"] if snap["finished"] else result.get("goal_achieved", False)
    detail = snap["detail"] or result.get("detail", "")
    print("mission %s: %s" % ("succeeded, goal achieved" if achieved else "failed", detail))
    monitor.close()
    rospy.signal_shutdown("mission over")
    return 0 if achieved else 1


def main(argv=None) -> int:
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
    p.add_argument("--timeout", type=float, default=300.0, help="seconds before giving up")
    p.add_argument("--no-trigger", action="store_true",
                   help="do not call /rosplan_mission/run_mission (the launch starts the mission)")
    p.add_argument("launch_args", nargs="*", help="roslaunch arguments such as real_time_factor:=4")
    p.set_defaults(func=cmd_run)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ScenarioError as e:
        print("error: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
