#!/usr/bin/env python3
"""A scenario end to end: run the mission and check the goal, that every action of the final plan
succeeded, and that no two robots touched (robot-wall grazing is counted separately: ~max_contacts
bounds all contacts), both from the /contacts events and from the simulator's contact summary,
whose minimum gap between robots must stay above ~min_robot_gap (m). Params: ~min_actions,
~max_contacts (-1 = only robot-robot must be zero), ~min_robot_gap (default 0: never touching)."""
import json
import threading
import unittest

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from std_srvs.srv import Trigger

import rostest
from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.srv import RunMission


class ScenarioRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.dispatches, cls.feedback, cls.contacts = [], [], []
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, cls.on(cls.dispatches))
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, cls.on(cls.feedback))
        rospy.Subscriber("/contacts", ContactEvent, cls.on(cls.contacts))
        rospy.wait_for_service("/rosplan_mission/run_mission", timeout=60)
        for s in rospy.get_param("~wait_for", "").split():
            rospy.wait_for_service(s, timeout=60)
        rospy.sleep(1.0)
        cls.result = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
        rospy.sleep(0.5)
        cls.summary = json.loads(rospy.ServiceProxy("/bullet_sim/get_contact_summary",
                                                    Trigger)().message or "{}")
        rospy.loginfo("test_scenario_run: contact summary %s", cls.summary)

    @classmethod
    def on(cls, store):
        def cb(msg):
            with cls.lock:
                store.append(msg)
        return cb

    def test_goal_achieved(self):
        self.assertTrue(self.result.success, self.result.detail)
        self.assertTrue(self.result.goal_achieved)
        self.assertLessEqual(self.result.replans, rospy.get_param("~max_replans", 0))

    def test_every_action_of_the_final_plan_succeeded(self):
        plan = self.dispatches[-1].plan_id
        ids = {m.action_id for m in self.dispatches if m.plan_id == plan}
        done = {f.action_id for f in self.feedback if f.plan_id == plan
                and f.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE}
        self.assertGreaterEqual(len(ids), rospy.get_param("~min_actions", 1))
        self.assertEqual(done, ids)

    def test_no_robot_robot_contact(self):
        robots = [c for c in self.contacts if c.body_b not in ("wall",)
                  and not c.body_b.startswith("door")]
        self.assertEqual(robots, [])
        self.assertEqual(self.summary.get("robot_robot"), 0, self.summary)
        limit = rospy.get_param("~max_contacts", -1)
        if limit >= 0:
            self.assertLessEqual(len(self.contacts), limit, self.contacts)

    def test_robots_never_came_closer_than_the_minimum_gap(self):
        gap = self.summary.get("min_robot_distance")
        self.assertIsNotNone(gap, self.summary)
        self.assertGreater(gap, rospy.get_param("~min_robot_gap", 0.0), self.summary)


if __name__ == "__main__":
    rospy.init_node("test_scenario_run")
    rostest.rosrun("rosplan_multirobot", "scenario_run", ScenarioRun)
