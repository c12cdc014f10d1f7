#!/usr/bin/env python3
"""A dispatch that no interface accepts is diagnosed: the dispatcher (no ~domain_path: it reads
the knowledge base's) warns after ~accept_warning, times it out, and its report names the
action, the robot parameter and what each interface that saw it said."""
import os
import sys
import unittest

import rospy
from rosplan_dispatch_msgs.msg import CompletePlan
from rosplan_dispatch_msgs.srv import DispatchService

import rostest
from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.planning.readers import read_plan_output
from rosplan_multirobot.planning.steps import to_plan_steps
from rosplan_multirobot.ros.convert.plan_conversion import complete_plan
from rosplan_multirobot.srv import DispatchReport

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class Diagnosis(unittest.TestCase):
    def test_an_unaccepted_action_is_named_with_who_refused_it(self):
        domain = load_domain(os.path.join(ROOT, "domains/doors/domain.pddl"))
        problem = load_problem(os.path.join(ROOT, "domains/doors/sim1.pddl"), domain)
        with open(os.path.join(ROOT, "test/unit/data/plans/doors_sim1_popf.plan")) as f:
            steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
        pub = rospy.Publisher("/rosplan_parsing_interface/complete_plan", CompletePlan,
                              queue_size=1, latch=True)
        for name in ("dispatch_plan", "dispatch_report"):   # registered one after the other
            rospy.wait_for_service("/rosplan_plan_dispatcher/" + name, 30)
        pub.publish(complete_plan(domain, steps, plan_id=3))
        rospy.sleep(1.0)
        result = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", DispatchService)()
        self.assertFalse(result.success)
        report = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_report", DispatchReport)()
        self.assertEqual((report.plan_id, report.outcome, report.failure_kind), (3, "failed", "timeout"))
        self.assertIn("action 1 (goto_waypoint robot2 wp0 wp5): no interface accepted it", report.reason)
        self.assertIn("parameters v=robot2 from=wp0 to=wp5", report.reason)
        self.assertIn("/fake_robot: other robot (addressed to robot 'robot2'", report.reason)


if __name__ == "__main__":
    rospy.init_node("test_diagnosis")
    rostest.rosrun("rosplan_multirobot", "diagnosis", Diagnosis, sys.argv)
