"""mission_runner: start a scenario's mission once everything is up, report, and exit.

Waits for ~wait_for (services), calls /rosplan_mission/run_mission, waits ~settle seconds of ROS
time so the recorder gets the last messages, logs the outcome and, with ~result_file, writes it
as JSON: success, goal_achieved, replans, detail (the last attempt's reason: the dispatcher's or
the planner's), mission_time and every attempt as the mission published it on its status topic.
Marked required in the scenario launch files, its exit ends the whole run."""
import json
import threading
import time
from typing import Any

import rospy

from rosplan_multirobot.msg import MissionStatus
from rosplan_multirobot.ros.adapters.clock import bounded_sleep
from rosplan_multirobot.srv import RunMission


def main() -> None:
    rospy.init_node("mission_runner")
    service = rospy.get_param("~mission_service", "/rosplan_mission/run_mission")
    waits = rospy.get_param("~wait_for", "").split()
    delay = float(rospy.get_param("~start_delay", 1.0))
    settle = float(rospy.get_param("~settle", 1.0))
    result_file = rospy.get_param("~result_file", "")
    # rosbag record finds topics by polling the master about once a wall second: at a high
    # real-time factor the sim-time delay alone is over before the recorder subscribes
    wall_delay = float(rospy.get_param("~start_wall_delay", 0.0))
    for name in [service] + waits:
        try:
            rospy.wait_for_service(name, timeout=60.0)
        except rospy.ROSException as err:
            rospy.logfatal("mission_runner: service %s did not come up in 60 s", name)
            raise SystemExit(1) from err
    rospy.sleep(delay)     # ROS time: lets the robots' odometry and the recorder start
    if wall_delay > 0:
        time.sleep(wall_delay)
    attempts, lock, started = [], threading.Lock(), threading.Event()

    def on_status(msg: Any) -> None:
        if started.is_set():         # not a latched status of an earlier mission
            with lock:
                attempts.append({"attempt": msg.attempt, "stage": msg.stage, "ok": msg.ok,
                                 "goal_achieved": msg.goal_achieved, "detail": msg.detail})
    rospy.Subscriber(rospy.get_param("~status_topic", "/rosplan_mission/status"), MissionStatus,
                     on_status, queue_size=50)
    time.sleep(0.5)                  # a latched earlier status arrives (and is left out)
    started.set()
    start = rospy.get_time()
    try:
        res = rospy.ServiceProxy(service, RunMission)()
        result = {"success": res.success, "goal_achieved": res.goal_achieved,
                  "replans": res.replans, "detail": res.detail}
    except rospy.ServiceException as e:
        result = {"success": False, "goal_achieved": False, "replans": 0,
                  "detail": "run_mission failed: %s" % e}
    result["mission_time"] = rospy.get_time() - start
    # the last status message reaches the subscriber; bounded in wall seconds, as the settle
    # below: a dead simulator stops the ROS clock, and the runner must still exit
    bounded_sleep(0.2, 1.0)
    with lock:
        result["attempts"] = list(attempts)
    rospy.loginfo("mission_runner: %s", json.dumps(result))
    if result_file:
        with open(result_file, "w") as f:
            json.dump(result, f, indent=2)
    if not bounded_sleep(settle, settle + 5.0):
        rospy.logwarn("mission_runner: the ROS clock did not advance %.1f s in %.1f wall seconds "
                      "(is the simulator dead?): exiting", settle, settle + 5.0)
