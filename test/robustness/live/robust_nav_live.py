#!/usr/bin/env python3
"""nav_multirobot under bad input: each bad PlanPath, cancel, set_door or sub-goal report is
refused with its reason, the reservations stay byte-identical, and the node keeps answering."""
import os
import sys
import unittest

import rospy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from nav_cases import PENDING, NavClient, nav_target  # noqa: E402
from probe import RosoutWatch, run_target  # noqa: E402

import rostest  # noqa: E402


class NavRobustness(unittest.TestCase):
    def test_corpus(self):
        rospy.init_node("robust_nav_live")
        nav = NavClient()
        watch = RosoutWatch()
        rospy.sleep(1.0)
        self.assertEqual(run_target(nav_target(nav), watch, PENDING), [])


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "robust_nav_live", NavRobustness)
