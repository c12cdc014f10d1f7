"""Node bullet_sim: runs the Bullet simulator core (rosplan_multirobot.sim) at a paced real-time
factor and translates its state to ROS.

Per robot <name>: subscribes <name>/cmd_vel; publishes <name>/odom (frame <prefix>/odom, child
<prefix>/base_footprint), <name>/ground_truth (frame map) and, for all robots in one TFMessage,
tf <prefix>/odom -> base_footprint; tf_static map -> <prefix>/odom at the start pose. Global:
/clock, /set_door (also ~set_door), /door_states (latched "a=closed,b=open"), /contacts (one
ContactEvent per contact start), /min_robot_distance (gap between the two closest robots, m, at
~distance_rate), ~contact_summary (latched JSON) and ~get_contact_summary (std_srvs/Trigger, JSON
in message). Closing a door onto a robot is refused (success=false, "robot2 is in door b").
~pause_physics and ~unpause_physics (std_srvs/Empty, as Gazebo's): sim time stands still, and
nothing moves, between the two calls (the mission pauses it while the planner runs). A pause is a
lease of ~pause_lease wall seconds (5) per calling node, renewed by calling pause_physics again
(ros/adapters/sim_pause.py does, every second): a holder that dies or stops renewing cannot freeze the
simulator, which resumes by itself with a warning when no lease is left (sim/pause_lease.py).

Rates are in Hz of sim time, independent of the physics step and of the real-time factor:
~odom_rate, ~tf_rate, ~ground_truth_rate (0 turns one off) and ~clock_rate all default to
~publish_rate (50). A robot whose cmd_vel stops for ~cmd_vel_timeout sim seconds (0.5; 0 = never)
brakes to a stop. Publishing runs in its own thread (ros/adapters/sim_publisher.py).
Sim time runs at ~real_time_factor x wall time; time lost while the process did not get the CPU
is made up only up to ~max_catch_up wall seconds (0.1; see sim/pacing.py).
"""
from __future__ import annotations

import math
import queue
import threading
import time
from typing import Any, Dict, List, Optional, Tuple

import rospy
import tf2_ros
from geometry_msgs.msg import Point, Quaternion, TransformStamped, Twist
from std_msgs.msg import Float64, String
from std_srvs.srv import Empty, EmptyResponse, Trigger, TriggerResponse

from rosplan_multirobot.msg import ContactEvent
from rosplan_multirobot.pddl.errors import clip
from rosplan_multirobot.ros.adapters.sim_publisher import RobotFrames, StatePublisher, StateSnapshot
from rosplan_multirobot.sim import (
    DriveLimits,
    Pacer,
    PublishSchedule,
    SimConfig,
    Simulator,
    SpawnError,
    Stream,
    parse_robots,
)
from rosplan_multirobot.sim.pause_lease import PauseLeases
from rosplan_multirobot.srv import SetDoor, SetDoorResponse
from rosplan_multirobot.world import WorldError, load_world

# sim s between two looks at the command and door queues when no stream is due sooner
COMMAND_PERIOD = 0.02
# wall s between looks at the command and door queues while paused
PAUSED_POLL = 0.01


def _quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


class BulletSimNode:
    def __init__(self) -> None:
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
        command_timeout = float(rospy.get_param("~cmd_vel_timeout", 0.5))
        if not math.isfinite(command_timeout) or command_timeout < 0:
            raise ValueError("~cmd_vel_timeout must be >= 0 s (0: a command holds until the "
                             "next), got %r" % command_timeout)
        config = SimConfig(
            physics_step=float(rospy.get_param("~physics_step", 0.01)), limits=limits,
            odom_noise=float(rospy.get_param("~odom_noise", 0.0)),
            odom_drift=float(rospy.get_param("~odom_drift", 0.0)),
            seed=int(rospy.get_param("~seed", 0)),
            command_timeout=command_timeout)
        specs = parse_robots(self.world, rospy.get_param("~robots", []), config.robot_radius)
        self.real_time_factor = float(rospy.get_param("~real_time_factor", 1.0))
        if not self.real_time_factor >= 0:
            raise ValueError("~real_time_factor must be >= 0 (0: as fast as possible), got %r"
                             % self.real_time_factor)
        self.pacer = Pacer(self.real_time_factor, float(rospy.get_param("~max_catch_up", 0.1)))
        self.schedule = self._make_schedule(config.physics_step)
        prefix_format = rospy.get_param("~tf_prefix_format", "{name}")
        self.map_frame = rospy.get_param("~map_frame", "map")
        if rospy.get_param("~synchronous_publish", False):
            rospy.logwarn("bullet_sim: ~synchronous_publish is no longer used: every stream is "
                          "published from one thread that never waits for a subscriber")

        self.sim = Simulator(self.world, specs, config, gui=bool(rospy.get_param("~gui", False)))
        # Only the main loop touches the simulator. Callbacks leave their requests here; a lock
        # around the stepping instead would starve them at real_time_factor 0 (Python locks are
        # not fair and the loop re-takes it at once).
        self._commands: Dict[str, Tuple[float, float]] = {}    # robot -> (linear, angular)
        self._commands_lock = threading.Lock()
        # (door, open, answered, [ok, message] once answered)
        self._door_requests: queue.Queue[Tuple[str, bool, threading.Event, List[Any]]] = queue.Queue()
        self.prefixes = {s.name: prefix_format.format(name=s.name) for s in specs}
        self.publisher = StatePublisher(
            [RobotFrames(n, self.prefixes[n] + "/odom", self.prefixes[n] + "/base_footprint")
             for n in self.sim.names], self.map_frame,
            threaded=bool(rospy.get_param("~publish_thread", True)))
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.door_pub = rospy.Publisher("/door_states", String, queue_size=1, latch=True)
        self.contact_pub = rospy.Publisher("/contacts", ContactEvent, queue_size=100)
        self.distance_pub = rospy.Publisher("/min_robot_distance", Float64, queue_size=10)
        self.summary_pub = rospy.Publisher("~contact_summary", String, queue_size=1, latch=True)
        self._last_summary: Optional[str] = None
        self._spin_started: Optional[float] = None
        self._publish_static_tf(specs)
        self._publish_doors()
        self._publish_summary()
        self.subs = [rospy.Subscriber("/%s/cmd_vel" % n, Twist, self._on_cmd_vel, callback_args=n,
                                      queue_size=1) for n in self.sim.names]
        self.door_services = [rospy.Service(name, SetDoor, self._on_set_door)
                              for name in ("/set_door", "~set_door")]
        self.summary_service = rospy.Service("~get_contact_summary", Trigger,
                                             lambda _: TriggerResponse(True, self._summary_json()))
        self._paused = threading.Event()
        # who paused, until when (wall s): a pause must be renewed or it lapses
        self.leases = PauseLeases(float(rospy.get_param("~pause_lease", 5.0)))
        self._leases_lock = threading.Lock()
        self._stepping_stopped = threading.Event()      # the loop has seen _paused
        self.pause_services = [rospy.Service("~pause_physics", Empty, self._on_pause),
                               rospy.Service("~unpause_physics", Empty, self._on_unpause)]
        rospy.on_shutdown(self._on_shutdown)
        if not specs:
            rospy.loginfo("bullet_sim: no robots (~robots = %r): publishing the clock only",
                          rospy.get_param("~robots", None))
        rates = ", ".join("%s %g Hz" % (stream.value, self.schedule.rate(stream))
                          for stream in Stream)
        rospy.loginfo("bullet_sim: world '%s' (%s), %d robots [%s], step %g s, real-time factor "
                      "%s; sim-time rates: %s; cmd_vel timeout %g s", self.world.name, world_path,
                      len(specs), ", ".join(self.sim.names), config.physics_step,
                      self.real_time_factor or "as fast as possible", rates, command_timeout)

    @staticmethod
    def _make_schedule(physics_step: float) -> PublishSchedule:
        publish_rate = float(rospy.get_param("~publish_rate", 50.0))
        rates = {Stream.CLOCK: float(rospy.get_param("~clock_rate", publish_rate)),
                 Stream.ODOM: float(rospy.get_param("~odom_rate", publish_rate)),
                 Stream.TF: float(rospy.get_param("~tf_rate", publish_rate)),
                 Stream.GROUND_TRUTH: float(rospy.get_param("~ground_truth_rate", publish_rate)),
                 Stream.DISTANCE: float(rospy.get_param("~distance_rate", 5.0))}
        if not rates[Stream.CLOCK] > 0:
            raise ValueError("~clock_rate (or ~publish_rate) must be > 0 Hz, got %r"
                             % rates[Stream.CLOCK])
        schedule = PublishSchedule(physics_step, rates, max_gap=COMMAND_PERIOD)
        for stream, rate in rates.items():
            if rate > 0 and abs(schedule.rate(stream) - rate) > 1e-6 * rate:
                rospy.logwarn("bullet_sim: %s at %g Hz of sim time, not %g: a whole number of "
                              "physics steps of %g s apart", stream.value, schedule.rate(stream),
                              rate, physics_step)
        return schedule

    # ---- callbacks ----------------------------------------------------------------------
    def _on_cmd_vel(self, msg: Twist, name: str):
        with self._commands_lock:
            self._commands[name] = (msg.linear.x, msg.angular.z)

    @staticmethod
    def _caller(req) -> str:
        header = getattr(req, "_connection_header", None) or {}
        return str(header.get("callerid", "?"))

    def _on_pause(self, req) -> EmptyResponse:
        """Take or renew the caller's lease; returns once the loop has stopped stepping (or
        after 1 s wall)."""
        holder = self._caller(req)
        with self._leases_lock:
            starts = self.leases.hold(holder, time.monotonic())
            self._paused.set()
        if self._stepping_stopped.wait(1.0) and starts:
            rospy.loginfo("bullet_sim: paused at t=%.2f s by %s (a lease of %g s, renewed by "
                          "calling pause_physics again)", self.sim.time, clip(holder, 100),
                          self.leases.lease)
        return EmptyResponse()

    def _on_unpause(self, req) -> EmptyResponse:
        holder = self._caller(req)
        with self._leases_lock:
            was_paused = self.leases.paused
            self.leases.release(holder)
            resumes = was_paused and not self.leases.paused
            if resumes:
                self._stepping_stopped.clear()
                self._paused.clear()
            left = self.leases.holders
        if resumes:
            rospy.loginfo("bullet_sim: running again from t=%.2f s", self.sim.time)
        elif left:
            rospy.loginfo("bullet_sim: %s let go of its pause; still paused by %s",
                          clip(holder, 100), clip(", ".join(left), 300))
        return EmptyResponse()

    def _expire_leases(self) -> None:
        """Resume when every pause's holder stopped renewing it (it died, or hangs)."""
        with self._leases_lock:
            lapsed = self.leases.expire(time.monotonic())
            resumes = bool(lapsed) and not self.leases.paused
            if resumes:
                self._paused.clear()
        if lapsed:
            rospy.logwarn("bullet_sim: the pause of %s was not renewed within ~pause_lease "
                          "%g s (is it dead?)%s", clip(", ".join(lapsed), 300), self.leases.lease,
                          ": running again from t=%.2f s" % self.sim.time if resumes else "")

    def _on_set_door(self, req) -> SetDoorResponse:
        done = threading.Event()
        result: List[Any] = []
        self._door_requests.put((req.door, bool(req.open), done, result))
        if not done.wait(timeout=10.0):
            return SetDoorResponse(False, "simulator did not answer within 10 s")
        return SetDoorResponse(*result)

    def _apply_requests(self) -> None:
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
            # a request's name is echoed clipped: a 1 MB name costs one short line
            (rospy.loginfo if ok else rospy.logwarn)("set_door %s %s: %s", clip(door, 100),
                                                     "open" if open_ else "close", clip(message, 300))
            if ok:
                self._publish_doors()
            result.extend((ok, message))
            done.set()

    def _on_shutdown(self) -> None:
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

    def _offer_state(self, due) -> None:
        """Hand the state of this step to the publishing thread (only what is due and wanted)."""
        sim, wants = self.sim, self.publisher.wants()
        send_odom = Stream.ODOM in due and wants["odom"]
        send_tf = Stream.TF in due and wants["tf"]
        send_truth = Stream.GROUND_TRUTH in due and wants["truth"]
        clock = Stream.CLOCK in due
        if not (clock or send_odom or send_tf or send_truth):
            return
        self.publisher.offer(StateSnapshot(
            sim.time_ns, clock, sim.odometry_states() if send_odom or send_tf else None,
            send_odom, send_tf, sim.truth_states() if send_truth else None))

    def _publish_contacts(self) -> None:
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
    def spin(self) -> None:
        sim, rtf, schedule, pacer = self.sim, self.real_time_factor, self.schedule, self.pacer
        self._spin_started = time.monotonic()
        pacer.restart(sim.time, self._spin_started)
        behind_warned = False
        self._offer_state(schedule.due(sim.step_count))
        while not rospy.is_shutdown():
            self._apply_requests()
            if self._paused.is_set():
                self._expire_leases()
                self._stepping_stopped.set()
                time.sleep(PAUSED_POLL)
                pacer.restart(sim.time, time.monotonic())
                continue
            self._stepping_stopped.clear()
            sim.step(schedule.next_step(sim.step_count) - sim.step_count)
            due = schedule.due(sim.step_count)
            self._offer_state(due)
            self.publisher.poll()
            self._publish_contacts()
            if Stream.DISTANCE in due:
                gap = sim.current_min_robot_gap()
                if gap is not None:
                    self.distance_pub.publish(Float64(gap))
                self._publish_summary()
            # Ahead: sleep. Flat out (or behind), no sleep: rospy's threads still get the GIL,
            # as Python hands it to a waiting thread within its switch interval (5 ms), and every
            # send releases it. A sleep(0) per cycle would give the core away to other processes.
            wait = pacer.after_step(sim.time, time.monotonic())
            if wait > 0:
                time.sleep(wait)
            elif wait < 0 and not behind_warned:
                rospy.logwarn("bullet_sim fell %.2f wall s behind real-time factor %g; time lost "
                              "beyond %g s is not made up (~max_catch_up)", -wait, rtf,
                              pacer.max_catch_up)
                behind_warned = True

    def close(self) -> None:
        self.publisher.close()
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
