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
import queue
import threading
import time

import rospy
import tf2_ros
from geometry_msgs.msg import Point, Quaternion, TransformStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger, TriggerResponse
from tf2_msgs.msg import TFMessage

from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.sim import DriveLimits, SimConfig, Simulator, SpawnError, parse_robots
from rosplan_multirobot.srv import SetDoor, SetDoorResponse
from rosplan_multirobot.world import WorldError, load_world


def _quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


class BulletSimNode:
    def __init__(self):
        if not rospy.has_param("~world"):
            raise ValueError("~world is required: the path of a world file (worlds/*.yaml)")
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
        # Only the main loop touches the simulator. Callbacks leave their requests here; a lock
        # around the stepping instead would starve them at real_time_factor 0 (Python locks are
        # not fair and the loop re-takes it at once).
        self._commands = {}
        self._commands_lock = threading.Lock()
        self._door_requests = queue.Queue()
        dt = config.physics_step
        self.steps_per_publish = max(1, int(round(1.0 / (publish_rate * dt))))
        self.steps_per_distance = max(1, int(round(1.0 / (distance_rate * dt))))
        self.prefixes = {s.name: prefix_format.format(name=s.name) for s in specs}

        # ~synchronous_publish: rospy's queued publishers hand every message to a writer thread,
        # and that GIL ping-pong costs about a third of the node's speed. Publishing in the loop
        # (queue_size=None) is faster, but then a subscriber that stops reading (a callback that
        # blocks, a stopped process) stalls the simulation, so it is opt-in.
        queue_size = None if bool(rospy.get_param("~synchronous_publish", False)) else 10
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=queue_size)
        self.odom_pubs = {n: rospy.Publisher("/%s/odom" % n, Odometry, queue_size=queue_size)
                          for n in self.sim.names}
        self.truth_pubs = {n: rospy.Publisher("/%s/ground_truth" % n, Odometry,
                                              queue_size=queue_size) for n in self.sim.names}
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=queue_size)
        self._messages = {n: self._make_messages(n) for n in self.sim.names}
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.door_pub = rospy.Publisher("/door_states", String, queue_size=1, latch=True)
        self.contact_pub = rospy.Publisher("/contacts", ContactEvent, queue_size=100)
        self.distance_pub = rospy.Publisher("/min_robot_distance", Float64, queue_size=10)
        self.summary_pub = rospy.Publisher("~contact_summary", String, queue_size=1, latch=True)
        self._last_summary = None
        self._spin_started = None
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
        if not specs:
            rospy.loginfo("bullet_sim: no robots (~robots = %r): publishing the clock only",
                          rospy.get_param("~robots", None))
        rospy.loginfo("bullet_sim: world '%s' (%s), %d robots [%s], step %g s, real-time factor %s",
                      self.world.name, world_path, len(specs), ", ".join(self.sim.names), dt,
                      self.real_time_factor or "as fast as possible")

    # ---- callbacks ----------------------------------------------------------------------
    def _on_cmd_vel(self, msg: Twist, name: str):
        with self._commands_lock:
            self._commands[name] = (msg.linear.x, msg.angular.z)

    def _on_set_door(self, req):
        done, result = threading.Event(), []
        self._door_requests.put((req.door, bool(req.open), done, result))
        if not done.wait(timeout=10.0):
            return SetDoorResponse(False, "simulator did not answer within 10 s")
        return SetDoorResponse(*result)

    def _apply_requests(self):
        with self._commands_lock:
            commands, self._commands = self._commands, {}
        for name, (linear, angular) in commands.items():
            self.sim.set_command(name, linear, angular)
        while True:
            try:
                door, open_, done, result = self._door_requests.get_nowait()
            except queue.Empty:
                break
            ok, message = self.sim.set_door(door, open_)
            (rospy.loginfo if ok else rospy.logwarn)("set_door %s %s: %s", door,
                                                     "open" if open_ else "close", message)
            if ok:
                self._publish_doors()
            result.extend((ok, message))
            done.set()

    def _on_shutdown(self):
        self._publish_summary()
        wall = time.monotonic() - self._spin_started if self._spin_started else 0.0
        rospy.loginfo("bullet_sim ran %.2f s of sim time in %.2f s wall (real-time factor %.1f)",
                      self.sim.time, wall, self.sim.time / wall if wall > 0 else 0.0)
        rospy.loginfo("bullet_sim at t=%.2f s: %s | %s", self.sim.time,
                      self.sim.contacts.summary_line(), self._summary_json())

    # ---- publishing ---------------------------------------------------------------------
    def _summary_json(self) -> str:
        return self.sim.contacts.summary_json()

    def _publish_summary(self):
        text = self._summary_json()
        if text != self._last_summary:
            self.summary_pub.publish(String(text))
            self._last_summary = text

    def _publish_doors(self):
        self.door_pub.publish(String(self.sim.door_states_text()))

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

    def _make_messages(self, name: str):
        """Messages reused every cycle (rospy serialises in publish(), so refilling is safe):
        building fresh nested messages for every robot at 50 Hz x the real-time factor would
        cost more than the physics."""
        prefix = self.prefixes[name]
        odom, truth, tf = Odometry(), Odometry(), TransformStamped()
        odom.header.frame_id = tf.header.frame_id = prefix + "/odom"
        odom.child_frame_id = truth.child_frame_id = tf.child_frame_id = prefix + "/base_footprint"
        truth.header.frame_id = self.map_frame
        return odom, truth, tf

    def _publish_state(self):
        sim = self.sim
        stamp = rospy.Time.from_sec(sim.time)
        self.clock_pub.publish(Clock(clock=stamp))
        send_tf = self.tf_pub.get_num_connections() > 0
        transforms = []
        for name in sim.names:
            odom_msg, truth_msg, tf_msg = self._messages[name]
            odom_pub, truth_pub = self.odom_pubs[name], self.truth_pubs[name]
            if send_tf or odom_pub.get_num_connections():
                odom = sim.odom(name)
                q = _quaternion(odom.yaw)
                odom_msg.header.stamp = tf_msg.header.stamp = stamp
                odom_msg.pose.pose.position.x, odom_msg.pose.pose.position.y = odom.x, odom.y
                odom_msg.pose.pose.orientation = tf_msg.transform.rotation = q
                odom_msg.twist.twist.linear.x, odom_msg.twist.twist.angular.z = odom.v, odom.w
                tf_msg.transform.translation.x, tf_msg.transform.translation.y = odom.x, odom.y
                odom_pub.publish(odom_msg)
                transforms.append(tf_msg)
            if truth_pub.get_num_connections():
                x, y, yaw = sim.pose(name)
                v, w = sim.velocity(name)
                truth_msg.header.stamp = stamp
                truth_msg.pose.pose.position.x, truth_msg.pose.pose.position.y = x, y
                truth_msg.pose.pose.orientation = _quaternion(yaw)
                truth_msg.twist.twist.linear.x, truth_msg.twist.twist.angular.z = v, w
                truth_pub.publish(truth_msg)
        if send_tf and transforms:
            self.tf_pub.publish(TFMessage(transforms))

    def _publish_contacts(self):
        started = self.sim.contacts.drain()
        for c in started:
            rospy.logwarn("contact at t=%.2f s: %s - %s at (%.2f, %.2f), penetration %.4f m",
                          c.stamp, c.body_a, c.body_b, c.position[0], c.position[1],
                          c.penetration)
            self.contact_pub.publish(ContactEvent(rospy.Time.from_sec(c.stamp), c.body_a,
                                                  c.body_b, Point(*c.position), c.penetration))
        if started:
            self._publish_summary()

    # ---- main loop ----------------------------------------------------------------------
    def spin(self):
        sim, rtf = self.sim, self.real_time_factor
        wall_start, sim_start = time.monotonic(), sim.time
        self._spin_started = wall_start
        behind_warned = False
        self._publish_state()
        while not rospy.is_shutdown():
            self._apply_requests()
            sim.step(self.steps_per_publish)
            self._publish_state()
            self._publish_contacts()
            if sim.step_count % self.steps_per_distance < self.steps_per_publish:
                gap = sim.current_min_robot_gap()
                if gap is not None:
                    self.distance_pub.publish(Float64(gap))
                self._publish_summary()
            lag = 0.0 if rtf == 0 else time.monotonic() - (wall_start + (sim.time - sim_start) / rtf)
            # Even flat out, yield: rospy's threads (connections, callbacks) need the GIL.
            time.sleep(max(0.0, -lag))
            if lag > 1.0:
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
        raise SystemExit(1) from e
    try:
        node.spin()
    except rospy.ROSInterruptException:
        pass
    finally:
        node.close()
