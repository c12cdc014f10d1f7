#!/usr/bin/env python3
"""Seed simulation 3 end to end (staggered requests by sim3_requests, no task planner): all five
robots reach their goal cells (feedback and ground truth), each later request is planned from
the base time of nav_multirobot's reservation table at that moment, and the simulator's contact
summary shows no robot-robot contact."""
import json
import threading
import time
import unittest

import rospy
import rostest
import yaml
from nav_msgs.msg import Odometry
from std_srvs.srv import Trigger

from rosplan_multirobot.dispatch.requests import parse_requests
from rosplan_multirobot.msg import ActionDispatch, ActionFeedback, RobotPath
from rosplan_multirobot.srv import GetReservations
from rosplan_multirobot.world import load_world


class Sim3Run(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.world = load_world(rospy.get_param("~world"))
        cls.requests = parse_requests(yaml.safe_load(rospy.get_param("~requests")),
                                      cls.world.waypoints)
        cls.lock = threading.Lock()
        cls.dispatched = {}       # robot -> base time polled before its dispatch arrived
        cls.paths = {}            # robot -> (first step, base time right after the path)
        cls.outcome = {}          # action id -> status
        cls.truth = {}            # robot -> last ground-truth (x, y)
        cls.base = 0              # latest base time polled
        reservations = rospy.ServiceProxy("/nav_multirobot/reservations", GetReservations)
        rospy.wait_for_service("/nav_multirobot/reservations", timeout=60)

        def poll():
            while not rospy.is_shutdown():
                try:
                    cls.base = reservations().base_time
                except (rospy.ServiceException, rospy.ROSException):
                    pass
                time.sleep(0.02)
        threading.Thread(target=poll, daemon=True).start()

        def on_dispatch(msg):
            robot = {kv.key: kv.value for kv in msg.parameters}.get("v")
            with cls.lock:
                cls.dispatched[robot] = cls.base

        def on_path(msg):
            if not msg.steps:
                return
            try:
                after = reservations().base_time
            except (rospy.ServiceException, rospy.ROSException):
                after = None
            with cls.lock:
                cls.paths.setdefault(msg.robot_name, (msg.steps[0].step, after))

        def on_feedback(msg):
            if msg.status in (ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE,
                              ActionFeedback.ACTION_FAILED):
                with cls.lock:
                    cls.outcome[msg.action_id] = msg.status

        def on_truth(robot):
            def cb(msg):
                cls.truth[robot] = (msg.pose.pose.position.x, msg.pose.pose.position.y)
            return cb
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, on_dispatch)
        rospy.Subscriber("/robot_paths", RobotPath, on_path, queue_size=50)
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, on_feedback)
        for r in cls.requests:
            rospy.Subscriber("/%s/ground_truth" % r.robot, Odometry, on_truth(r.robot),
                             queue_size=1)
        end = time.time() + float(rospy.get_param("~wall_timeout", 150.0))
        while time.time() < end and len(cls.outcome) < len(cls.requests):
            time.sleep(0.2)
        time.sleep(0.5)
        cls.summary = json.loads(rospy.ServiceProxy("/bullet_sim/get_contact_summary",
                                                    Trigger)().message or "{}")
        rospy.loginfo("test_sim3: paths %s, dispatched at base %s, contacts %s", cls.paths,
                      cls.dispatched, cls.summary)

    def test_all_arrive(self):
        self.assertEqual(self.outcome, {i: ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE
                                        for i in range(len(self.requests))})
        for r in self.requests:
            self.assertIn(r.robot, self.truth)
            self.assertEqual(self.world.cell_of(*self.truth[r.robot]),
                             tuple(self.world.waypoints[r.goal]), r.robot)

    def test_later_requests_start_at_the_base_time(self):
        first = min(r.at for r in self.requests)
        for r in self.requests:
            self.assertIn(r.robot, self.paths)
            step, after = self.paths[r.robot]
            if r.at == first:
                self.assertEqual(step, 0, r.robot)
                continue
            # the table's base time only moves forward: the first step lies between the base
            # polled before the request and the base just after the answer, and is not 0 (the
            # robots already driving have released their first steps)
            self.assertLessEqual(self.dispatched[r.robot], step, r.robot)
            self.assertLessEqual(step, after, r.robot)
            self.assertGreater(step, 0, r.robot)

    def test_no_robot_robot_contact(self):
        self.assertEqual(self.summary.get("robot_robot"), 0, self.summary)
        self.assertIsNotNone(self.summary.get("min_robot_distance"), self.summary)
        self.assertGreater(self.summary["min_robot_distance"], 0.0, self.summary)


if __name__ == "__main__":
    rospy.init_node("test_sim3_run")
    rostest.rosrun("rosplan_multirobot", "sim3_run", Sim3Run)
