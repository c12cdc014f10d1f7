#!/usr/bin/env python3
"""Runs the scenario tool's `run` command on scenarios/sim1.yaml (its own master on a free port)
and checks that the generated files reach the goal and equal the hand-written problem."""
import os
import subprocess
import sys
import tempfile
import unittest

import rospkg

import rostest
from rosplan_multirobot.pddl import load_domain, load_problem

ROOT = rospkg.RosPack().get_path("rosplan_multirobot")


class ScenarioToolRun(unittest.TestCase):
    def test_sim1_scenario_runs_to_the_goal(self):
        out = tempfile.mkdtemp(prefix="scenario_sim1_")
        env = dict(os.environ)
        env.pop("ROS_MASTER_URI", None)   # the tool starts its own master
        proc = subprocess.run(
            [sys.executable, "-m", "rosplan_multirobot.scenario", "run",
             os.path.join(ROOT, "scenarios", "sim1.yaml"), "--out", out, "--timeout", "180",
             "real_time_factor:=5"],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=220)
        tail = proc.stdout[-3000:]
        self.assertEqual(proc.returncode, 0, tail)
        self.assertIn("mission succeeded, goal achieved", proc.stdout, tail)
        self.assertIn("robots arrived 1/1", proc.stdout, tail)
        domain = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))
        mine = load_problem(os.path.join(out, "problem.pddl"), domain)
        seed = load_problem(os.path.join(ROOT, "domains", "doors", "sim1.pddl"), domain)
        self.assertEqual((mine.objects, mine.init), (seed.objects, seed.init))


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_scenario_tool_sim1", ScenarioToolRun)
