#!/usr/bin/env python3
"""A warehouse scenario end to end through the scenario tool (`python -m rosplan_multirobot.scenario
run`, its own private master): the goal is reached, no two robots touched and the mission needed
at most ~max_replans replans. Params: ~scenario (relative to the package), ~args (launch
arguments NAME:=VALUE, space-separated), ~timeout (wall s for the mission), ~max_replans."""
import json
import os
import shlex
import subprocess
import sys
import tempfile
import unittest

import rospkg
import rospy

import rostest

ROOT = rospkg.RosPack().get_path("rosplan_multirobot")


class WarehouseRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        scenario = rospy.get_param("~scenario", "scenarios/warehouse16.yaml")
        timeout = float(rospy.get_param("~timeout", 200.0))
        cls.out = tempfile.mkdtemp(prefix="warehouse_")
        env = dict(os.environ)
        env.pop("ROS_MASTER_URI", None)      # the tool starts its own master
        command = [sys.executable, "-m", "rosplan_multirobot.scenario", "run",
                   os.path.join(ROOT, scenario), "--out", cls.out, "--timeout", str(timeout)]
        command += shlex.split(rospy.get_param("~args", ""))
        proc = subprocess.run(command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, timeout=timeout + 60)
        cls.returncode, cls.output = proc.returncode, proc.stdout
        with open(os.path.join(cls.out, "summary.json")) as f:
            cls.summary = json.load(f)
        rospy.loginfo("test_warehouse_run: %s", json.dumps(cls.summary))
        print("warehouse run summary: %s" % json.dumps(cls.summary), flush=True)

    def test_goal_reached_with_few_replans(self):
        tail = self.output[-4000:]
        self.assertEqual(self.returncode, 0, tail)
        self.assertIn("mission succeeded, goal achieved", self.output, tail)
        self.assertTrue(self.summary["goal_achieved"], self.summary)
        self.assertLessEqual(self.summary["replans"], rospy.get_param("~max_replans", 2),
                             self.summary)

    def test_no_robot_robot_contact(self):
        self.assertEqual(self.summary["contacts"]["robot_robot"], 0, self.summary)
        simulator = self.summary["contacts"]["simulator"]
        if simulator:
            self.assertEqual(simulator.get("robot_robot"), 0, simulator)


if __name__ == "__main__":
    rospy.init_node("test_warehouse_run")
    rostest.rosrun("rosplan_multirobot", "test_warehouse_run", WarehouseRun)
