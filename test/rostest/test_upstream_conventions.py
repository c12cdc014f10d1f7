#!/usr/bin/env python3
"""ROSPlan's own clients against this package, launched from interfaced_planning_system.launch:
the planning services called as std_srvs/Empty exactly as upstream's PlanDispatchTests call them,
a robot behaving as upstream's action interfaces (upstream_robot.py: plan_id 0, positional
effect keys, ENABLED then SUCCEEDED) on the dispatcher's private, relative topics; the parser and
the dispatcher get no domain_path (they read the knowledge base's). The plan completes with the
goal achieved; the DOT graph is on /rosplan_plan_dispatcher/plan_graph. A second round finds the
goal already true: the empty plan, dispatched through the actionlib server dispatch_plan_action,
succeeds at once."""
import os
import threading
import unittest

import actionlib
import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import (
    ActionDispatch,
    ActionFeedback,
    CompletePlan,
    NonBlockingDispatchAction,
    NonBlockingDispatchGoal,
)
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService
from rosplan_knowledge_msgs.msg import KnowledgeItem
from rosplan_knowledge_msgs.srv import KnowledgeUpdateService
from std_msgs.msg import String
from std_srvs.srv import Empty

import rostest

DISPATCH = "/rosplan_plan_dispatcher/action_dispatch"
FEEDBACK = "/rosplan_plan_dispatcher/action_feedback"
PROBLEM = "/rosplan_problem_interface/problem_generation_server"
PLANNING = "/rosplan_planner_interface/planning_server"
PARSING = "/rosplan_parsing_interface/parse_plan"
DISPATCHER = "/rosplan_plan_dispatcher/dispatch_plan"


class UpstreamConventions(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_upstream_conventions")
        cls.lock = threading.Lock()
        cls.dispatches, cls.feedback, cls.graphs = [], [], []
        rospy.Subscriber(DISPATCH, ActionDispatch, cls.keep(cls.dispatches), queue_size=100)
        rospy.Subscriber(FEEDBACK, ActionFeedback, cls.keep(cls.feedback), queue_size=100)
        rospy.Subscriber("/rosplan_plan_dispatcher/plan_graph", String, cls.keep(cls.graphs))
        for name in (PROBLEM, PLANNING, PARSING, DISPATCHER):
            rospy.wait_for_service(name, timeout=60)

    @classmethod
    def keep(cls, store):
        def cb(msg):
            with cls.lock:
                store.append(msg)
        return cb

    def plan_by_hand(self):
        """PlanDispatchTests' sequence: the three Empty services, 0.8 s apart."""
        for name in (PROBLEM, PLANNING, PARSING):
            rospy.ServiceProxy(name, Empty)()
            rospy.sleep(0.8)

    def test_0_parse_plan_before_any_plan_answers_success_and_publishes_nothing(self):
        """Upstream's ParsingInterfaceTests call parse_plan before any planner output: success,
        nothing parsed (upstream: "No new planner output received; nothing to parse")."""
        plans = []
        sub = rospy.Subscriber("/rosplan_parsing_interface/complete_plan", CompletePlan,
                               plans.append)
        rospy.ServiceProxy(PARSING, Empty)()      # raises on an error answer
        rospy.sleep(0.5)
        sub.unregister()
        self.assertEqual(plans, [])

    def test_0b_a_plan_file_parses_before_any_problem_was_published(self):
        """Upstream's parser needs no problem (its ParsingInterfaceTests run without a problem
        interface): with none published yet, the plan is grounded in the knowledge base's
        objects and state."""
        data = os.path.join(os.environ["ROS_HOME"], "upstream_conventions")
        os.makedirs(data, exist_ok=True)
        path = os.path.join(data, "test_0b_plan.pddl")
        with open(path, "w") as f:
            f.write("0.000: (goto_waypoint robot1 wp1 wp2)  [10.000]\n")
        plans = []
        sub = rospy.Subscriber("/rosplan_parsing_interface/complete_plan", CompletePlan, plans.append)
        res = rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan_from_file", ParsingService)(plan_path=path)
        self.assertTrue(res.plan_parsed)
        deadline = rospy.get_time() + 5.0
        while rospy.get_time() < deadline and not any(p.plan for p in plans):
            rospy.sleep(0.1)
        sub.unregister()
        parsed = [p for p in plans if p.plan]
        self.assertTrue(parsed, "no plan published")
        self.assertEqual([(a.name, [kv.value for kv in a.parameters]) for a in parsed[-1].plan],
                         [("goto_waypoint", ["robot1", "wp1", "wp2"])])

    def test_1_upstream_clients_and_robot_run_the_plan_to_the_goal(self):
        self.plan_by_hand()
        res = rospy.ServiceProxy(DISPATCHER, DispatchService)()
        self.assertTrue(res.success)
        self.assertTrue(res.goal_achieved)
        with self.lock:
            ids = sorted({m.action_id for m in self.dispatches if m.name != "cancel_action"})
            statuses = [f.status for f in self.feedback]
            plan_ids = {f.plan_id for f in self.feedback}
        self.assertGreaterEqual(len(ids), 6)
        self.assertEqual(plan_ids, {0})      # every answer as upstream's interfaces send it
        self.assertEqual(statuses.count(ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE), len(ids))
        self.assertNotIn(ActionFeedback.ACTION_FAILED, statuses)
        deadline = rospy.get_time() + 5.0
        while rospy.get_time() < deadline and not self.graphs:
            rospy.sleep(0.1)
        with self.lock:
            dot = self.graphs[-1].data
        self.assertTrue(dot.startswith("digraph plan {"))
        self.assertIn("darkolivegreen", dot)          # the finished actions are coloured

    def test_2_a_goal_already_true_is_the_empty_plan_dispatched_through_actionlib(self):
        with self.lock:
            before = len(self.dispatches)
        self.plan_by_hand()
        plan = rospy.wait_for_message("/rosplan_parsing_interface/complete_plan", CompletePlan,
                                      timeout=10)
        self.assertEqual(plan.plan, [])
        client = actionlib.SimpleActionClient("/rosplan_plan_dispatcher/dispatch_plan_action",
                                              NonBlockingDispatchAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(10)))
        client.send_goal(NonBlockingDispatchGoal())
        self.assertTrue(client.wait_for_result(rospy.Duration(30)))
        result = client.get_result()
        self.assertTrue(result.success and result.goal_achieved)
        with self.lock:
            self.assertEqual(len(self.dispatches), before)

    def test_3_a_cancelled_actionlib_dispatch_ends_preempted(self):
        """As upstream's PlanDispatcher::cancelDispatch: the goal is cancelled at the plan's
        first dispatch, the dispatch stops and the goal ends PREEMPTED (not SUCCEEDED)."""
        goal = KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="robot_at",
                             values=[KeyValue(key="v", value="robot1"),
                                     KeyValue(key="wp", value="wp9")])
        update = rospy.ServiceProxy("/rosplan_knowledge_base/update", KnowledgeUpdateService)
        self.assertTrue(update(KnowledgeUpdateService._request_class.ADD_GOAL, goal).success)
        self.plan_by_hand()
        client = actionlib.SimpleActionClient("/rosplan_plan_dispatcher/dispatch_plan_action",
                                              NonBlockingDispatchAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(10)))
        first = threading.Event()

        def cancel_at_first(msg):
            if msg.name != "cancel_action" and not first.is_set():
                first.set()
                client.cancel_goal()
        sub = rospy.Subscriber(DISPATCH, ActionDispatch, cancel_at_first, queue_size=10)
        try:
            client.send_goal(NonBlockingDispatchGoal())
            self.assertTrue(client.wait_for_result(rospy.Duration(60)))
        finally:
            sub.unregister()
        self.assertTrue(first.is_set())
        self.assertEqual(client.get_state(), actionlib.GoalStatus.PREEMPTED)
        self.assertFalse(client.get_result().goal_achieved)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_upstream_conventions", UpstreamConventions)
