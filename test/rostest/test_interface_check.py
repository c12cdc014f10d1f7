#!/usr/bin/env python3
"""interface_check.test: a plan whose actions no live interface serves is refused before its
first dispatch, within seconds, naming the (robot, operator) pairs; a served plan runs."""
import os
import sys
import time
import unittest

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, CompletePlan
from rosplan_dispatch_msgs.srv import DispatchService

import rostest
from rosplan_multirobot.pddl import PlanStep, load_domain, load_problem
from rosplan_multirobot.planning.readers import read_plan_output
from rosplan_multirobot.planning.steps import to_plan_steps
from rosplan_multirobot.ros.convert.plan_conversion import complete_plan
from rosplan_multirobot.srv import DispatchReport

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DISPATCHER = "/rosplan_plan_dispatcher"
SERVICE_DEADLINE = 30.0


def domain_problem():
    domain = load_domain(os.path.join(ROOT, "domains/doors/domain.pddl"))
    return domain, load_problem(os.path.join(ROOT, "domains/doors/sim1.pddl"), domain)


class InterfaceCheck(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dispatched = []
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch,
                         lambda m: cls.dispatched.append((m.plan_id, m.action_id, m.name)))
        cls.pub = rospy.Publisher("/rosplan_parsing_interface/complete_plan", CompletePlan,
                                  queue_size=1, latch=True)
        for name in (DISPATCHER + "/dispatch_plan", "/robot1/simulated_action_interface/get_loggers",
                     "/robot2/simulated_action_interface/get_loggers"):
            rospy.wait_for_service(name, SERVICE_DEADLINE)
        cls.dispatch = rospy.ServiceProxy(DISPATCHER + "/dispatch_plan", DispatchService)
        cls.report = rospy.ServiceProxy(DISPATCHER + "/dispatch_report", DispatchReport)

    def run_plan(self, msg):
        self.pub.publish(msg)
        rospy.sleep(1.0)
        start = time.monotonic()
        result = self.dispatch()
        return result, time.monotonic() - start, self.report()

    def test_1_door_actions_of_a_goto_only_robot_are_refused_at_once(self):
        domain, problem = domain_problem()
        with open(os.path.join(ROOT, "test/unit/data/plans/doors_sim1_popf.plan")) as f:
            steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
        result, seconds, report = self.run_plan(complete_plan(domain, steps, plan_id=7))
        self.assertFalse(result.success)
        self.assertLess(seconds, 5.0, "the check must not wait for acceptance timeouts")
        self.assertEqual(report.failure_kind, "configuration")
        self.assertIn("robot1 open_door (action 2)", report.reason)
        self.assertIn("robot1 close_door (action 5)", report.reason)
        self.assertNotIn("robot2", report.reason.split(";")[0])
        self.assertEqual([d for d in self.dispatched if d[0] == 7], [], "nothing is dispatched")

    def test_2_a_plan_every_interface_serves_runs(self):
        domain, _ = domain_problem()
        steps = [PlanStep(0.0, "goto_waypoint", ("robot2", "wp0", "wp5"), 1.0)]
        result, seconds, report = self.run_plan(complete_plan(domain, steps, plan_id=8))
        self.assertTrue(result.success, report.reason)
        self.assertIn((8, 0, "goto_waypoint"), self.dispatched)


if __name__ == "__main__":
    rospy.init_node("test_interface_check")
    rostest.rosrun("rosplan_multirobot", "interface_check", InterfaceCheck, sys.argv)
