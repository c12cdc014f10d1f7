"""mission_runner: start a scenario's mission once everything is up, report, and exit.

Waits for ~wait_for (services), calls /rosplan_mission/run_mission, waits ~settle seconds of ROS
time so the recorder gets the last messages, logs the outcome and, with ~result_file, writes it
as JSON. Marked required in the scenario launch files, its exit ends the whole run."""
import json

import rospy

from rosplan_multirobot.srv import RunMission


def main():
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
        import time
        time.sleep(wall_delay)
    start = rospy.get_time()
    try:
        res = rospy.ServiceProxy(service, RunMission)()
        result = {"success": res.success, "goal_achieved": res.goal_achieved,
                  "replans": res.replans, "detail": res.detail}
    except rospy.ServiceException as e:
        result = {"success": False, "goal_achieved": False, "replans": 0,
                  "detail": "run_mission failed: %s" % e}
    result["mission_time"] = rospy.get_time() - start
    rospy.loginfo("mission_runner: %s", json.dumps(result))
    if result_file:
        with open(result_file, "w") as f:
            json.dump(result, f, indent=2)
    rospy.sleep(settle)
