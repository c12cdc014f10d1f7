"""Node bullet_sim: runs the Bullet simulator core (rosplan_multirobot.sim) at a paced real-time
factor and translates its state to ROS.

Per robot <name>: subscribes <name>/cmd_vel; publishes <name>/odom (frame <prefix>/odom, child
<prefix>/base_footprint), <name>/ground_truth (frame map) and tf <prefix>/odom -> base_footprint;
tf_static map -> <prefix>/odom at the start pose. Global: /clock, /set_door (also ~set_door),
/door_states (latched "a=closed,b=open"), /contacts (one ContactEvent per contact start),
/min_robot_distance (gap between the two closest robots, m, at ~distance_rate),
~contact_summary (latched JSON) and ~get_contact_summary (std_srvs/Trigger, JSON in message).
Closing a door onto a robot is refused (success=false, "robot2 is in door b").
"""
from __future__ import annotations

import math
import threading
import time

import rospy
import tf2_ros
from geometry_msgs.msg import Point, Quaternion, TransformStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger, TriggerResponse

from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.sim import DriveLimits, SimConfig, Simulator, SpawnError, parse_robots
from rosplan_multirobot.srv import SetDoor, SetDoorResponse
from rosplan_multirobot.world import WorldError, load_world


def _quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


class BulletSimNode:
    def __init__(self):
        world_path = rospy.get_param("~world")
        self.world = load_world(world_path)
        defaults = DriveLimits()
        limits = DriveLimits(
            float(rospy.get_param("~max_linear_speed", defaults.max_linear_speed)),
            float(rospy.get_param("~max_angular_speed", defaults.max_angular_speed)),
            float(rospy.get_param("~max_linear_accel", defaults.max_linear_accel)),
            float(rospy.get_param("~max_angular_accel", defaults.max_angular_accel)))
        config = SimConfig(
            physics_step=float(rospy.get_param("~physics_step", 0.01)), limits=limits,
            odom_noise=float(rospy.get_param("~odom_noise", 0.0)),
            odom_drift=float(rospy.get_param("~odom_drift", 0.0)),
            seed=int(rospy.get_param("~seed", 0)),
            command_timeout=float(rospy.get_param("~cmd_vel_timeout", 0.0)))
        specs = parse_robots(self.world, rospy.get_param("~robots", []), config.robot_radius)
        self.real_time_factor = float(rospy.get_param("~real_time_factor", 1.0))
        publish_rate = float(rospy.get_param("~publish_rate", 50.0))
        distance_rate = float(rospy.get_param("~distance_rate", 5.0))
        prefix_format = rospy.get_param("~tf_prefix_format", "{name}")
        self.map_frame = rospy.get_param("~map_frame", "map")
        if self.real_time_factor < 0 or publish_rate <= 0 or distance_rate <= 0:
            raise ValueError("~real_time_factor must be >= 0 and the rates > 0")

        self.sim = Simulator(self.world, specs, config, gui=bool(rospy.get_param("~gui", False)))
        self.lock = threading.Lock()
        dt = config.physics_step
        self.steps_per_publish = max(1, int(round(1.0 / (publish_rate * dt))))
        self.steps_per_distance = max(1, int(round(1.0 / (distance_rate * dt))))
        self.prefixes = {s.name: prefix_format.format(name=s.name) for s in specs}

        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.odom_pubs = {n: rospy.Publisher("/%s/odom" % n, Odometry, queue_size=10)
                          for n in self.sim.names}
        self.truth_pubs = {n: rospy.Publisher("/%s/ground_truth" % n, Odometry, queue_size=10)
                           for n in self.sim.names}
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.door_pub = rospy.Publisher("/door_states", String, queue_size=1, latch=True)
        self.contact_pub = rospy.Publisher("/contacts", ContactEvent, queue_size=100)
        self.distance_pub = rospy.Publisher("/min_robot_distance", Float64, queue_size=10)
        self.summary_pub = rospy.Publisher("~contact_summary", String, queue_size=1, latch=True)
        self._last_summary = None
        self._publish_static_tf(specs)
        self._publish_doors()
        self._publish_summary()
        self.subs = [rospy.Subscriber("/%s/cmd_vel" % n, Twist, self._on_cmd_vel, callback_args=n,
                                      queue_size=1) for n in self.sim.names]
        self.door_services = [rospy.Service(name, SetDoor, self._on_set_door)
                              for name in ("/set_door", "~set_door")]
        self.summary_service = rospy.Service("~get_contact_summary", Trigger,
                                             lambda _: TriggerResponse(True, self._summary_json()))
        rospy.on_shutdown(self._on_shutdown)
        rospy.loginfo("bullet_sim: world '%s' (%s), %d robots [%s], step %g s, real-time factor %s",
                      self.world.name, world_path, len(specs), ", ".join(self.sim.names), dt,
                      self.real_time_factor or "as fast as possible")

    # ---- callbacks ----------------------------------------------------------------------
    def _on_cmd_vel(self, msg: Twist, name: str):
        with self.lock:
            self.sim.set_command(name, msg.linear.x, msg.angular.z)

    def _on_set_door(self, req):
        with self.lock:
            ok, message = self.sim.set_door(req.door, bool(req.open))
        (rospy.loginfo if ok else rospy.logwarn)("set_door %s %s: %s", req.door,
                                                 "open" if req.open else "close", message)
        if ok:
            self._publish_doors()
        return SetDoorResponse(ok, message)

    def _on_shutdown(self):
        self._publish_summary()
        rospy.loginfo("bullet_sim at t=%.2f s: %s | %s", self.sim.time,
                      self.sim.contacts.summary_line(), self._summary_json())

    # ---- publishing ---------------------------------------------------------------------
    def _summary_json(self) -> str:
        with self.lock:
            return self.sim.contacts.summary_json()

    def _publish_summary(self):
        text = self._summary_json()
        if text != self._last_summary:
            self.summary_pub.publish(String(text))
            self._last_summary = text

    def _publish_doors(self):
        with self.lock:
            text = self.sim.door_states_text()
        self.door_pub.publish(String(text))

    def _publish_static_tf(self, specs):
        transforms = []
        for spec in specs:
            t = TransformStamped()
            t.header.stamp = rospy.Time(0)
            t.header.frame_id = self.map_frame
            t.child_frame_id = self.prefixes[spec.name] + "/odom"
            t.transform.translation.x, t.transform.translation.y = spec.x, spec.y
            t.transform.rotation = _quaternion(spec.yaw)
            transforms.append(t)
        if transforms:
            self.static_tf.sendTransform(transforms)

    def _publish_state(self):
        sim = self.sim
        stamp = rospy.Time.from_sec(sim.time)
        self.clock_pub.publish(Clock(clock=stamp))
        transforms = []
        for name in sim.names:
            prefix = self.prefixes[name]
            odom = sim.odom(name)
            msg = Odometry()
            msg.header.stamp = stamp
            msg.header.frame_id = prefix + "/odom"
            msg.child_frame_id = prefix + "/base_footprint"
            msg.pose.pose.position.x, msg.pose.pose.position.y = odom.x, odom.y
            msg.pose.pose.orientation = _quaternion(odom.yaw)
            msg.twist.twist.linear.x, msg.twist.twist.angular.z = odom.v, odom.w
            self.odom_pubs[name].publish(msg)
            t = TransformStamped()
            t.header = msg.header
            t.child_frame_id = msg.child_frame_id
            t.transform.translation.x, t.transform.translation.y = odom.x, odom.y
            t.transform.rotation = msg.pose.pose.orientation
            transforms.append(t)
            x, y, yaw = sim.pose(name)
            v, w = sim.velocity(name)
            truth = Odometry()
            truth.header.stamp = stamp
            truth.header.frame_id = self.map_frame
            truth.child_frame_id = msg.child_frame_id
            truth.pose.pose.position.x, truth.pose.pose.position.y = x, y
            truth.pose.pose.orientation = _quaternion(yaw)
            truth.twist.twist.linear.x, truth.twist.twist.angular.z = v, w
            self.truth_pubs[name].publish(truth)
        if transforms:
            self.tf.sendTransform(transforms)

    def _publish_contacts(self):
        for c in self.sim.contacts.drain():
            rospy.logwarn("contact at t=%.2f s: %s - %s, penetration %.4f m", c.stamp, c.body_a,
                          c.body_b, c.penetration)
            self.contact_pub.publish(ContactEvent(rospy.Time.from_sec(c.stamp), c.body_a,
                                                  c.body_b, Point(*c.position), c.penetration))

    # ---- main loop ----------------------------------------------------------------------
    def spin(self):
        sim, rtf = self.sim, self.real_time_factor
        wall_start, sim_start = time.monotonic(), sim.time
        behind_warned = False
        with self.lock:
            self._publish_state()
        while not rospy.is_shutdown():
            with self.lock:
                sim.step(self.steps_per_publish)
                self._publish_state()
                self._publish_contacts()
                due_distance = sim.step_count % self.steps_per_distance < self.steps_per_publish
                gap = sim.current_min_robot_gap() if due_distance else None
            if gap is not None:
                self.distance_pub.publish(Float64(gap))
            if due_distance:
                self._publish_summary()
            if rtf > 0:
                lag = time.monotonic() - (wall_start + (sim.time - sim_start) / rtf)
                if lag < 0:
                    time.sleep(-lag)
                elif lag > 1.0:
                    # Cannot keep up: run as fast as possible from here instead of bursting.
                    if not behind_warned:
                        rospy.logwarn("bullet_sim cannot reach real-time factor %g", rtf)
                        behind_warned = True
                    wall_start, sim_start = time.monotonic(), sim.time

    def close(self):
        self.sim.close()


def main():
    rospy.init_node("bullet_sim")
    try:
        node = BulletSimNode()
    except (WorldError, SpawnError, ValueError, KeyError) as e:
        rospy.logfatal("bullet_sim: %s", e)
        raise SystemExit(1)
    try:
        node.spin()
    except rospy.ROSInterruptException:
        pass
    finally:
        node.close()
