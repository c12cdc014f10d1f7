"""What the rostests of the example missions under docs/examples/ check (issue 27 item 8): `python
-m rosplan_multirobot.scenario run FILE` alone reaches the goal, the user's goal facts among it,
with 0 contacts, and the analysis attributes every action to the robot its plan step names.

run_example runs the tool and returns what the checks read; the checks are assertions of a
unittest.TestCase, so each test module stays a few lines.
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest
from dataclasses import dataclass
from typing import Dict, List

import rospkg

from rosplan_multirobot.pddl import load_domain, load_problem, validate_plan
from rosplan_multirobot.planning.steps import read_plan_steps
from rosplan_multirobot.scenario.load import load_scenario

ROOT = rospkg.RosPack().get_path("rosplan_multirobot")
# wall seconds: the tool's own deadline, then the subprocess's
RUN_TIMEOUT = 90
PROCESS_TIMEOUT = 120


@dataclass
class ExampleRun:
    scenario_path: str
    out: str
    output: str
    returncode: int

    @property
    def tail(self) -> str:
        return self.output[-3000:]

    def read(self, *parts: str) -> str:
        with open(os.path.join(self.out, *parts)) as f:
            return f.read()

    def metrics(self) -> Dict:
        return json.loads(self.read("analysis", "metrics.json"))


def run_example(name: str) -> ExampleRun:
    """`scenario run` on docs/examples/NAME/scenario.yaml at 5 x real time, with its bag (the
    analysis reads it)."""
    path = os.path.join(ROOT, "docs", "examples", name, "scenario.yaml")
    out = tempfile.mkdtemp(prefix="scenario_%s_" % name)
    env = dict(os.environ)
    env.pop("ROS_MASTER_URI", None)   # the tool starts its own master
    proc = subprocess.run(
        [sys.executable, "-m", "rosplan_multirobot.scenario", "run", path, "--out", out,
         "--timeout", str(RUN_TIMEOUT), "real_time_factor:=5"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        timeout=PROCESS_TIMEOUT)
    return ExampleRun(path, out, proc.stdout, proc.returncode)


def check_example(test: unittest.TestCase, run: ExampleRun, goal_facts: List[str]) -> None:
    """The run reached the goal with 0 contacts; the problem's goal holds goal_facts and the one
    plan executed achieves them; every dispatched action's robot, by the analysis, is the robot
    argument of its plan step, and every plan step was dispatched and succeeded."""
    test.assertEqual(run.returncode, 0, run.tail)
    test.assertIn("mission succeeded, goal achieved", run.output, run.tail)
    test.assertIn("contacts: robot-robot 0, robot-wall 0", run.output, run.tail)
    scenario = load_scenario(run.scenario_path)
    key = scenario.vocabulary.robot_key
    test.assertIn('<arg name="robot_param_key" value="%s"/>' % key, run.read("mission.launch"))

    # the generated problem (and so the knowledge base) carries the user's goal facts
    domain_path = (os.path.join(run.out, "domain.pddl") if os.path.exists(os.path.join(run.out, "domain.pddl"))
                   else scenario.domain_path)
    domain = load_domain(domain_path)
    problem = load_problem(os.path.join(run.out, "problem.pddl"), domain)
    wanted = {tuple(f.strip("()").split()) for f in goal_facts}
    test.assertTrue(wanted <= {a for _, a in problem.goal.literals()}, problem.goal.to_pddl())
    test.assertFalse(any(a in problem.init.facts for a in wanted), "a goal fact holds at the start")

    m = run.metrics()
    test.assertTrue(m["goal_achieved"], run.tail)
    test.assertEqual((m["plans"], m["replans"]), (1, 0), run.tail)
    test.assertEqual(m["robot_key"], key)
    test.assertEqual((m["robot_robot_contacts"], m["robot_wall_contacts"]), (0, 0), run.tail)

    # the one plan, from the initial state, ends with the user's goal facts true
    steps = read_plan_steps(domain, problem, run.read("rosplan_data", "plan.pddl"))
    result = validate_plan(domain, problem, steps)
    test.assertTrue(result.ok, result.reason)
    test.assertTrue(wanted <= result.final_state.facts)

    # every plan step dispatched once, succeeded, and attributed to the robot it names
    position = {op: [p.lstrip("?") for p, _ in action.parameters].index(key)
                for op, action in domain.actions.items()}
    planned = sorted((s.name, s.args[position[s.name]]) for s in steps)
    analysed = sorted((r["name"], r["robot"]) for r in m["actions"])
    test.assertEqual(analysed, planned, json.dumps(m["actions"], indent=1))
    test.assertTrue(all(r["outcome"] == "succeeded" for r in m["actions"]), m["actions"])
    test.assertTrue(set(r for _, r in planned) <= set(scenario.robots))
