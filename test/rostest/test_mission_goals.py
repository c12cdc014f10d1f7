#!/usr/bin/env python3
"""Goal orders added to a running 8-robot mission three times (issue 30): each round arrives while
the robots of the previous one drive, is planned from the state their plan leaves and spliced into
it; every order is achieved, an idle robot starts its first action without waiting for the
others, a busy robot's next action goes as soon as its running one succeeded, no action is lost
or dispatched twice, no two robots touch.

Params: ~rounds (a YAML list of rounds, each a list of orders, each a list of PDDL atoms),
~timeout (wall s for all orders), ~max_gap (s of ROS time between a robot's success and its next
dispatch when that next action's order was already handed to the dispatcher), ~max_start (s of ROS time from an order to
the first dispatch of an idle robot it names)."""
import threading
import time
import unittest

import actionlib
import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from rosplan_knowledge_msgs.msg import KnowledgeItem
from rosplan_knowledge_msgs.srv import KnowledgeUpdateService, KnowledgeUpdateServiceRequest

import rostest
from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.msg import AddGoalsAction, AddGoalsGoal, ContactEvent, MissionStatus
from rosplan_multirobot.srv import AddGoals


class MissionGoals(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.dispatches, cls.feedback, cls.contacts, cls.status = [], [], [], []
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, cls.on(cls.dispatches))
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, cls.on(cls.feedback))
        rospy.Subscriber("/contacts", ContactEvent, cls.on(cls.contacts))
        rospy.Subscriber("/rosplan_mission/status", MissionStatus, cls.on(cls.status))
        rospy.wait_for_service("/rosplan_mission/add_goals", timeout=60)
        for s in rospy.get_param("~wait_for", "").split():
            rospy.wait_for_service(s, timeout=60)
        rospy.sleep(1.0)
        add = rospy.ServiceProxy("/rosplan_mission/add_goals", AddGoals)
        cls.rounds = rospy.get_param("~rounds")
        cls.added = []        # (ROS time, order id, facts)
        cls.refusal = add(["(robot_at robot1 nowhere)"], 0, 0.0)
        cls.impossible = rospy.get_param("~impossible_order", [])
        end = time.monotonic() + float(rospy.get_param("~timeout", 240.0))
        for n, orders in enumerate(cls.rounds):
            if n:   # the next round comes once the robots of the previous one drive
                enabled_before = cls.count_enabled()
                while cls.count_enabled() == enabled_before and time.monotonic() < end:
                    rospy.sleep(0.1)
            for facts in orders:
                r = add(facts, 0, 0.0)
                assert r.accepted, r.detail
                cls.added.append((rospy.get_time(), r.id, facts))
            if n == 1 and cls.impossible:    # beside round 2: planned with it, fails alone
                r = add(cls.impossible, 5, 0.0)
                assert r.accepted, r.detail
                cls.impossible_id = r.id
                cls.added.append((rospy.get_time(), r.id, cls.impossible))
            rospy.loginfo("test_mission_goals: round %d added: %s", n + 1, orders)
        # a goal added to the knowledge base by its own service becomes an order too
        update = rospy.ServiceProxy("/rosplan_knowledge_base/update", KnowledgeUpdateService)
        kb_goal = rospy.get_param("~kb_goal").split()
        assert update(KnowledgeUpdateServiceRequest.ADD_GOAL, KnowledgeItem(
            knowledge_type=KnowledgeItem.FACT, attribute_name=kb_goal[0],
            values=[KeyValue("v", kb_goal[1]), KeyValue("wp", kb_goal[2])])).success
        cls.kb_goal = "(%s)" % " ".join(kb_goal)
        kb_goal_at = rospy.get_time()
        # one more order through the actionlib action, while the others run: its result comes
        # when it is achieved
        client = actionlib.SimpleActionClient("/rosplan_mission/add_goals", AddGoalsAction)
        assert client.wait_for_server(rospy.Duration(10.0)), "no add_goals action server"
        sent_at = rospy.get_time()
        client.send_goal(AddGoalsGoal(goals=list(rospy.get_param("~action_order")), priority=1))
        cls.action_result = None
        while time.monotonic() < end and not (cls.all_closed(extra=2) and client.get_result()):
            rospy.sleep(0.5)
        cls.action_result = client.get_result()
        kb_order = [g.id for g in cls.last_goals() if list(g.goals) == [cls.kb_goal]]
        cls.added.append((kb_goal_at, kb_order[0] if kb_order else -2, [cls.kb_goal]))
        cls.added.append((sent_at, cls.action_result.id if cls.action_result else -1, list(rospy.get_param("~action_order"))))
        rospy.sleep(1.0)

    @classmethod
    def on(cls, store):
        def cb(msg):
            with cls.lock:
                store.append((rospy.get_time(), msg))
        return cb

    @classmethod
    def count_enabled(cls):
        with cls.lock:
            return sum(1 for _, f in cls.feedback if fb.status_code(f.status) == fb.ENABLED)

    @classmethod
    def last_goals(cls):
        with cls.lock:
            return list(cls.status[-1][1].goals) if cls.status else []

    @classmethod
    def all_closed(cls, extra=0):
        goals = cls.last_goals()
        return len(goals) == len(cls.added) + extra and all(g.state in ("achieved", "failed") for g in goals)

    def robot_actions(self):
        """robot -> [(dispatch time, (plan, action), success time or None)] in dispatch order."""
        done = {}
        with self.lock:
            for t, f in self.feedback:
                if fb.status_code(f.status) == fb.SUCCEEDED:
                    done.setdefault((f.plan_id, f.action_id), t)
            out = {}
            for t, d in self.dispatches:
                if d.name == "cancel_action":
                    continue
                params = {kv.key: kv.value for kv in d.parameters}
                out.setdefault(params.get("v"), []).append(
                    (t, (d.plan_id, d.action_id), done.get((d.plan_id, d.action_id)), params.get("to")))
        return out

    def spliced_at(self, fact):
        """ROS time the order holding `fact` first showed as running (its plan handed out)."""
        with self.lock:
            for t, msg in self.status:
                for g in msg.goals:
                    if fact in g.goals and g.state in ("running", "achieved"):
                        return t
        return None

    def test_an_order_through_the_action_gets_its_result(self):
        self.assertIsNotNone(self.action_result, "no result from the add_goals action")
        self.assertTrue(self.action_result.achieved, self.action_result)
        self.assertEqual(self.action_result.state, "achieved")

    def test_a_goal_added_to_the_knowledge_base_became_an_order(self):
        orders = [g for g in self.last_goals() if list(g.goals) == [self.kb_goal]]
        self.assertEqual(len(orders), 1, self.last_goals())
        self.assertEqual(orders[0].state, "achieved", orders[0])

    def test_a_bad_order_is_refused_with_the_reason(self):
        self.assertFalse(self.refusal.accepted)
        self.assertIn("unknown object 'nowhere'", self.refusal.detail)

    def test_every_order_is_achieved_but_the_impossible_one_which_fails_alone(self):
        goals = {g.id: g for g in self.last_goals()}
        self.assertEqual(sorted(goals), sorted(i for _, i, _ in self.added))
        if self.impossible:
            bad = goals.pop(self.impossible_id)
            self.assertEqual(bad.state, "failed", bad)
            self.assertIn("no plan for it", bad.reason)
        for g in goals.values():
            self.assertEqual(g.state, "achieved", "order %d %s: %s (%s)" % (g.id, g.goals, g.state, g.reason))

    def test_later_rounds_are_spliced_into_the_running_plan(self):
        with self.lock:
            plans = {d.plan_id for _, d in self.dispatches if d.name != "cancel_action"}
        self.assertEqual(len(plans), 1, "the rounds ran as plans %s, not one spliced plan" % sorted(plans))

    def test_no_action_lost_or_run_twice(self):
        with self.lock:
            sent = [(d.plan_id, d.action_id) for _, d in self.dispatches if d.name != "cancel_action"]
            cancelled = [d for _, d in self.dispatches if d.name == "cancel_action"]
            succeeded = [(f.plan_id, f.action_id) for _, f in self.feedback if fb.status_code(f.status) == fb.SUCCEEDED]
        self.assertEqual(len(sent), len(set(sent)), "an action was dispatched twice: %s" % sent)
        self.assertEqual(sorted(set(sent)), sorted(set(succeeded)), "dispatched %s, succeeded %s" % (sent, succeeded))
        self.assertEqual(cancelled, [])
        self.assertGreaterEqual(len(sent), sum(len(r) for r in self.rounds))

    def test_no_robot_waits_while_it_has_work(self):
        max_gap = float(rospy.get_param("~max_gap", 3.0))
        for robot, actions in self.robot_actions().items():
            for (_, _, success, _), (dispatched, which, _, to) in zip(actions, actions[1:], strict=False):
                # the next action's order was in the dispatcher (spliced) before this success:
                # the robot had work; planning it is not waiting for the dispatcher
                handed_out = self.spliced_at("(robot_at %s %s)" % (robot, to))
                planned_before = handed_out is not None and success is not None and handed_out <= success
                if planned_before:
                    self.assertLessEqual(dispatched - success, max_gap,
                                         "%s waited %.1f s before action %s" % (robot, dispatched - success, which))

    def test_idle_robots_start_at_once(self):
        max_start = float(rospy.get_param("~max_start", 40.0))
        actions = self.robot_actions()
        failed = {g.id for g in self.last_goals() if g.state == "failed"}
        for added, order_id, facts in self.added:
            if order_id in failed:
                continue
            for f in facts:
                robot = f.strip("()").split()[1]
                first = [t for t, _, _, _ in actions.get(robot, []) if t >= added - 1e-6]
                earlier = [s for t, _, s, _ in actions.get(robot, []) if t < added]
                if earlier and (None in earlier or max(earlier) > added):
                    continue       # busy when the order came: test_no_robot_waits_while_it_has_work
                self.assertTrue(first, "order %d: %s never started" % (order_id, robot))
                self.assertLessEqual(first[0] - added, max_start,
                                     "order %d: idle %s started %.1f s after it" % (order_id, robot, first[0] - added))

    def test_no_robot_contact(self):
        with self.lock:
            touching = [c for _, c in self.contacts if c.body_b != "wall" and c.body_a != "wall"]
        self.assertEqual(touching, [])


if __name__ == "__main__":
    rospy.init_node("test_mission_goals")
    rostest.rosrun("rosplan_multirobot", "test_mission_goals", MissionGoals)
