"""The scenario tool's command line.

    python -m rosplan_multirobot.scenario validate SCENARIO.yaml
    python -m rosplan_multirobot.scenario generate SCENARIO.yaml --out DIR
    python -m rosplan_multirobot.scenario run SCENARIO.yaml --out DIR [--timeout S] [NAME:=VALUE ...]

`run` generates the files, starts the launch file with roslaunch on a private master (a free port,
never 11311), prints progress
(actions done / total, robots arrived) until the mission ends (the generated launch file's
mission_runner starts the mission; with autostart:=false pass --trigger). Exit status 0 when the goal was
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
from typing import Any, List, Optional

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


def launch_arguments(launch_path: str) -> List[str]:
    """The top-level <arg> names of a generated launch file (what NAME:=VALUE may set)."""
    import xml.etree.ElementTree as ET
    return [a.get("name") for a in ET.parse(launch_path).getroot().findall("arg")]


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


def cmd_run(args) -> int:
    scenario = load_scenario(args.scenario)
    paths = generate(scenario, args.out)
    args.launch_args = check_cli_launch_args(args.launch_args, launch_arguments(paths["launch"]))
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
    contacts = ContactCount(rospy)
    if args.trigger:
        # Only with autostart:=false: mission_runner (autostart) calls the service itself.
        def trigger():
            try:
                rospy.wait_for_service("/rosplan_mission/run_mission", args.timeout)
                rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
            except (rospy.ROSException, rospy.ServiceException) as e:
                print("error: run_mission: %s" % e)
        threading.Thread(target=trigger, daemon=True).start()
    start, last_line, last_print = time.monotonic(), None, 0.0
    outcome = "timeout"
    while True:
        line = monitor.line()
        now = time.monotonic()
        if line != last_line or now - last_print > 10.0:
            print("[%6.1fs] %s" % (now - start, line), flush=True)
            last_line, last_print = line, now
        if monitor.finished:
            outcome = "status"
            break
        if proc.poll() is not None:  # mission_runner is required: the launch ends with it
            outcome = "launch ended"
            break
        if now - start > args.timeout:
            break
        time.sleep(0.25)
    time.sleep(0.5)  # the last feedback messages
    print("[%6.1fs] %s" % (time.monotonic() - start, monitor.line()))
    snap = monitor.snapshot()
    monitor.close()
    counted = contacts.close()
    rospy.signal_shutdown("mission over")
    result = _result_file(os.path.join(args.out, "result.json"))
    _write_summary(os.path.join(args.out, "summary.json"), snap, result, counted,
                   time.monotonic() - start)
    if snap["finished"]:
        achieved, detail = snap["goal_achieved"], snap["detail"]
    elif result:
        achieved, detail = result.get("goal_achieved", False), result.get("detail", "")
    elif outcome == "timeout":
        print("error: the mission did not end within %.0f s" % args.timeout)
        return 1
    else:
        print("error: roslaunch exited (status %s) before the mission ended; see %s/roslaunch.log"
              % (proc.returncode, args.out))
        return 1
    print("mission %s: %s" % ("succeeded, goal achieved" if achieved else "failed", detail))
    return 0 if achieved else 1


class ContactCount:
    """Robot-robot and robot-wall contacts as the simulator reports them (/contacts), and its
    latest contact summary (~contact_summary, latched)."""

    def __init__(self, rospy_module: Any) -> None:
        import json

        from std_msgs.msg import String

        from rosplan_multirobot.msg import ContactEvent
        self.lock = threading.Lock()
        self.robot_robot = self.robot_wall = 0
        self.summary = {}

        def on_contact(msg: ContactEvent) -> None:
            wall = msg.body_b == "wall" or msg.body_b.startswith("door")
            with self.lock:
                if wall:
                    self.robot_wall += 1
                else:
                    self.robot_robot += 1

        def on_summary(msg: String) -> None:
            try:
                data = json.loads(msg.data)
            except ValueError:
                return
            with self.lock:
                self.summary = data

        self.subs = [rospy_module.Subscriber("/contacts", ContactEvent, on_contact, queue_size=100),
                     rospy_module.Subscriber("/bullet_sim/contact_summary", String, on_summary)]

    def close(self) -> dict:
        for sub in self.subs:
            sub.unregister()
        with self.lock:
            return {"robot_robot": self.robot_robot, "robot_wall": self.robot_wall,
                    "simulator": dict(self.summary)}


def _write_summary(path: str, snap: dict, result: Optional[dict], contacts: dict,
                   seconds: float) -> None:
    """summary.json: the outcome, the replans and the contacts of a run (what tests read)."""
    import json
    summary = {"finished": bool(snap.get("finished")),
               "goal_achieved": bool(snap.get("goal_achieved") or (result or {}).get(
                   "goal_achieved")),
               "replans": (result or {}).get("replans"), "detail": snap.get("detail", ""),
               "contacts": contacts, "wall_seconds": round(seconds, 1)}
    with open(path, "w") as f:
        json.dump(summary, f, indent=2)
    print("contacts: robot-robot %d, robot-wall %d; replans %s" % (
        contacts["robot_robot"], contacts["robot_wall"], summary["replans"]))


def _result_file(path):
    import json
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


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
        return args.func(args)
    except ScenarioError as e:
        print("error: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
