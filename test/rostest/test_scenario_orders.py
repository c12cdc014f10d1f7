#!/usr/bin/env python3
"""The scenario tool runs an order stream (issue 30, docs/goal-orders.md): docs/examples/depot's
orders.yaml, crates appearing at the bays while the carriers work. Every order is achieved, the
later ones spliced into the running plan, with 0 contacts; summary.json carries the figures."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import rospkg

import rostest

ROOT = rospkg.RosPack().get_path("rosplan_multirobot")


class ScenarioOrders(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out = tempfile.mkdtemp(prefix="scenario_orders_")
        env = dict(os.environ)
        env.pop("ROS_MASTER_URI", None)   # the tool starts its own master
        proc = subprocess.run(
            [sys.executable, "-m", "rosplan_multirobot.scenario", "run",
             os.path.join(ROOT, "docs", "examples", "depot", "orders.yaml"), "--out", cls.out,
             "--timeout", "150", "real_time_factor:=5", "record:=false"],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=200)
        cls.returncode, cls.output = proc.returncode, proc.stdout
        with open(os.path.join(cls.out, "summary.json")) as f:
            cls.summary = json.load(f)
        with open(os.path.join(cls.out, "orders.json")) as f:
            cls.orders = json.load(f)["orders"]
        with open(os.path.join(cls.out, "roslaunch.log")) as f:
            cls.log = f.read()

    def test_every_order_is_achieved(self):
        self.assertEqual(self.returncode, 0, self.output[-3000:])
        figures = self.summary["orders"]
        self.assertEqual(figures["orders"], len(self.orders))
        self.assertEqual(figures["achieved"], len(self.orders), figures)
        self.assertGreater(figures["tasks_per_hour"], 0)
        self.assertIsNotNone(figures["completion_p95_s"])

    def test_later_orders_are_spliced_into_the_running_plan(self):
        self.assertGreaterEqual(len(self.orders), 3)
        self.assertIn("spliced into plan", self.log)
        self.assertIn("orders 1 dispatched as plan", self.log)

    def test_no_contact(self):
        contacts = self.summary["contacts"]
        self.assertEqual((contacts["robot_robot"], contacts["robot_wall"]), (0, 0), contacts)

    def test_the_progress_line_follows_the_orders(self):
        self.assertIn("orders %d/%d achieved" % (len(self.orders), len(self.orders)), self.output)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_scenario_orders", ScenarioOrders)
