#!/usr/bin/env python3
"""Dispatch sim1's POPF plan through rosplan_plan_dispatcher (multirobot mode, ~apply_effects) to a
fake robot that only answers feedback: the dispatcher itself must write at-start effects to the KB
on ACTION_ENABLED and at-end effects on ACTION_SUCCEEDED_TO_GOAL_STATE.

The plan is published as a CompletePlan directly (the whole chain through the planner and the
parser is mission_pipeline.test); the KB holds sim1's initial state.
"""
import os
import sys
import threading
import unittest

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, CompletePlan
from rosplan_dispatch_msgs.srv import DispatchService
from rosplan_knowledge_msgs.srv import GetAttributeService

import rostest
from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.planning.readers import read_plan_output
from rosplan_multirobot.planning.steps import to_plan_steps
from rosplan_multirobot.ros.convert.plan_conversion import complete_plan

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCALE = 0.1   # the fake robot's time_scale: a 10 s goto takes 1 s
PROPOSITIONS = "/rosplan_knowledge_base/state/propositions"
SERVICE_DEADLINE = 30.0   # the nodes start in any order; under load a node may take long to serve


def sim1_plan():
    domain = load_domain(os.path.join(ROOT, "domains/doors/domain.pddl"))
    problem = load_problem(os.path.join(ROOT, "domains/doors/sim1.pddl"), domain)
    with open(os.path.join(ROOT, "test/unit/data/plans/doors_sim1_popf.plan")) as f:
        steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
    return complete_plan(domain, steps, plan_id=7)


def kb_facts():
    props = rospy.ServiceProxy(PROPOSITIONS, GetAttributeService)
    return {(k.attribute_name,) + tuple(v.value for v in k.values) for k in props("").attributes}


class DispatchPipeline(unittest.TestCase):
    def test_sim1_plan_reaches_goal_in_seed_order_with_effects_applied_by_the_dispatcher(self):
        dispatched, enabled = [], []
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch,
                         lambda m: dispatched.append((rospy.get_time(), m.action_id)))
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback,
                         lambda m: enabled.append(m.action_id)
                         if m.status == ActionFeedback.ACTION_ENABLED else None)
        pub = rospy.Publisher("/rosplan_parsing_interface/complete_plan", CompletePlan,
                              queue_size=1, latch=True)
        for name in ("/rosplan_plan_dispatcher/dispatch_plan", PROPOSITIONS):
            rospy.wait_for_service(name, SERVICE_DEADLINE)
        before = kb_facts()
        self.assertIn(("robot_at", "robot1", "wp1"), before)
        pub.publish(sim1_plan())
        rospy.sleep(1.0)
        result = {}
        call = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", DispatchService)
        worker = threading.Thread(target=lambda: result.setdefault("r", call()))
        worker.start()
        # Mid-way through actions 1 and 2 (gotos of 10 s = 1 s here): the robots have left their
        # start waypoints (at-start effects, applied on ENABLED) and not arrived (at-end effects).
        deadline = rospy.get_time() + 5.0
        while not {0, 1} <= set(enabled) and rospy.get_time() < deadline:
            rospy.sleep(0.02)
        rospy.sleep(0.3 * 10 * SCALE)
        during = kb_facts()
        worker.join(30)
        self.assertFalse(worker.is_alive(), "dispatch_plan did not return")
        self.assertNotIn(("robot_at", "robot1", "wp1"), during)
        self.assertNotIn(("robot_at", "robot2", "wp0"), during)
        self.assertNotIn(("robot_at", "robot1", "wp3"), during)
        self.assertNotIn(("robot_at", "robot2", "wp5"), during)

        self.assertTrue(result["r"].success)
        self.assertTrue(result["r"].goal_achieved)
        order = [a for _, a in dispatched]
        self.assertEqual(order, list(range(7)))    # in-order walk, each action once
        t = dict((a, time) for time, a in dispatched)
        self.assertLess(t[1] - t[0], 2 * SCALE)          # 1 and 2 at once
        self.assertLess(t[3] - t[2], 2 * SCALE)          # 3 and 4 together
        self.assertGreater(t[2] - t[0], 9 * SCALE)       # ... after 1 completed
        self.assertGreater(t[5] - t[4], 9 * SCALE)       # 6 only after 5 completed
        after = kb_facts()
        self.assertIn(("robot_at", "robot2", "wp10"), after)
        self.assertIn(("robot_at", "robot1", "wp6"), after)
        self.assertIn(("close", "b"), after)
        self.assertNotIn(("open", "b"), after)
        self.assertNotIn(("connected", "wp5", "wp8"), after)
        self.assertIn(("visited", "wp8"), after)


if __name__ == "__main__":
    rospy.init_node("test_dispatch_pipeline")
    rostest.rosrun("rosplan_multirobot", "dispatch_pipeline", DispatchPipeline, sys.argv)
