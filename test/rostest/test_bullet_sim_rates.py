#!/usr/bin/env python3
"""rostest for bullet_sim's publication rates and command timeout (see bullet_sim_rates.test)."""
import threading
import time
import unittest

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage

import rostest

ROBOTS = ("robot1", "robot2")
MS = 1_000_000      # ns


def stamp_ns(stamp):
    return stamp.secs * 1_000_000_000 + stamp.nsecs


class TestBulletSimRates(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bullet_sim_rates")
        cls.lock = threading.Lock()
        cls.stamps = {key: [] for key in ("clock", "tf", "robot1/odom", "robot2/odom",
                                          "robot1/ground_truth")}
        cls.tf_children = []
        cls.odom = None
        rospy.Subscriber("/clock", Clock, lambda m: cls._add("clock", m.clock))
        rospy.Subscriber("/tf", TFMessage, cls._on_tf)
        for key in ("robot1/odom", "robot2/odom", "robot1/ground_truth"):
            rospy.Subscriber("/" + key, Odometry, cls._on_odom, callback_args=key)
        rospy.wait_for_message("/clock", Clock, timeout=30)

    @classmethod
    def _add(cls, key, stamp):
        with cls.lock:
            cls.stamps[key].append(stamp_ns(stamp))

    @classmethod
    def _on_tf(cls, msg):
        with cls.lock:
            cls.tf_children.append(tuple(t.child_frame_id for t in msg.transforms))
        cls._add("tf", msg.transforms[0].header.stamp)

    @classmethod
    def _on_odom(cls, msg, key):
        if key == "robot1/odom":
            cls.odom = msg
        cls._add(key, msg.header.stamp)

    def wait_until(self, predicate, seconds):
        deadline = rospy.get_time() + seconds
        while not predicate() and rospy.get_time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.02)
        return predicate()

    def test_1_every_stream_at_its_own_rate_in_sim_time(self):
        start = rospy.get_time()
        self.assertTrue(self.wait_until(lambda: rospy.get_time() - start > 3.0, 30.0))
        with self.lock:
            stamps = {key: list(values) for key, values in self.stamps.items()}
        for key, period_ms in (("clock", 10), ("tf", 100), ("robot1/odom", 50),
                               ("robot2/odom", 50), ("robot1/ground_truth", 200)):
            # the last 2.4 s of sim time: publications on multiples of the period, one period
            # apart; the publisher drops a frame its subscriber has not taken (by design, so a
            # slow subscriber never stalls the physics), so on a loaded machine some miss: the
            # period is the most common gap, and there is never a publication too many
            window = [s for s in stamps[key] if s >= stamps[key][-1] - 2400 * MS]
            expected = 2400 // period_ms + 1
            self.assertLessEqual(len(window), expected, key)
            self.assertGreaterEqual(len(window), expected // 2, key)
            gaps = [b - a for a, b in zip(window, window[1:], strict=False)]
            self.assertTrue(all(g > 0 and g % (period_ms * MS) == 0 for g in gaps), (key, gaps))
            self.assertEqual(sorted(gaps)[len(gaps) // 2], period_ms * MS, key)
            self.assertEqual({s % (period_ms * MS) for s in window}, {0}, key)

    def test_2_all_robots_in_one_tf_message(self):
        with self.lock:
            children = set(self.tf_children)
        self.assertEqual(children, {("robot1/base_footprint", "robot2/base_footprint")})

    def test_3_a_robot_whose_commands_stop_brakes_to_a_stop(self):
        cmd = rospy.Publisher("/robot1/cmd_vel", Twist, queue_size=1)
        self.assertTrue(self.wait_until(lambda: cmd.get_num_connections() > 0, 10.0))
        twist = Twist()
        twist.linear.x = 0.3
        for _ in range(3):          # the first message after connecting can be lost
            cmd.publish(twist)
            rospy.sleep(0.05)
        last_command = rospy.get_time()
        self.assertTrue(self.wait_until(lambda: self.odom.twist.twist.linear.x > 0.2, 2.0))
        # the launch's default ~cmd_vel_timeout (0.5 s), then braking from 0.3 m/s at 1 m/s^2
        self.assertTrue(self.wait_until(lambda: self.odom.twist.twist.linear.x == 0.0, 3.0),
                        "robot1 still drives %.2f m/s %.1f s after its last command" % (
                            self.odom.twist.twist.linear.x, rospy.get_time() - last_command))
        stopped_after = rospy.get_time() - last_command
        self.assertGreater(stopped_after, 0.5)
        self.assertLess(stopped_after, 1.5)
        x = self.odom.pose.pose.position.x
        rospy.sleep(1.0)
        self.assertEqual(self.odom.pose.pose.position.x, x)

    def test_4_sim_time_stands_still_while_a_paused_stage_runs(self):
        """What the mission does around its planner (ros/adapters/sim_pause.py)."""
        from rosplan_multirobot.ros.adapters.sim_pause import SimulationPause
        seen = {}

        def stage():
            seen["start"] = rospy.get_time()
            time.sleep(1.0)             # wall: 5 s of sim time at the launch's real-time factor
            seen["end"] = rospy.get_time()
            return "planned"
        self.assertEqual(SimulationPause("/bullet_sim").around(stage)(), "planned")
        # (the clock of the step under way when the pause came may still arrive)
        self.assertLess(seen["end"] - seen["start"], 0.1)
        after = rospy.get_time()
        time.sleep(0.5)
        self.assertGreater(rospy.get_time(), after + 1.0)      # running again
        # without a simulator the stage just runs
        self.assertEqual(SimulationPause("/no_simulator", wait=0.2).around(stage)(), "planned")
        self.assertGreater(seen["end"], seen["start"])


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_bullet_sim_rates", TestBulletSimRates)
