#!/usr/bin/env python3
"""Dispatch sim1's POPF plan through rosplan_plan_dispatcher (multirobot mode) to a fake robot.

The plan is published as a CompletePlan directly (no planner / parsing nodes were available when
this test was written); the KB holds sim1's initial state and is changed by the fake robot only.
"""
import os
import sys
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import KeyValue

from rosplan_multirobot.msg import ActionDispatch, CompletePlan
from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.planning.readers import read_plan_output
from rosplan_multirobot.planning.steps import to_plan_steps
from rosplan_multirobot.srv import DispatchService, GetAttributeService

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def sim1_plan():
    domain = load_domain(os.path.join(ROOT, "domains/doors/domain.pddl"))
    problem = load_problem(os.path.join(ROOT, "domains/doors/sim1.pddl"), domain)
    with open(os.path.join(ROOT, "test/unit/data/plans/doors_sim1_popf.plan")) as f:
        steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
    plan = CompletePlan()
    for i, s in enumerate(steps):
        params = [KeyValue(p, a) for (p, _), a in zip(domain.actions[s.name].parameters, s.args)]
        plan.plan.append(ActionDispatch(action_id=i, plan_id=7, name=s.name, parameters=params,
                                        duration=s.duration, dispatch_time=s.start))
    return plan


class DispatchPipeline(unittest.TestCase):
    def test_sim1_plan_reaches_goal_in_seed_order(self):
        dispatched = []
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch,
                         lambda m: dispatched.append((rospy.get_time(), m.action_id)))
        pub = rospy.Publisher("/rosplan_parsing_interface/complete_plan", CompletePlan,
                              queue_size=1, latch=True)
        rospy.wait_for_service("/rosplan_plan_dispatcher/dispatch_plan", 20)
        pub.publish(sim1_plan())
        rospy.sleep(1.0)
        result = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", DispatchService)()
        self.assertTrue(result.success)
        self.assertTrue(result.goal_achieved)
        order = [a for _, a in dispatched]
        self.assertEqual(sorted(order), list(range(7)))
        self.assertEqual(order, list(range(7)))    # in-order walk
        t = dict((a, time) for time, a in dispatched)
        scale = 0.05
        self.assertLess(t[1] - t[0], 2 * scale)          # 1 and 2 at once
        self.assertLess(t[3] - t[2], 2 * scale)          # 3 and 4 together
        self.assertGreater(t[2] - t[0], 9 * scale)       # ... after 1 completed
        self.assertGreater(t[5] - t[4], 9 * scale)       # 6 only after 5 completed
        props = rospy.ServiceProxy("/rosplan_knowledge_base/state/propositions", GetAttributeService)
        facts = {(k.attribute_name,) + tuple(v.value for v in k.values)
                 for k in props("").attributes}
        self.assertIn(("robot_at", "robot2", "wp10"), facts)
        self.assertIn(("close", "b"), facts)


if __name__ == "__main__":
    rospy.init_node("test_dispatch_pipeline")
    rostest.rosrun("rosplan_multirobot", "dispatch_pipeline", DispatchPipeline, sys.argv)
