#!/usr/bin/env python3
"""nav_multirobot through ROS: the seed's simulations 2 and 3, bad requests, cancel."""
import sys
import unittest

import rospy

import rostest
from rosplan_multirobot.msg import SubGoalAchieved
from rosplan_multirobot.srv import CancelPath, GetReservations, PlanPath

SIM2 = [("robot3", (1, 4), (9, 4)), ("robot4", (1, 7), (9, 2)), ("robot1", (1, 1), (9, 8)),
        ("robot5", (9, 1), (1, 6)), ("robot7", (9, 5), (1, 4)), ("robot6", (9, 3), (1, 8)),
        ("robot2", (1, 3), (9, 6)), ("robot8", (9, 7), (1, 2))]


def conflicts(paths):
    """paths: robot -> list of (x, y, step); robots stay on their last cell afterwards."""
    found = []
    last = max(p[-1][2] for p in paths.values())
    def at(p, t):
        if t < p[0][2]:
            return None
        return p[min(t - p[0][2], len(p) - 1)][:2]
    for t in range(0, last + 1):
        seen = {}
        for r, p in paths.items():
            c = at(p, t)
            if c is not None:
                if c in seen:
                    found.append("vertex %s %s %s %d" % (seen[c], r, c, t))
                seen[c] = r
            if t:
                a = at(p, t - 1)
                for r2, p2 in paths.items():
                    if r2 != r and a is not None and c is not None and a != c \
                            and at(p2, t - 1) == c and at(p2, t) == a:
                        found.append("swap %s %s %d" % (r, r2, t))
    return found


class NavMultirobotTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_nav_multirobot")
        for name in ("plan_path", "reservations", "cancel"):
            rospy.wait_for_service("/nav_multirobot/" + name, timeout=30)
        cls.plan = rospy.ServiceProxy("/nav_multirobot/plan_path", PlanPath)
        cls.reservations = rospy.ServiceProxy("/nav_multirobot/reservations", GetReservations)
        cls.cancel = rospy.ServiceProxy("/nav_multirobot/cancel", CancelPath)
        cls.sub_goal = rospy.Publisher("/sub_goal_achieved", SubGoalAchieved, queue_size=20)
        rospy.sleep(0.5)

    def tearDown(self):
        for r in self.reservations().robots:
            self.cancel(r)

    def request(self, robot, start, goal, step=-1):
        heading = 0 if start[0] < 5 else 2
        return self.plan(robot, start[0], start[1], heading, goal[0], goal[1], step)

    def test_1_simulation2_eight_robots(self):
        paths = {}
        for robot, start, goal in SIM2:
            res = self.request(robot, start, goal, 0)
            self.assertTrue(res.success, res.message)
            self.assertEqual((res.steps[0].x, res.steps[0].y, res.steps[0].step), start + (0,))
            self.assertEqual((res.steps[-1].x, res.steps[-1].y), goal)
            self.assertEqual(res.arrival_step, res.steps[-1].step)
            self.assertAlmostEqual(res.steps[1].time, 2.0)
            paths[robot] = [(s.x, s.y, s.step) for s in res.steps]
        self.assertEqual(conflicts(paths), [])
        self.assertEqual(sorted(self.reservations().robots), sorted(r for r, _, _ in SIM2))

    def wait_base(self, step):
        deadline = rospy.Time.now() + rospy.Duration(10)
        while rospy.Time.now() < deadline and self.reservations().base_time < step:
            rospy.sleep(0.05)
        return self.reservations().base_time

    def advance(self, paths, step):
        for robot, p in paths.items():
            x, y, s = p[min(step - p[0][2], len(p) - 1)]
            self.sub_goal.publish(SubGoalAchieved(robot, x, y, s))

    def test_2_simulation3_staggered_requests(self):
        paths = {}
        for robot, start, goal in [("robot1", (1, 1), (8, 3)), ("robot2", (8, 1), (3, 5))]:
            res = self.request(robot, start, goal)
            self.assertTrue(res.success, res.message)
            paths[robot] = [(s.x, s.y, s.step) for s in res.steps]
        self.advance(paths, 5)
        self.assertEqual(self.wait_base(5), 5)
        res = self.request("robot3", (1, 5), (8, 4))
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.steps[0].step, 5)
        paths["robot3"] = [(s.x, s.y, s.step) for s in res.steps]
        self.advance(paths, 7)
        self.assertEqual(self.wait_base(7), 7)
        for robot, start, goal in [("robot4", (5, 7), (2, 1)), ("robot5", (9, 2), (2, 2))]:
            res = self.request(robot, start, goal)
            self.assertTrue(res.success, res.message)
            self.assertEqual(res.steps[0].step, 7)
            paths[robot] = [(s.x, s.y, s.step) for s in res.steps]
        self.assertEqual(conflicts(paths), [])

    def test_3_bad_requests_get_specific_errors(self):
        self.assertIn("off the", self.plan("r", 40, 1, 0, 2, 2, -1).message)
        self.assertIn("wall", self.plan("r", 0, 0, 0, 2, 2, -1).message)
        self.assertIn("heading", self.plan("r", 1, 1, 7, 2, 2, -1).message)
        ok = self.request("robotA", (1, 1), (1, 2))
        self.assertTrue(ok.success, ok.message)
        taken = self.request("robotB", (1, 2), (5, 5), 500)  # robotA is parked on (1, 2)
        self.assertFalse(taken.success)
        self.assertIn("reserved by robotA", taken.message)
        blocked_goal = self.request("robotB", (3, 4), (1, 2))
        self.assertFalse(blocked_goal.success)
        self.assertIn("parked robot robotA", blocked_goal.message)
        self.assertTrue(self.cancel("robotA").success)
        self.assertFalse(self.cancel("robotA").success)
        again = self.request("robotB", (3, 4), (1, 2))  # still serving, goal free again
        self.assertTrue(again.success, again.message)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "nav_multirobot_service", NavMultirobotTest, sys.argv)
