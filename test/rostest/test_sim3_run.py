#!/usr/bin/env python3
"""Seed simulation 3 end to end (staggered requests by sim3_requests, no task planner): all five
robots reach their goal cells (feedback and ground truth), each later request is planned from
the base time of nav_multirobot's reservation table at that moment, and the simulator's contact
summary shows no robot-robot contact. Last, a goto that is cancelled half-way (cancel_action)
fails, the robot stops, and nav_multirobot holds only its parking on the cell it stopped in."""
import json
import threading
import time
import unittest

import rospy
import yaml
from diagnostic_msgs.msg import KeyValue
from nav_msgs.msg import Odometry
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from std_srvs.srv import Trigger

import rostest
from rosplan_multirobot.msg import RobotPath
from rosplan_multirobot.scenario.path_requests import parse_requests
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
        cls.reservations = reservations
        cls.feedback = []
        cls.pub = rospy.Publisher("/kcl_rosplan/action_dispatch", ActionDispatch, queue_size=5)
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback,
                         lambda m: cls.feedback.append(m))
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
        def cells():
            return {r.robot: self.world.cell_of(*self.truth[r.robot]) if r.robot in self.truth
                    else None for r in self.requests}
        goals = {r.robot: tuple(self.world.waypoints[r.goal]) for r in self.requests}
        # ground truth arrives on its own connection: allow it a few wall seconds to catch up
        # with the feedback on a loaded machine
        end = time.time() + 5.0
        while cells() != goals and time.time() < end:
            time.sleep(0.1)
        self.assertEqual(cells(), goals)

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

    def test_zz_a_cancelled_goto_stops_and_keeps_only_its_parking(self):
        plan = 2     # the requests are plan 1, all ended
        first = self.requests[0]
        params = [KeyValue(k, v) for k, v in
                  (("v", first.robot), ("from", first.goal), ("to", first.start))]
        self.pub.publish(ActionDispatch(action_id=0, plan_id=plan, name="goto_waypoint",
                                        parameters=params, duration=10.0))
        self.assertTrue(self.wait_for_status(plan, ActionFeedback.ACTION_ENABLED, 10.0))
        start = self.truth[first.robot]
        rospy.sleep(6.0)     # sim seconds: on its way
        self.pub.publish(ActionDispatch(action_id=0, plan_id=plan, name="cancel_action",
                                        parameters=params))
        failed = self.wait_for_status(plan, ActionFeedback.ACTION_FAILED, 10.0)
        self.assertIsNotNone(failed)
        self.assertIn("cancelled", {kv.key: kv.value for kv in failed.information}["reason"])
        rospy.sleep(1.0)     # it decelerates from 0.5 m/s at 1 m/s^2
        stopped = self.truth[first.robot]
        self.assertNotEqual(self.world.cell_of(*stopped), self.world.cell_of(*start),
                            "the robot should have left its cell before the cancel")
        rospy.sleep(2.0)
        now = self.truth[first.robot]
        self.assertLess(abs(now[0] - stopped[0]) + abs(now[1] - stopped[1]), 0.01)
        res = self.reservations()
        mine = [(x, y) for i, x, y in zip(res.robot_index, res.x, res.y, strict=True)
                if res.robots[i] == first.robot]
        # its parking: the cell it stands in, and the cells beside it that its disc reaches into
        # when it stopped between two (nav's rule); nothing of the path it gave up
        own = self.world.cell_of(*now)
        self.assertEqual(mine[0], own, mine)
        radius = 0.18        # the grid navigator's robot radius (the simulated TurtleBot's)
        self.assertLessEqual(set(mine[1:]), self.cells_reached(now, own, radius), (mine, now))

    def cells_reached(self, pose, own, radius):
        """The cells beside `own` that a disc of `radius` at `pose` reaches into."""
        res, (ox, oy) = self.world.resolution, self.world.origin[:2]
        reached = set()
        for cx in range(own[0] - 1, own[0] + 2):
            for cy in range(own[1] - 1, own[1] + 2):
                x0, y0 = ox + cx * res, oy + cy * res
                dx = max(x0 - pose[0], 0.0, pose[0] - (x0 + res))
                dy = max(y0 - pose[1], 0.0, pose[1] - (y0 + res))
                if (cx, cy) != own and (dx * dx + dy * dy) ** 0.5 < radius:
                    reached.add((cx, cy))
        return reached

    def wait_for_status(self, plan, status, wall_seconds):
        end = time.time() + wall_seconds
        while time.time() < end:
            hits = [f for f in self.feedback if f.plan_id == plan and f.status == status]
            if hits:
                return hits[0]
            time.sleep(0.05)
        return None


if __name__ == "__main__":
    rospy.init_node("test_sim3_run")
    rostest.rosrun("rosplan_multirobot", "sim3_run", Sim3Run)
