#!/usr/bin/env python3
"""A scenario end to end: run the mission and check the goal, that every action of the final plan
succeeded, and that no two robots touched (robot-wall grazing is counted separately: ~max_contacts
bounds all contacts). Params: ~min_actions, ~max_contacts (-1 = only robot-robot must be zero)."""
import threading
import unittest

import rospy
import rostest

from rosplan_multirobot.msg import ActionDispatch, ActionFeedback, ContactEvent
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
        limit = rospy.get_param("~max_contacts", -1)
        if limit >= 0:
            self.assertLessEqual(len(self.contacts), limit, self.contacts)


if __name__ == "__main__":
    rospy.init_node("test_scenario_run")
    rostest.rosrun("rosplan_multirobot", "scenario_run", ScenarioRun)
