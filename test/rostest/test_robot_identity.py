#!/usr/bin/env python3
"""robot.launch with robot_name:=c1 namespace:=carrier1: the nodes live in /carrier1, serve the
dispatches addressed to c1, and simulated_actions:=auto serves exactly the operators a carrier
can run (move, move_through, pick, drop; not open_door, which needs an opener)."""
import time
import unittest

import rosnode
import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

import rostest


class RobotIdentityTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.feedback = []
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, cls.feedback.append)
        cls.pub = rospy.Publisher("/kcl_rosplan/action_dispatch", ActionDispatch, queue_size=10)
        deadline = time.monotonic() + 30
        while not rospy.has_param("/carrier1/simulated_action_interface/served_actions") \
                or cls.pub.get_num_connections() == 0:
            assert time.monotonic() < deadline, "the simulated interface of carrier1 did not come up"
            time.sleep(0.1)
        time.sleep(0.5)

    def test_nodes_live_in_the_namespace_and_know_the_pddl_name(self):
        nodes = rosnode.get_node_names()
        self.assertIn("/carrier1/simulated_action_interface", nodes)
        self.assertFalse([n for n in nodes if n.startswith("/c1/")])
        self.assertEqual(rospy.get_param("/carrier1/simulated_action_interface/robot_name"), "c1")
        self.assertEqual(rospy.get_param("/carrier1/tf_prefix"), "carrier1")

    def test_actions_come_from_the_domain_by_type(self):
        self.assertEqual(rospy.get_param("/carrier1/simulated_action_interface/served_actions"),
                         "move move_through pick drop")

    def dispatch(self, action_id, name, params):
        self.pub.publish(ActionDispatch(action_id=action_id, plan_id=1, name=name, duration=0.5,
                                        parameters=[KeyValue(k, v) for k, v in params]))

    def wait_feedback(self, action_id, status, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(f.action_id == action_id and f.status == status for f in self.feedback):
                return True
            time.sleep(0.05)
        return False

    def test_dispatches_to_the_pddl_name_are_served_others_not(self):
        self.dispatch(7, "pick", [("p", "p1"), ("agent", "c1"), ("w", "dock")])
        self.assertTrue(self.wait_feedback(7, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE))
        robot = [kv.value for f in self.feedback if f.action_id == 7 for kv in f.information
                 if kv.key == "robot"]
        self.assertEqual(set(robot), {"c1"})
        self.dispatch(8, "pick", [("p", "p1"), ("agent", "c2"), ("w", "dock")])      # another robot
        self.dispatch(9, "open_door", [("d", "d"), ("agent", "c1"), ("w", "hall")])  # not a carrier's
        self.assertFalse(self.wait_feedback(8, ActionFeedback.ACTION_ENABLED, 2.0))
        self.assertFalse(any(f.action_id == 9 for f in self.feedback))


if __name__ == "__main__":
    rospy.init_node("test_robot_identity")
    rostest.rosrun("rosplan_multirobot", "test_robot_identity", RobotIdentityTest)
