#!/usr/bin/env python3
"""rostest for launch/bullet_sim.launch (see bullet_sim_launch.test)."""
import unittest

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import String

import rostest
from rosplan_multirobot.srv import SetDoor


class TestBulletSimLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bullet_sim_launch")
        rospy.wait_for_service("/set_door", timeout=30)
        cls.set_door = rospy.ServiceProxy("/set_door", SetDoor)

    def test_both_robots_publish_and_a_door_is_not_closed_onto_a_robot(self):
        for name in ("robot1", "robot2"):
            odom = rospy.wait_for_message("/%s/odom" % name, Odometry, timeout=10)
            self.assertEqual(odom.header.frame_id, "%s/odom" % name)
        self.assertEqual(rospy.wait_for_message("/door_states", String, timeout=10).data,
                         "a=closed,b=closed")
        self.assertTrue(self.set_door("b", True).success)
        # robot2 drives west from wp8 (x = 5.25) into the doorway of b (x 4.5 .. 5.0)
        cmd = rospy.Publisher("/robot2/cmd_vel", Twist, queue_size=1)
        rate = rospy.Rate(10)
        for _ in range(200):
            truth = rospy.wait_for_message("/robot2/ground_truth", Odometry, timeout=10)
            if truth.pose.pose.position.x < 4.8:
                break
            twist = Twist()
            twist.linear.x = 0.2
            cmd.publish(twist)
            rate.sleep()
        cmd.publish(Twist())
        self.assertLess(truth.pose.pose.position.x, 4.8)
        res = self.set_door("b", False)
        self.assertFalse(res.success)
        self.assertEqual(res.message, "robot2 is in door b")
        self.assertEqual(rospy.wait_for_message("/door_states", String, timeout=10).data,
                         "a=closed,b=open")


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_bullet_sim_launch", TestBulletSimLaunch)
