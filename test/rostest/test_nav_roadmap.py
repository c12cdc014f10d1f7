#!/usr/bin/env python3
"""The roadmap backend through ROS: simulation 2's eight requests answered with timed poses that
the independent checker finds conflict-free and that drive through the simulator core without a
contact; bad requests are refused and the node keeps serving; sub-goal release, and cancel (the robot then stands where it last reported)."""
import sys
import unittest

import rospy

import rostest
from rosplan_multirobot.msg import SubGoalAchieved
from rosplan_multirobot.nav.roadmap import TimedPose, Trajectory, check_trajectories
from rosplan_multirobot.srv import CancelPath, GetReservations, PlanPath
from rosplan_multirobot.world import load_world

NODE = "/nav_multirobot"   # nav_multirobot with ~backend roadmap (or the node given by ~node)
SAFETY = 0.46
TICK = 0.2
SIM2 = [("robot3", (1, 4), (9, 4)), ("robot4", (1, 7), (9, 2)), ("robot1", (1, 1), (9, 8)),
        ("robot5", (9, 1), (1, 6)), ("robot7", (9, 5), (1, 4)), ("robot6", (9, 3), (1, 8)),
        ("robot2", (1, 3), (9, 6)), ("robot8", (9, 7), (1, 2))]


def trajectory_of(steps):
    """Timed poses on the reservations' time axis: the first step's tick count plus the
    per-pose time from the path's origin."""
    origin = steps[0].step * TICK
    return Trajectory([TimedPose(origin + s.time, s.pose.x, s.pose.y, s.pose.theta) for s in steps])


class NavRoadmapTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_nav_roadmap")
        global NODE
        NODE = rospy.get_param("~node", NODE)
        rospy.wait_for_service(NODE + "/plan_path", timeout=60)
        cls.plan = rospy.ServiceProxy(NODE + "/plan_path", PlanPath)
        cls.cancel = rospy.ServiceProxy(NODE + "/cancel", CancelPath)
        cls.reservations = rospy.ServiceProxy(NODE + "/reservations", GetReservations)
        cls.world = load_world(rospy.get_param(NODE + "/world"))

    def test_1_simulation_2_is_conflict_free_and_contact_free(self):
        trajectories = {}
        for robot, start, goal in SIM2:
            res = self.plan(robot_name=robot, start_x=start[0], start_y=start[1],
                            start_heading=0 if start[0] == 1 else 2, goal_x=goal[0],
                            goal_y=goal[1], earliest_start_step=-1)
            self.assertTrue(res.success, res.message)
            self.assertEqual((res.steps[-1].x, res.steps[-1].y), goal)
            self.assertEqual(res.arrival_step, res.steps[-1].step)
            self.assertEqual(res.steps[0].time, 0.0)
            trajectories[robot] = trajectory_of(res.steps)
        report = check_trajectories(trajectories, SAFETY)
        self.assertEqual(report.conflicts, [])
        self.assertGreaterEqual(report.min_distance, SAFETY - 1e-6)
        from rosplan_multirobot.bench.trajectory_drive import drive_in_simulator
        drive = drive_in_simulator(self.world, trajectories)
        self.assertEqual(drive.contacts, 0, drive)
        held = self.reservations()
        self.assertEqual(sorted(held.robots), sorted(r for r, _, _ in SIM2))

    def test_2_bad_requests_are_refused_and_the_node_keeps_serving(self):
        res = self.plan(robot_name="robot9", start_x=1, start_y=1, start_heading=0, goal_x=2,
                        goal_y=2, earliest_start_step=-1)
        self.assertFalse(res.success)
        self.assertIn("unknown robot", res.message)
        res = self.plan(robot_name="robot1", start_x=4, start_y=3, start_heading=0, goal_x=2,
                        goal_y=2, earliest_start_step=-1)
        self.assertFalse(res.success)
        self.assertIn("wall", res.message)
        self.assertTrue(self.reservations().robots)

    def test_3_sub_goal_releases_and_cancel_keeps_the_robot_standing(self):
        held = self.reservations()
        i = held.robots.index("robot3")
        steps = [s for k, s in zip(held.robot_index, held.step, strict=True) if k == i]
        cells = [(x, y) for k, x, y in zip(held.robot_index, held.x, held.y, strict=True) if k == i]
        pub = rospy.Publisher("/sub_goal_achieved", SubGoalAchieved, queue_size=10, latch=True)
        msg = SubGoalAchieved(robot_name="robot3", x=cells[2][0], y=cells[2][1], step=steps[2])
        deadline = rospy.get_time() + 10
        while rospy.get_time() < deadline:
            pub.publish(msg)
            rospy.sleep(0.2)
            held = self.reservations()
            i = held.robots.index("robot3")
            if [s for k, s in zip(held.robot_index, held.step, strict=True) if k == i][0] == steps[2]:
                break
        self.assertEqual([s for k, s in zip(held.robot_index, held.step, strict=True) if k == i][0], steps[2])
        self.assertTrue(self.cancel(robot_name="robot3").success)
        held = self.reservations()
        i = held.robots.index("robot3")
        kept = [(x, y) for k, x, y in zip(held.robot_index, held.x, held.y, strict=True) if k == i]
        self.assertEqual(kept, [cells[2]])           # it stands where it last reported
        self.assertFalse(self.cancel(robot_name="robot9").success)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_nav_roadmap", NavRoadmapTest, sys.argv)
