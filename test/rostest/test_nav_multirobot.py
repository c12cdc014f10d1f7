#!/usr/bin/env python3
"""nav_multirobot through ROS: the seed's simulations 2 and 3, bad requests (bounds, unknown
robots) refused with the state unchanged, park, cancel. Simulation 3 runs on a second node
(/nav_sim3) with its own progress topic, so the two tables do not meet."""
import sys
import unittest

import rospy

import rostest
from rosplan_multirobot.msg import SubGoalAchieved
from rosplan_multirobot.srv import CancelPath, GetReservations, ParkRobot, PlanPath, PlanPathResponse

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


class Nav:
    def __init__(self, node):
        for name in ("plan_path", "reservations", "cancel", "park"):
            rospy.wait_for_service(node + "/" + name, timeout=30)
        self.plan = rospy.ServiceProxy(node + "/plan_path", PlanPath)
        self.reservations = rospy.ServiceProxy(node + "/reservations", GetReservations)
        self.cancel = rospy.ServiceProxy(node + "/cancel", CancelPath)
        self.park = rospy.ServiceProxy(node + "/park", ParkRobot)

    def request(self, robot, start, goal, step=-1):
        heading = 0 if start[0] < 5 else 2
        return self.plan(robot, start[0], start[1], heading, goal[0], goal[1], step)

    def held(self, robot):
        res = self.reservations()
        if robot not in res.robots:
            return []
        i = res.robots.index(robot)
        return [(x, y, s) for k, x, y, s in zip(res.robot_index, res.x, res.y, res.step,
                                                strict=True) if k == i]


class NavMultirobotTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_nav_multirobot")
        cls.nav = Nav("/nav_multirobot")
        cls.sim3 = Nav("/nav_sim3")
        cls.sub_goal = rospy.Publisher("/nav_sim3/progress", SubGoalAchieved, queue_size=20)
        rospy.sleep(0.5)

    def test_1_simulation2_eight_robots(self):
        paths = {}
        for robot, start, goal in SIM2:
            res = self.nav.request(robot, start, goal, 0)
            self.assertTrue(res.success, res.message)
            self.assertEqual(res.outcome, PlanPathResponse.PLANNED)
            self.assertEqual((res.steps[0].x, res.steps[0].y, res.steps[0].step), start + (0,))
            self.assertEqual((res.steps[-1].x, res.steps[-1].y), goal)
            self.assertEqual(res.arrival_step, res.steps[-1].step)
            self.assertAlmostEqual(res.steps[1].time, 2.0)
            paths[robot] = [(s.x, s.y, s.step) for s in res.steps]
        self.assertEqual(conflicts(paths), [])
        self.assertEqual(sorted(self.nav.reservations().robots), sorted(r for r, _, _ in SIM2))

    def wait_base(self, step):
        deadline = rospy.Time.now() + rospy.Duration(10)
        while rospy.Time.now() < deadline and self.sim3.reservations().base_time < step:
            rospy.sleep(0.05)
        return self.sim3.reservations().base_time

    def advance(self, paths, step):
        # nav refuses a report the robot cannot have driven at ~max_speed (1000 m/s on this
        # node) since its path was answered: let a moment pass first
        rospy.sleep(0.2)
        for robot, p in paths.items():
            x, y, s = p[min(step - p[0][2], len(p) - 1)]
            self.sub_goal.publish(SubGoalAchieved(robot, x, y, s))

    def test_2_simulation3_staggered_requests(self):
        paths = {}
        for robot, start, goal in [("robot1", (1, 1), (8, 3)), ("robot2", (8, 1), (3, 5))]:
            res = self.sim3.request(robot, start, goal)
            self.assertTrue(res.success, res.message)
            paths[robot] = [(s.x, s.y, s.step) for s in res.steps]
        self.advance(paths, 5)
        self.assertEqual(self.wait_base(5), 5)
        res = self.sim3.request("robot3", (1, 5), (8, 4))
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.steps[0].step, 5)
        paths["robot3"] = [(s.x, s.y, s.step) for s in res.steps]
        self.advance(paths, 7)
        self.assertEqual(self.wait_base(7), 7)
        for robot, start, goal in [("robot4", (5, 7), (2, 1)), ("robot5", (9, 2), (2, 2))]:
            res = self.sim3.request(robot, start, goal)
            self.assertTrue(res.success, res.message)
            self.assertEqual(res.steps[0].step, 7)
            paths[robot] = [(s.x, s.y, s.step) for s in res.steps]
        self.assertEqual(conflicts(paths), [])

    def test_3_bad_requests_are_refused_and_change_nothing(self):
        before = self.nav.reservations()
        self.assertIn("unknown robot", self.nav.plan("ghost", 5, 7, 0, 4, 7, -1).message)
        self.assertIn("off the", self.nav.plan("robotA", 40, 1, 0, 2, 2, -1).message)
        self.assertIn("wall", self.nav.plan("robotA", 0, 0, 0, 2, 2, -1).message)
        self.assertIn("heading", self.nav.plan("robotA", 5, 7, 7, 4, 7, -1).message)
        # a start step at the end of int32 is refused before anything is reserved
        res = self.nav.plan("robotA", 5, 7, 0, 4, 7, 2147483647)
        self.assertEqual(res.outcome, PlanPathResponse.BAD_REQUEST)
        self.assertIn("earliest_start_step", res.message)
        self.assertFalse(self.nav.park("ghost", 2.25, 3.75, 0.0).success)
        after = self.nav.reservations()          # still serialisable, and unchanged
        self.assertEqual((after.robots, after.x, after.y, after.step),
                         (before.robots, before.x, before.y, before.step))

    def test_4_park_cancel_and_a_standing_robot_on_a_goal(self):
        ok = self.nav.request("robotA", (5, 7), (4, 7))
        self.assertTrue(ok.success, ok.message)
        # robotA stands on (4, 7) once arrived; robotB's goal there is another slot or a yield
        parked = self.nav.park("robotA", 2.25, 3.75, 0.0)      # the centre of (4, 7)
        self.assertTrue(parked.success, parked.message)
        self.assertEqual(self.nav.held("robotA"), [(4, 7, parked.standing.step)])
        taken = self.nav.request("robotB", (4, 7), (5, 7))     # robotA stands on that start
        self.assertEqual(taken.outcome, PlanPathResponse.BLOCKED)
        self.assertEqual(list(taken.blocking), ["robotA"])
        ok = self.nav.request("robotB", (5, 7), (3, 7))
        self.assertTrue(ok.success, ok.message)
        # cancel keeps the robot where it last reported: it stands on its start
        self.assertTrue(self.nav.cancel("robotB").success)
        self.assertEqual([c[:2] for c in self.nav.held("robotB")], [(5, 7)])
        self.assertFalse(self.nav.cancel("ghost").success)

    def test_5_a_busy_waypoint_queues_robots_in_the_order_they_came(self):
        nav = Nav("/nav_queue")
        for robot, (x, y) in [("q1", (1, 4)), ("q2", (1, 1)), ("q3", (2, 1))]:
            parked = nav.park(robot, (x + 0.5) * 0.5, (y + 0.5) * 0.5, 0.0)
            self.assertTrue(parked.success, parked.message)
        first = nav.request("q1", (1, 4), (9, 4))      # wp9_4 has one slot: q1 parks there
        self.assertTrue(first.success, first.message)
        second = nav.request("q2", (1, 1), (9, 4))
        self.assertEqual(second.outcome, PlanPathResponse.QUEUED, second.message)
        self.assertFalse(second.success)
        self.assertEqual(list(second.blocking), ["q1"])
        self.assertIn("place 1", second.message)
        # the path to the waiting place is reserved and ends off the waypoint
        self.assertTrue(second.steps)
        end = (second.steps[-1].x, second.steps[-1].y)
        self.assertNotEqual(end, (9, 4))
        self.assertEqual(nav.held("q2")[-1][:2], end)
        third = nav.request("q3", (2, 1), (9, 4))
        self.assertEqual(third.outcome, PlanPathResponse.QUEUED, third.message)
        self.assertIn("place 2", third.message)
        self.assertIn("promised to q2 first", third.message)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "nav_multirobot_service", NavMultirobotTest, sys.argv)
