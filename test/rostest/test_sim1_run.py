#!/usr/bin/env python3
"""Seed simulation 1 end to end: run the mission, then check the outcome, the dispatch order the
plan's causal links demand, that each action was executed by exactly one node (robot1's nodes
ignore robot2's actions and vice versa), and zero contacts in the simulator."""
import json
import threading
import unittest

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

import rostest
from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.srv import RunMission


class Sim1Run(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.dispatches, cls.feedback, cls.contacts, cls.distance = [], [], [], []
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, cls.on(cls.dispatches))
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, cls.on(cls.feedback))
        rospy.Subscriber("/contacts", ContactEvent, cls.on(cls.contacts))
        rospy.Subscriber("/min_robot_distance", Float64, cls.on(cls.distance))
        for s in ("/rosplan_mission/run_mission", "/nav_multirobot/plan_path"):
            rospy.wait_for_service(s, timeout=60)
        rospy.sleep(1.0)
        cls.result = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
        rospy.sleep(0.5)
        cls.summary = json.loads(rospy.ServiceProxy("/bullet_sim/get_contact_summary",
                                                    Trigger)().message or "{}")

    @classmethod
    def on(cls, store):
        def cb(msg):
            with cls.lock:
                store.append((rospy.get_time(), msg))
        return cb

    def actions(self):
        """action_id -> (name, params, dispatch time, end time) of the last plan."""
        last_plan = self.dispatches[-1][1].plan_id
        out = {}
        for t, m in self.dispatches:
            if m.plan_id == last_plan:
                out[m.action_id] = [m.name, {kv.key: kv.value for kv in m.parameters}, t, None]
        for t, f in self.feedback:
            if f.plan_id == last_plan and f.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE:
                out[f.action_id][3] = t
        return out

    def find(self, acts, name, **params):
        for aid, (n, p, _, _) in acts.items():
            if n == name and all(p.get(k) == v for k, v in params.items()):
                return aid
        self.fail("no %s %s in %s" % (name, params, acts))

    def test_goal_achieved_first_time(self):
        self.assertTrue(self.result.success, self.result.detail)
        self.assertTrue(self.result.goal_achieved)
        self.assertEqual(self.result.replans, 0)

    def test_dispatch_order_follows_the_door(self):
        acts = self.actions()
        opening = self.find(acts, "open_door", d="b")
        through = self.find(acts, "goto_waypoint", v="robot2", to="wp8")
        closing = self.find(acts, "close_door", d="b")
        final = self.find(acts, "goto_waypoint", v="robot2", to="wp10")
        # through the door only once it is open; closing only once robot2 is through (the
        # interference check: close_door deletes connected, which the goto needs over all)
        self.assertLessEqual(acts[opening][3], acts[through][2])
        self.assertLessEqual(acts[through][3], acts[closing][2])
        self.assertLessEqual(acts[through][3], acts[final][2])
        # the two first moves of both robots start together (multirobot dispatch)
        firsts = [a for a in acts.values() if a[0] == "goto_waypoint" and a[2] - self.dispatches[0][0] < 0.5]
        self.assertEqual(sorted(a[1]["v"] for a in firsts), ["robot1", "robot2"])

    def test_each_action_executed_by_exactly_one_node(self):
        last_plan = self.dispatches[-1][1].plan_id
        enabled = {}
        for _, f in self.feedback:
            if f.plan_id == last_plan and f.status == ActionFeedback.ACTION_ENABLED:
                robot = {kv.key: kv.value for kv in f.information}.get("robot")
                enabled.setdefault(f.action_id, []).append(robot)
        acts = self.actions()
        self.assertEqual(set(enabled), set(acts))
        for aid, robots in enabled.items():
            self.assertEqual(robots, [acts[aid][1]["v"]], "action %d" % aid)

    def test_zero_contacts(self):
        self.assertEqual([c for _, c in self.contacts], [])
        self.assertGreater(min(d.data for _, d in self.distance), 0.36)


if __name__ == "__main__":
    rospy.init_node("test_sim1_run")
    rostest.rosrun("rosplan_multirobot", "sim1", Sim1Run)
