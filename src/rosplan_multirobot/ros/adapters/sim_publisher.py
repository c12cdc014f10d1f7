"""bullet_sim's state streams: /clock, every robot's odom, one /tf message for all robots and every
robot's ground truth, packed for all robots at once (ros/convert/wire.py) and written without blocking
(ros/adapters/frame_writer.py) by the stepping loop itself, at the step they are due.

In the loop, not in a thread of their own: handing every publication to a publishing thread
cost a thread wake-up and a GIL hand-over each time, and on a loaded 2-core machine the two
threads spent most of their time waiting for each other (the node stepped at a quarter of the
rate it reaches publishing in line). Non-blocking sends keep the loop from ever waiting for a
subscriber; a stream nobody subscribes to is neither packed nor written. At a high real-time
factor a connection's frames are gathered for up to max_delay wall s and sent together
(FrameWriter; bullet_sim's ~max_send_delay).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, FrozenSet, Sequence

import rospy
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage

from rosplan_multirobot.ros.adapters.frame_writer import FrameWriter
from rosplan_multirobot.ros.convert.wire import FramePair, OdometryFrames, TransformFrames, clock_frame
from rosplan_multirobot.sim import Simulator, Stream


@dataclass(frozen=True)
class RobotFrames:
    name: str               # topics /<name>/odom, /<name>/ground_truth
    odom_frame: str         # <prefix>/odom
    base_frame: str         # <prefix>/base_footprint


def _publisher(topic: str, msg_type: Any) -> Any:
    # queue_size=None is required (the writer owns the connections); rospy warns about it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SyntaxWarning)
        return rospy.Publisher(topic, msg_type, queue_size=None)


def _any_subscribed(publishers: Sequence[Any]) -> bool:
    for publisher in publishers:
        impl = publisher.impl
        if impl is not None and impl.connections:
            return True
    return False


class StatePublisher:
    def __init__(self, robots: Sequence[RobotFrames], map_frame: str, max_pending: int = 10,
                 max_delay: float = 0.0) -> None:
        self.clock_pub = _publisher("/clock", Clock)
        self.tf_pub = _publisher("/tf", TFMessage)
        self.odom_pubs = [_publisher("/%s/odom" % r.name, Odometry) for r in robots]
        self.truth_pubs = [_publisher("/%s/ground_truth" % r.name, Odometry) for r in robots]
        pairs = [FramePair(r.odom_frame, r.base_frame) for r in robots]
        self._robots = bool(robots)     # without robots: the clock only (no frames to build)
        if robots:
            self._odom = OdometryFrames(pairs)
            self._tf = TransformFrames(pairs)
            self._truth = OdometryFrames([FramePair(map_frame, r.base_frame) for r in robots])
        self._odom_seq = self._truth_seq = 0
        self.writer = FrameWriter(max_pending, max_delay)

    def publish(self, due: FrozenSet[Stream], sim: Simulator) -> None:
        """The streams due at sim's current step, each to its current subscribers."""
        writer, stamp = self.writer, sim.time_ns
        now = writer.clock()
        if Stream.CLOCK in due:
            writer.write(self.clock_pub, clock_frame(stamp), now)
        if not self._robots:
            return
        tf_pub = self.tf_pub
        send_tf = Stream.TF in due and tf_pub.impl is not None and bool(tf_pub.impl.connections)
        send_odom = Stream.ODOM in due and _any_subscribed(self.odom_pubs)
        if send_tf or send_odom:
            o = sim.odometry_states()
            if send_tf:
                writer.write(tf_pub, self._tf.pack(stamp, o.x, o.y, o.yaw), now)
            if send_odom:
                self._odom_seq += 1
                writer.write_each(self.odom_pubs, self._odom.pack(
                    self._odom_seq, stamp, o.x, o.y, o.yaw, o.v, o.w), now)
        if Stream.GROUND_TRUTH in due and _any_subscribed(self.truth_pubs):
            t = sim.truth_states()
            self._truth_seq += 1
            writer.write_each(self.truth_pubs, self._truth.pack(
                self._truth_seq, stamp, t.x, t.y, t.yaw, t.v, t.w), now)

    def poll(self) -> None:
        """Send what was gathered or held back by a full socket, once its time has come."""
        writer = self.writer
        if writer.pending:
            writer.poll(writer.clock())
