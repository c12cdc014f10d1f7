"""Node bullet_sim: runs the Bullet simulator core (rosplan_multirobot.sim) at a paced real-time
factor and translates its state to ROS. Topics, services and parameters: docs/nodes.md and
docs/simulator.md.

Per robot <name>: subscribes <name>/cmd_vel; publishes <name>/odom (frame <prefix>/odom, child
<prefix>/base_footprint), <name>/ground_truth (frame map) and, for all robots in one TFMessage,
tf <prefix>/odom -> base_footprint; tf_static map -> <prefix>/odom at the start pose. Global:
/clock, /set_door (also ~set_door), /door_states (latched), /contacts (one ContactEvent per
contact start), /min_robot_distance (at ~distance_rate), ~contact_summary (latched JSON) and
~get_contact_summary. ~pause_physics / ~unpause_physics (std_srvs/Empty, as Gazebo's) hold a
pause as a lease of ~pause_lease wall s per caller (sim/pause_lease.py). Stream rates are in Hz
of sim time (sim/schedule.py); the loop itself is sim/stepping.py, the publishing
ros/adapters/sim_publisher.py.
"""
from __future__ import annotations

import math
import time
from typing import Any, List

import rospy
import tf2_ros
from geometry_msgs.msg import Point, Quaternion, TransformStamped, Twist
from std_msgs.msg import Float64, String
from std_srvs.srv import Empty, EmptyResponse, Trigger, TriggerResponse

from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.pddl.errors import clip
from rosplan_multirobot.ros.adapters.log_limit import WarningLimiter
from rosplan_multirobot.ros.adapters.sim_publisher import RobotFrames, StatePublisher
from rosplan_multirobot.sim import (
    Pacer,
    PublishSchedule,
    RobotSpec,
    Simulator,
    SpawnError,
    Stream,
    parse_robots,
)
from rosplan_multirobot.sim.settings import node_settings
from rosplan_multirobot.sim.stepping import Inbox, LoopEvents, PauseGate, SteppingLoop
from rosplan_multirobot.srv import SetDoor, SetDoorResponse
from rosplan_multirobot.world import WorldError, load_world

# sim s between two looks at the command and door queues when no stream is due sooner
COMMAND_PERIOD = 0.02


def _quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


class BulletSimNode(LoopEvents):
    def __init__(self) -> None:
        if not rospy.has_param("~world"):
            raise ValueError("~world is required: the path of a world file (worlds/*.yaml)")
        world_path = rospy.get_param("~world")
        self.world = load_world(world_path)
        settings = node_settings(lambda name, default: rospy.get_param("~" + name, default))
        config = settings.config
        specs = parse_robots(self.world, rospy.get_param("~robots", []), config.robot_radius)
        self.schedule = PublishSchedule(config.physics_step, settings.rates, max_gap=COMMAND_PERIOD)
        for stream, rate in self.schedule.mismatches(settings.rates).items():
            rospy.logwarn("bullet_sim: %s at %g Hz of sim time, not %g: a whole number of "
                          "physics steps of %g s apart", stream.value, rate,
                          settings.rates[stream], config.physics_step)
        prefix_format = rospy.get_param("~tf_prefix_format", "{name}")
        self.map_frame = rospy.get_param("~map_frame", "map")
        for gone in ("synchronous_publish", "publish_thread"):
            if rospy.has_param("~" + gone):
                rospy.logwarn("bullet_sim: ~%s is no longer used: every stream is published by "
                              "the stepping loop, which never waits for a subscriber", gone)

        self.sim = Simulator(self.world, specs, config, gui=bool(rospy.get_param("~gui", False)))
        self.inbox = Inbox()
        self.gate = PauseGate(settings.pause_lease)
        self.prefixes = {s.name: prefix_format.format(name=s.name) for s in specs}
        self.publisher = StatePublisher(
            [RobotFrames(n, self.prefixes[n] + "/odom", self.prefixes[n] + "/base_footprint")
             for n in self.sim.names], self.map_frame, max_delay=settings.max_send_delay)
        # Every rospy log line costs a parameter-server round trip (rosout's topic lookup): a
        # pile-up of robots must not slow the simulation. /contacts carries every contact.
        self.contact_log = WarningLimiter(burst=5, period=10.0)
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.door_pub = rospy.Publisher("/door_states", String, queue_size=1, latch=True)
        self.contact_pub = rospy.Publisher("/contacts", ContactEvent, queue_size=100)
        self.distance_pub = rospy.Publisher("/min_robot_distance", Float64, queue_size=10)
        self.summary_pub = rospy.Publisher("~contact_summary", String, queue_size=1, latch=True)
        self._last_summary = ""
        self._publish_static_tf(specs)
        self.door_pub.publish(String(self.sim.door_states_text()))
        self._publish_summary()
        self.subs = [rospy.Subscriber("/%s/cmd_vel" % n, Twist, self._on_cmd_vel, callback_args=n,
                                      queue_size=1) for n in self.sim.names]
        self.door_services = [rospy.Service(name, SetDoor, self._on_set_door)
                              for name in ("/set_door", "~set_door")]
        self.summary_service = rospy.Service("~get_contact_summary", Trigger,
                                             lambda _: TriggerResponse(True, self._summary_json()))
        self.pause_services = [rospy.Service("~pause_physics", Empty, self._on_pause),
                               rospy.Service("~unpause_physics", Empty, self._on_unpause)]
        self.loop = SteppingLoop(self.sim, self.schedule,
                                 Pacer(settings.real_time_factor, settings.max_catch_up),
                                 self.inbox, self.gate, self)
        rospy.on_shutdown(self._on_shutdown)
        if not specs:
            rospy.loginfo("bullet_sim: no robots (~robots = %r): publishing the clock only",
                          rospy.get_param("~robots", None))
        rates = ", ".join("%s %g Hz" % (s.value, self.schedule.rate(s)) for s in Stream)
        rospy.loginfo("bullet_sim: world '%s' (%s), %d robots [%s], step %g s, real-time factor "
                      "%s; sim-time rates: %s; cmd_vel timeout %g s", self.world.name, world_path,
                      len(specs), ", ".join(self.sim.names), config.physics_step,
                      settings.real_time_factor or "as fast as possible", rates,
                      config.command_timeout)

    # ---- callbacks (rospy's threads) -----------------------------------------------------
    def _on_cmd_vel(self, msg: Twist, name: str) -> None:
        self.inbox.command(name, msg.linear.x, msg.angular.z)

    def _on_set_door(self, req: Any) -> SetDoorResponse:
        return SetDoorResponse(*self.inbox.set_door(req.door, bool(req.open)))

    @staticmethod
    def _caller(req: Any) -> str:
        header = getattr(req, "_connection_header", None) or {}
        return str(header.get("callerid", "?"))

    def _on_pause(self, req: Any) -> EmptyResponse:
        """Take or renew the caller's lease; returns once the loop has stopped stepping (or
        after 1 s wall)."""
        holder = self._caller(req)
        if self.gate.hold(holder):
            rospy.loginfo("bullet_sim: paused at t=%.2f s by %s (a lease of %g s, renewed by "
                          "calling pause_physics again)", self.sim.time, clip(holder, 100),
                          self.gate.leases.lease)
        return EmptyResponse()

    def _on_unpause(self, req: Any) -> EmptyResponse:
        holder = self._caller(req)
        resumes, left = self.gate.release(holder)
        if resumes:
            rospy.loginfo("bullet_sim: running again from t=%.2f s", self.sim.time)
        elif left:
            rospy.loginfo("bullet_sim: %s let go of its pause; still paused by %s",
                          clip(holder, 100), clip(", ".join(left), 300))
        return EmptyResponse()

    # ---- what the loop reports (LoopEvents) ----------------------------------------------
    def door_answered(self, door: str, open_: bool, ok: bool, message: str) -> None:
        # a request's name is echoed clipped: a 1 MB name costs one short line
        (rospy.loginfo if ok else rospy.logwarn)("set_door %s %s: %s", clip(door, 100),
                                                 "open" if open_ else "close", clip(message, 300))
        if ok:
            self.door_pub.publish(String(self.sim.door_states_text()))

    def pause_lapsed(self, holders: List[str], resumes: bool) -> None:
        rospy.logwarn("bullet_sim: the pause of %s was not renewed within ~pause_lease %g s (is "
                      "it dead?)%s", clip(", ".join(holders), 300), self.gate.leases.lease,
                      ": running again from t=%.2f s" % self.sim.time if resumes else "")

    def fell_behind(self, lag: float) -> None:
        pacer = self.loop.pacer
        rospy.logwarn("bullet_sim fell %.2f wall s behind real-time factor %g; time lost beyond "
                      "%g wall s is not made up (one cycle, %g sim s, or ~max_catch_up %g s): "
                      "sim time slows down", lag, pacer.real_time_factor,
                      min(pacer.max_catch_up, self.loop.max_burst / pacer.real_time_factor),
                      self.loop.max_burst, pacer.max_catch_up)

    # ---- publishing ---------------------------------------------------------------------
    def _summary_json(self) -> str:
        return self.sim.contacts.summary_json()

    def _publish_summary(self) -> None:
        text = self._summary_json()
        if text != self._last_summary:
            self.summary_pub.publish(String(text))
            self._last_summary = text

    def _publish_static_tf(self, specs: List[RobotSpec]) -> None:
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

    def _publish_contacts(self) -> None:
        started = self.sim.contacts.drain()
        for c in started:
            self.contact_log.warn("%s", c.describe())
            self.contact_pub.publish(ContactEvent(rospy.Time.from_sec(c.stamp), c.body_a,
                                                  c.body_b, Point(*c.position), c.penetration))
        if started:
            self._publish_summary()

    def _on_shutdown(self) -> None:
        self._publish_summary()
        wall = time.monotonic() - self.loop.started
        rospy.loginfo("bullet_sim ran %.2f s of sim time in %.2f s wall (real-time factor %.1f)",
                      self.sim.time, wall, self.sim.time / wall if wall > 0 else 0.0)
        rospy.loginfo("bullet_sim at t=%.2f s: %s | %s", self.sim.time,
                      self.sim.contacts.summary_line(), self._summary_json())

    # ---- main loop ----------------------------------------------------------------------
    def spin(self) -> None:
        sim, loop, publisher, contacts = self.sim, self.loop, self.publisher, self.sim.contacts
        loop.start()
        publisher.publish(self.schedule.due(sim.step_count), sim)
        while not rospy.is_shutdown():
            due = loop.cycle()
            if due:
                publisher.publish(due, sim)
            publisher.poll()
            if contacts.has_pending:
                self._publish_contacts()
            if Stream.DISTANCE in due:
                gap = sim.current_min_robot_gap()
                if gap is not None:
                    self.distance_pub.publish(Float64(gap))
                self._publish_summary()
            loop.pace()

    def close(self) -> None:
        self.sim.close()


def main() -> None:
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
