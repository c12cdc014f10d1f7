#!/usr/bin/env python3
"""rostest for bullet_sim (see bullet_sim.test)."""
import json
import math
import threading
import unittest

import rospy
import tf2_ros
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger

import rostest
from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.srv import SetDoor

START = (2.25, 2.75)   # wp1 of worlds/doors.yaml


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class TestBulletSim(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bullet_sim")
        cls.lock = threading.Lock()
        cls.odom, cls.truth, cls.contacts, cls.doors = None, None, [], None
        cls.distance = None
        rospy.Subscriber("/robot1/odom", Odometry, lambda m: cls._set("odom", m))
        rospy.Subscriber("/robot1/ground_truth", Odometry, lambda m: cls._set("truth", m))
        rospy.Subscriber("/contacts", ContactEvent, lambda m: cls.contacts.append(m))
        rospy.Subscriber("/door_states", String, lambda m: cls._set("doors", m.data))
        rospy.Subscriber("/min_robot_distance", Float64, lambda m: cls._set("distance", m.data))
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        rospy.wait_for_message("/clock", Clock, timeout=20)
        cls.cmd = {n: rospy.Publisher("/%s/cmd_vel" % n, Twist, queue_size=1)
                   for n in ("robot1", "robot2", "robot3")}
        rospy.wait_for_service("/set_door", timeout=20)

    @classmethod
    def _set(cls, key, value):
        with cls.lock:
            setattr(cls, key, value)

    def drive(self, name, v, w, seconds):
        """Send cmd_vel at 10 Hz sim time for `seconds` of sim time, then stop."""
        end = rospy.Time.now() + rospy.Duration(seconds)
        rate = rospy.Rate(10)
        while rospy.Time.now() < end and not rospy.is_shutdown():
            self.cmd[name].publish(Twist(linear=_vec(v), angular=_vec(0, 0, w)))
            rate.sleep()
        self.cmd[name].publish(Twist())

    def wait_until(self, predicate, seconds=10.0):
        deadline = rospy.Time.now() + rospy.Duration(seconds)
        while not predicate() and rospy.Time.now() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.05)
        return predicate()

    def test_1_cmd_vel_moves_the_robot_and_odom_and_tf_follow(self):
        self.drive("robot1", 0.2, 0.0, 3.0)
        self.assertTrue(self.wait_until(lambda: self.odom is not None
                                        and abs(self.odom.twist.twist.linear.x) < 1e-6))
        rospy.sleep(0.3)
        odom, truth = self.odom, self.truth
        self.assertEqual(odom.header.frame_id, "robot1/odom")
        self.assertEqual(odom.child_frame_id, "robot1/base_footprint")
        # ~3 s at 0.2 m/s (the 10 Hz command loop and the ramps blur the ends)
        self.assertGreater(odom.pose.pose.position.x, 0.45)
        self.assertLess(odom.pose.pose.position.x, 0.7)
        self.assertAlmostEqual(odom.pose.pose.position.y, 0.0, places=3)
        self.assertEqual(truth.header.frame_id, "map")
        self.assertAlmostEqual(truth.pose.pose.position.x - START[0], odom.pose.pose.position.x,
                               places=3)
        t = self.tf_buffer.lookup_transform("robot1/odom", "robot1/base_footprint",
                                            rospy.Time(0), rospy.Duration(5))
        self.assertAlmostEqual(t.transform.translation.x, odom.pose.pose.position.x, places=3)
        t = self.tf_buffer.lookup_transform("map", "robot1/base_footprint", rospy.Time(0),
                                            rospy.Duration(5))
        self.assertAlmostEqual(t.transform.translation.x, truth.pose.pose.position.x, places=3)
        self.assertAlmostEqual(t.transform.translation.y, START[1], places=3)

    def test_2_turning_changes_the_heading(self):
        self.drive("robot1", 0.0, 1.0, 1.0)
        self.assertTrue(self.wait_until(lambda: abs(self.odom.twist.twist.angular.z) < 1e-6))
        yaw = yaw_of(self.odom.pose.pose.orientation)
        self.assertGreater(yaw, 0.6)
        self.assertLess(yaw, 1.2)

    def test_3_robots_driven_into_each_other_make_a_contact(self):
        self.assertTrue(self.wait_until(lambda: self.distance is not None))
        self.assertGreater(self.distance, 1.0)      # nobody close yet
        for _ in range(40):
            for name in ("robot2", "robot3"):
                self.cmd[name].publish(Twist(linear=_vec(0.4)))
            rospy.sleep(0.1)
            if self.contacts:
                break
        for name in ("robot2", "robot3"):
            self.cmd[name].publish(Twist())
        self.assertEqual([(c.body_a, c.body_b) for c in self.contacts], [("robot2", "robot3")])
        summary = json.loads(rospy.ServiceProxy("/bullet_sim/get_contact_summary", Trigger)().message)
        self.assertEqual(summary["robot_robot"], 1)
        self.assertLessEqual(summary["min_robot_distance"], 0.001)
        latched = []
        rospy.Subscriber("/bullet_sim/contact_summary", String,
                         lambda m: latched.append(json.loads(m.data)))
        self.assertTrue(self.wait_until(lambda: latched and latched[-1]["robot_robot"] == 1))
        self.assertTrue(self.wait_until(lambda: self.distance < 0.001))

    def test_4_doors(self):
        set_door = rospy.ServiceProxy("/set_door", SetDoor)
        res = set_door("z", True)
        self.assertFalse(res.success)
        self.assertEqual(res.message, "unknown door 'z' (known: a, b)")
        self.assertEqual(self.doors, "a=closed,b=closed")
        res = set_door("b", True)
        self.assertTrue(res.success)
        self.assertTrue(self.wait_until(lambda: self.doors == "a=closed,b=open"))
        self.assertTrue(rospy.ServiceProxy("/bullet_sim/set_door", SetDoor)("b", False).success)
        self.assertTrue(self.wait_until(lambda: self.doors == "a=closed,b=closed"))

    def test_5_a_robot_whose_commands_stop_stops(self):
        """The node's default ~cmd_vel_timeout (0.5 s of sim time): a robot whose controller
        dies brakes to a stop instead of driving on with its last command."""
        for _ in range(3):          # one command (repeated: the first after connecting can be lost)
            self.cmd["robot1"].publish(Twist(linear=_vec(0.3)))
            rospy.sleep(0.05)
        last_command = rospy.Time.now()
        self.assertTrue(self.wait_until(lambda: self.odom.twist.twist.linear.x > 0.2, 2.0))
        self.assertTrue(self.wait_until(lambda: self.odom.twist.twist.linear.x == 0.0, 3.0),
                        "robot1 still drives %.2f m/s" % self.odom.twist.twist.linear.x)
        self.assertLess((rospy.Time.now() - last_command).to_sec(), 1.5)


def _vec(x=0.0, y=0.0, z=0.0):
    from geometry_msgs.msg import Vector3
    return Vector3(x, y, z)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_bullet_sim", TestBulletSim)
