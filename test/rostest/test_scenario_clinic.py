#!/usr/bin/env python3
"""Runs the scenario tool's `run` command on docs/examples/clinic/scenario.yaml, a domain of its
own (issue 27 items 1 and 3): the mission reaches the goal with robot key r, every action is
attributed to its robot, and the plan drives through the gate it opens, whose (dist ?a ?b) the
generated problem defines though the gate is shut at the start."""
import os
import re
import subprocess
import sys
import tempfile
import unittest

import rospkg

import rostest

ROOT = rospkg.RosPack().get_path("rosplan_multirobot")
SCENARIO = os.path.join(ROOT, "docs", "examples", "clinic", "scenario.yaml")


class ScenarioClinicRun(unittest.TestCase):
    def test_clinic_scenario_runs_to_the_goal(self):
        out = tempfile.mkdtemp(prefix="scenario_clinic_")
        env = dict(os.environ)
        env.pop("ROS_MASTER_URI", None)   # the tool starts its own master
        proc = subprocess.run(
            [sys.executable, "-m", "rosplan_multirobot.scenario", "run", SCENARIO, "--out", out,
             "--timeout", "180", "real_time_factor:=5"],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=220)
        tail = proc.stdout[-3000:]
        self.assertEqual(proc.returncode, 0, tail)
        self.assertIn("mission succeeded, goal achieved", proc.stdout, tail)
        self.assertIn("robots arrived 2/2 (bot2, bot3)", proc.stdout, tail)
        self.assertIn("contacts: robot-robot 0, robot-wall 0", proc.stdout, tail)
        with open(os.path.join(out, "mission.launch")) as f:
            launch = f.read()
        self.assertIn('<arg name="robot_param_key" value="r"/>', launch)
        self.assertIn('<arg name="drive_action" value="move"/>', launch)
        with open(os.path.join(out, "rosplan_data", "plan.pddl")) as f:
            plan = f.read().lower()
        # the porter opens the gate and bot2 drives through it
        self.assertRegex(plan, r"\(push_open porter w switch hall_gate ward_gate\)")
        self.assertTrue(re.search(r"\(move bot2 (hall_gate ward_gate|ward_gate hall_gate)\)", plan), plan)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_scenario_tool_clinic", ScenarioClinicRun)
