"""The ROS part of the scenario tool's `run`: roslaunch a generated launch file on a private
master, follow the mission (ros/adapters/mission_monitor.py) and the simulator's contacts,
print progress until the mission ends, write summary.json, then stop the launch and analyse the
run's bag (rosplan_multirobot.analysis: goal, arrivals, contacts, makespan, plots into DIR).

    python -m rosplan_multirobot.ros.nodes.scenario_run SCENARIO.yaml --launch LAUNCH --out DIR
        [--port P] [--timeout S] [--trigger] [NAME:=VALUE ...]

`python -m rosplan_multirobot.scenario run` generates and checks the files, then runs this. The
run times out after --timeout wall seconds, by default by the plan (scenario/outcome.py
RunDeadline). A failed or timed-out run names the actions that failed and why, and what was
still running. Exit status 0 when the goal was achieved, 1 when the mission failed, timed out or
the launch ended early.
"""
import argparse
import json
import os
import subprocess
import sys
import threading
import time
from typing import Any, Dict, List, Optional, Tuple

import rosgraph
import rospy
from std_msgs.msg import String

from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.ros.adapters.mission_monitor import MissionMonitor
from rosplan_multirobot.scenario.load import load_scenario
from rosplan_multirobot.scenario.model import Scenario
from rosplan_multirobot.scenario.outcome import RunDeadline, arrival_check, explain, launch_values
from rosplan_multirobot.scenario.runner import free_port, read_result, stop_launch, write_summary
from rosplan_multirobot.srv import RunMission


def wait_for_master(timeout: float) -> bool:
    """True once the master answers, False after timeout wall seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if rosgraph.is_master_online():
            return True
        time.sleep(0.2)
    return False


class ContactCount:
    """Robot-robot and robot-wall contacts as the simulator reports them (/contacts), and its
    latest contact summary (~contact_summary, latched)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.robot_robot = self.robot_wall = 0
        self.summary: Dict[str, Any] = {}
        self.subs = [rospy.Subscriber("/contacts", ContactEvent, self._on_contact, queue_size=100),
                     rospy.Subscriber("/bullet_sim/contact_summary", String, self._on_summary)]

    def _on_contact(self, msg: Any) -> None:
        wall = msg.body_b == "wall" or msg.body_b.startswith("door")
        with self.lock:
            if wall:
                self.robot_wall += 1
            else:
                self.robot_robot += 1

    def _on_summary(self, msg: Any) -> None:
        try:
            data = json.loads(msg.data)
        except ValueError:
            return
        with self.lock:
            self.summary = data

    def close(self) -> Dict[str, Any]:
        for sub in self.subs:
            sub.unregister()
        with self.lock:
            return {"robot_robot": self.robot_robot, "robot_wall": self.robot_wall,
                    "simulator": dict(self.summary)}


def run(scenario: Scenario, launch: str, out: str, port: int, timeout: Optional[float],
        trigger: bool, launch_args: List[str]) -> int:
    """roslaunch `launch` on a private master, watch the mission, stop the launch (the recorder
    closes the bag) and analyse the bag; the exit status."""
    port = port or free_port()
    os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d/" % port
    os.environ.setdefault("ROS_HOSTNAME", "127.0.0.1")
    log_path = os.path.join(out, "roslaunch.log")
    values = launch_values(launch, launch_args)
    deadline = RunDeadline(_number(values.get("path_timeout_factor"), 3.0),
                           _number(values.get("path_timeout_margin"), 20.0),
                           _number(values.get("path_timeout"), 0.0), fixed=timeout,
                           cancel_wait=_number(values.get("cancel_wait"), 0.0),
                           robot_key=scenario.vocabulary.robot_key)
    print("scenario %s: %d robots, files in %s" % (scenario.name, len(scenario.robots), out))
    print("roslaunch on a private master at %s (output in %s)" % (os.environ["ROS_MASTER_URI"], log_path))
    print("timeout: %s" % deadline.describe())
    with open(log_path, "w") as log:
        proc = subprocess.Popen(["roslaunch", "-p", str(port), launch] + launch_args,
                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        status, verdict, counted = watch(scenario, proc, out, deadline, trigger)
    finally:
        stop_launch(proc)
    bag = values.get("bag", "") if values.get("record") == "true" else ""
    analyse(scenario, bag, out, counted)
    print("result: %s (files in %s)" % (verdict, out))
    return status


def _number(text: Optional[str], default: float) -> float:
    try:
        return float(text) if text not in (None, "") else default
    except ValueError:      # a $(eval ...) or $(arg ...): the default
        return default


def analyse(scenario: Scenario, bag: str, out: str, counted: List[str]) -> None:
    """The analysis of the run's bag (headline, metrics.json, plots) into out/analysis, or why
    there is none; its arrivals at the scenario's goal waypoints against `counted`, the robots
    the progress line counted arrived."""
    if not bag:
        print("analysis: none (no bag recorded: record:=false)")
        return
    if not os.path.exists(bag):
        active = bag + ".active"
        print("analysis: none (no bag at %s%s)" % (
            bag, "; the recorder left %s unclosed" % active if os.path.exists(active) else ""))
        return
    from rosplan_multirobot.analysis.__main__ import report
    from rosplan_multirobot.analysis.bag import read_bag
    print("== analysis of %s (%.1f MB)" % (bag, os.path.getsize(bag) / 1e6))
    try:
        m = report(read_bag(bag), os.path.join(out, "analysis"), scenario.world,
                   scenario.vocabulary, full=False)
    except Exception as e:   # a damaged bag must not hide the run's own outcome
        print("analysis failed: %s: %s" % (type(e).__name__, e))
        return
    if scenario.goals.robots:
        print(arrival_check(scenario.goals.robots, m["arrivals"], counted))
    print("bag: %s" % bag)


def _trigger(timeout: float) -> None:
    try:
        rospy.wait_for_service("/rosplan_mission/run_mission", timeout)
        rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
    except (rospy.ROSException, rospy.ServiceException) as e:
        print("error: run_mission: %s" % e)


def watch(scenario: Scenario, proc: "subprocess.Popen[Any]", out: str, deadline: RunDeadline,
          trigger: bool) -> Tuple[int, str, List[str]]:
    """Print the mission's progress until it ends, the launch ends or the deadline passes; the
    exit status, the closing line and the robots counted arrived. A failed or timed-out run
    prints what failed and why."""
    if not wait_for_master(30.0):
        print("error: the master did not come up; see %s/roslaunch.log" % out)
        return 1, "mission did not start: no master", []
    rospy.init_node("scenario_run", anonymous=True, disable_signals=True)
    monitor = MissionMonitor(list(scenario.robots), scenario.goals.robots,
                             vocabulary=scenario.vocabulary)
    contacts = ContactCount()
    if trigger:
        # Only with autostart:=false: mission_runner (autostart) calls the service itself.
        threading.Thread(target=_trigger, args=(deadline.plan_wait,), daemon=True).start()
    start, last_line, last_print = time.monotonic(), None, 0.0
    outcome, timed_out = "timeout", None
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
        with monitor.lock:
            timed_out = deadline.check(monitor.progress, now, rospy.get_time())
        if timed_out:
            break
        time.sleep(0.25)
    time.sleep(0.5)  # the last feedback messages
    print("[%6.1fs] %s" % (time.monotonic() - start, monitor.line()))
    snap = monitor.snapshot()
    with monitor.lock:
        why = explain(monitor.progress, rospy.get_time())
    monitor.close()
    counted = contacts.close()
    rospy.signal_shutdown("mission over")
    result = read_result(os.path.join(out, "result.json"))
    summary = write_summary(os.path.join(out, "summary.json"), snap, result, counted,
                            time.monotonic() - start, timed_out, why)
    print("contacts: robot-robot %d, robot-wall %d; replans %d" % (
        counted["robot_robot"], counted["robot_wall"], summary["replans"]))
    achieved: Optional[bool]
    if snap["finished"]:
        achieved, detail = snap["goal_achieved"], snap["detail"]
    elif result:
        achieved, detail = result.get("goal_achieved", False), result.get("detail", "")
    elif outcome == "timeout":
        print("error: %s" % timed_out)
        for text in why:
            print("  %s" % text)
        return 1, "mission timed out: %s" % timed_out, snap["arrived"]
    else:
        print("error: roslaunch exited (status %s) before the mission ended; see %s/roslaunch.log"
              % (proc.returncode, out))
        for text in why:
            print("  %s" % text)
        return 1, "mission did not end: roslaunch exited (status %s)" % proc.returncode, snap["arrived"]
    verdict = "mission %s: %s" % ("succeeded, goal achieved" if achieved else "failed", detail)
    print(verdict)
    if not achieved:
        for text in why:
            print("  %s" % text)
    return (0 if achieved else 1), verdict, snap["arrived"]


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rosplan_multirobot.ros.nodes.scenario_run",
                                     description="Run a generated scenario launch file on a private master.")
    parser.add_argument("scenario")
    parser.add_argument("--launch", required=True, help="the generated launch file")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--port", type=int, default=0, help="master port (default: a free one)")
    parser.add_argument("--timeout", type=float, default=None,
                        help="wall seconds before giving up (default: by the plan)")
    parser.add_argument("--trigger", action="store_true",
                        help="call /rosplan_mission/run_mission yourself (with autostart:=false)")
    args, extra = parser.parse_known_args(argv)
    stray = [a for a in extra if ":=" not in a]
    if stray:
        parser.error("unrecognized arguments: %s" % " ".join(stray))
    return run(load_scenario(args.scenario), args.launch, args.out, args.port, args.timeout,
               args.trigger, extra)


if __name__ == "__main__":
    sys.exit(main())
