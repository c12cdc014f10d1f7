#!/usr/bin/env python3
"""rviz/fleet.rviz loaded by RViz under Xvfb (rosplan_multirobot.ros.nodes.rviz_check): every display
(map, waypoints, fleet markers, reserved paths, TF) comes up with status Ok once the nodes it
shows run; fleet_markers draws both robots, a planned path and the doors. The screenshot goes to
build/screenshots/rviz_fleet.png (docs/images/ with RMR_UPDATE_SCREENSHOTS=1)."""
import json
import os
import shutil
import subprocess
import sys
import time
import unittest

import rospkg
import rospy
from visualization_msgs.msg import MarkerArray

import rostest
from rosplan_multirobot.msg import RobotPath
from rosplan_multirobot.srv import PlanPath

PKG = rospkg.RosPack().get_path("rosplan_multirobot")
OUT = os.path.join(PKG, "docs", "images") if os.environ.get("RMR_UPDATE_SCREENSHOTS") \
    else os.path.join(PKG, "build", "screenshots")


class RvizFleetTest(unittest.TestCase):
    def test_fleet_config_comes_up_without_errors(self):
        self.assertIsNotNone(shutil.which("xvfb-run"), "xvfb-run missing (make setup installs xvfb)")
        rospy.wait_for_service("/nav_multirobot/plan_path", 30)
        answer = rospy.ServiceProxy("/nav_multirobot/plan_path", PlanPath)(
            robot_name="robot1", start_x=4, start_y=5, start_heading=0, goal_x=4, goal_y=1,
            earliest_start_step=-1)
        self.assertTrue(answer.success, answer.message)
        paths = rospy.Publisher("/robot_paths", RobotPath, queue_size=1, latch=True)
        paths.publish(RobotPath(robot_name="robot1", steps=answer.steps))
        deadline = time.monotonic() + 20
        while True:
            markers = rospy.wait_for_message("/fleet_markers/markers", MarkerArray, timeout=10)
            kinds = {(m.ns, m.id) for m in markers.markers}
            if {("robots", 0), ("robots", 1), ("planned_paths", 0), ("doors", 0), ("doors", 1)} <= kinds:
                break
            self.assertLess(time.monotonic(), deadline, "fleet_markers drew %s" % sorted(kinds))
        build = os.path.join(PKG, "build", "screenshots")
        for d in (OUT, build):
            os.makedirs(d, exist_ok=True)
        shot, report = os.path.join(OUT, "rviz_fleet.png"), os.path.join(build, "rviz_fleet.json")
        for f in (shot, report):
            if os.path.exists(f):
                os.remove(f)
        run = subprocess.run(
            ["xvfb-run", "-a", "-s", "-screen 0 1280x900x24", sys.executable, "-m",
             "rosplan_multirobot.ros.nodes.rviz_check", os.path.join(PKG, "rviz", "fleet.rviz"),
             "--wait", "5", "--screenshot", shot, "--json", report],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=90)
        self.assertTrue(os.path.exists(report), run.stdout[-3000:])
        with open(report) as f:
            result = json.load(f)
        statuses = {d["name"]: (d["class"], d["status"]) for d in result["displays"]}
        self.assertEqual(sorted(c for c, _ in statuses.values()),
                         ["rviz/Map", "rviz/MarkerArray", "rviz/MarkerArray", "rviz/MarkerArray", "rviz/TF"])
        self.assertEqual({n for n, (_, s) in statuses.items() if s != "Ok"}, set(), run.stdout[-3000:])
        self.assertEqual(run.returncode, 0, run.stdout[-3000:])
        self.assertGreater(os.path.getsize(shot), 20000)


if __name__ == "__main__":
    rospy.init_node("test_rviz_fleet")
    rostest.rosrun("rosplan_multirobot", "test_rviz_fleet", RvizFleetTest)
