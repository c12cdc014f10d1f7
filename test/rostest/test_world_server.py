#!/usr/bin/env python3
import unittest

import rospy
from nav_msgs.msg import OccupancyGrid

import rostest
from rosplan_multirobot.srv import GetWaypoints


class WorldServerTest(unittest.TestCase):
    def setUp(self):
        rospy.wait_for_service("/world_server/get_waypoints", timeout=30)
        self.get = rospy.ServiceProxy("/world_server/get_waypoints", GetWaypoints)

    def test_known_waypoint_has_cell_centre(self):
        res = self.get(names=["wp5"])
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.names, ["wp5"])
        self.assertEqual((res.cell_x[0], res.cell_y[0]), (8, 2))
        self.assertAlmostEqual(res.positions[0].x, 4.25)
        self.assertAlmostEqual(res.positions[0].y, 1.25)

    def test_all_waypoints(self):
        res = self.get(names=[])
        self.assertTrue(res.success)
        self.assertEqual(len(res.names), 11)

    def test_unknown_waypoint_is_refused_and_node_keeps_serving(self):
        res = self.get(names=["wp99"])
        self.assertFalse(res.success)
        self.assertIn("wp99", res.message)
        self.assertTrue(self.get(names=["wp0"]).success)

    def test_latched_map(self):
        grid = rospy.wait_for_message("/world_server/map", OccupancyGrid, timeout=10)
        self.assertEqual((grid.info.width, grid.info.height), (16, 11))
        self.assertEqual(grid.data[0], 100)              # corner wall
        self.assertEqual(grid.data[2 * 16 + 8], 0)       # wp5's cell is free
        self.assertEqual(grid.data[2 * 16 + 9], 100)     # door b is closed


if __name__ == "__main__":
    rospy.init_node("test_world_server")
    rostest.rosrun("rosplan_multirobot", "world_server", WorldServerTest)
