#!/usr/bin/env python3
"""A warehouse scenario end to end through the scenario tool (`python -m rosplan_multirobot.scenario
run`, its own private master): the goal is reached, no two robots touched and the mission needed
at most ~max_replans replans. Params: ~scenario (relative to the package), ~args (launch
arguments NAME:=VALUE, space-separated), ~timeout (wall s for the mission), ~max_replans;
~generate "SEED:ROBOTS" runs a generated warehouse instead of ~scenario
(scenario/warehouses.py writes its world and scenario into a temporary directory first) and
~min_crossing (default 5) is how many of its robots must cross its door corridor, both ways."""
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
        cls.crossing = None
        generated = str(rospy.get_param("~generate", ""))
        if generated:
            scenario = cls.generate(generated)
        env = dict(os.environ)
        env.pop("ROS_MASTER_URI", None)      # the tool starts its own master
        command = [sys.executable, "-m", "rosplan_multirobot.scenario", "run",
                   os.path.join(ROOT, scenario), "--out", cls.out, "--timeout", str(timeout)]
        command += shlex.split(rospy.get_param("~args", ""))
        # `run` records a bag and analyses it by default; a 16-robot bag is still hundreds of MB
        # (issue 27 item 7), beyond this test's time limit to read: these runs check the summary
        if not any(a.startswith("record:=") for a in command):
            command.append("record:=false")
        proc = subprocess.run(command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, timeout=timeout + 60)
        cls.returncode, cls.output = proc.returncode, proc.stdout
        with open(os.path.join(cls.out, "summary.json")) as f:
            cls.summary = json.load(f)
        rospy.loginfo("test_warehouse_run: %s", json.dumps(cls.summary))
        print("warehouse run summary: %s" % json.dumps(cls.summary), flush=True)

    @classmethod
    def generate(cls, spec):
        """Write the generated warehouse SEED:ROBOTS into a temporary directory; its scenario."""
        from rosplan_multirobot.scenario.warehouses import (
            crossing_robots,
            generate_warehouse,
            warehouse_scenario,
            write_warehouse,
        )
        seed, _, robots = spec.partition(":")
        directory = tempfile.mkdtemp(prefix="warehouse_generated_")
        paths = write_warehouse(int(seed), int(robots or 16), directory)
        house = generate_warehouse(int(seed), int(robots or 16))
        cls.crossing = crossing_robots(house, warehouse_scenario(house))
        print("generated warehouse %s in %s, crossing the door: %s"
              % (spec, directory, cls.crossing), flush=True)
        return paths["scenario"]

    def test_generated_warehouse_is_crossed_both_ways(self):
        if self.crossing is None:
            self.skipTest("not a generated warehouse")
        self.assertGreaterEqual(len(self.crossing), rospy.get_param("~min_crossing", 5))
        self.assertEqual(set(self.crossing.values()), {"in", "out"}, self.crossing)

    def test_generated_warehouse_no_wall_contact(self):
        if self.crossing is None:
            self.skipTest("not a generated warehouse")
        self.assertEqual(self.summary["contacts"]["robot_wall"], 0, self.summary)
        simulator = self.summary["contacts"]["simulator"]
        if simulator:
            self.assertEqual(simulator.get("robot_wall"), 0, simulator)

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
