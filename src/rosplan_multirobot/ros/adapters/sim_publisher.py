"""bullet_sim's state streams: /clock, every robot's odom, one /tf message for all robots and every
robot's ground truth, packed for all robots at once (ros/convert/wire.py) and written without blocking
(ros/adapters/frame_writer.py) by the stepping loop itself, at the step they are due.

In the loop, not in a thread of their own: handing every publication to a publishing thread
cost a thread wake-up and a GIL hand-over each time, and on a loaded 2-core machine the two
threads spent most of their time waiting for each other (the node stepped at a quarter of the
rate it reaches publishing in line). Non-blocking sends keep the loop from ever waiting for a
subscriber; a stream nobody subscribes to is neither packed nor written. At a high real-time
factor publications are gathered for up to max_delay wall s and sent together (bullet_sim's
~max_send_delay).
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from typing import Any, Callable, FrozenSet, List, Sequence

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
    """max_delay (wall s): publications less than max_delay after the last send are gathered
    and go out together, each connection's messages back to back in one send, at most
    max_delay later (poll()). Each send wakes the subscriber's reading thread: at a high
    real-time factor thousands of sends a second cost both processes more than the data, and
    one gathered send per connection costs the loop one write per robot instead of one per
    robot and publication. Publications further apart than max_delay go out at once; 0
    sends every publication at once."""

    def __init__(self, robots: Sequence[RobotFrames], map_frame: str, max_pending: int = 10,
                 max_delay: float = 0.0, clock: Callable[[], float] = time.monotonic) -> None:
        if not (math.isfinite(max_delay) and max_delay >= 0):
            raise ValueError("max_delay must be >= 0 wall s, got %r" % max_delay)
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
        self.writer = FrameWriter(max_pending)
        self.max_delay, self.clock = max_delay, clock
        # gathered since the last send: clock and tf frames; odom and ground truth as one list
        # of frames (one per robot) per publication
        self._clock: List[bytes] = []
        self._tf_frames: List[bytes] = []
        self._odom_frames: List[List[memoryview]] = []
        self._truth_frames: List[List[memoryview]] = []
        self._gathered = False
        self._last_send = -math.inf

    def publish(self, due: FrozenSet[Stream], sim: Simulator) -> None:
        """The streams due at sim's current step, for their current subscribers."""
        stamp = sim.time_ns
        if Stream.CLOCK in due:
            self._clock.append(clock_frame(stamp))
            self._gathered = True
        if self._robots:
            self._pack(due, sim, stamp)
        now = self.clock()
        if now - self._last_send >= self.max_delay:
            self._send(now)

    def _pack(self, due: FrozenSet[Stream], sim: Simulator, stamp: int) -> None:
        tf_pub = self.tf_pub
        pack_tf = Stream.TF in due and tf_pub.impl is not None and bool(tf_pub.impl.connections)
        pack_odom = Stream.ODOM in due and _any_subscribed(self.odom_pubs)
        if pack_tf or pack_odom:
            o = sim.odometry_states()
            if pack_tf:
                self._tf_frames.append(self._tf.pack(stamp, o.x, o.y, o.yaw))
            if pack_odom:
                self._odom_seq += 1
                self._odom_frames.append(self._odom.pack(
                    self._odom_seq, stamp, o.x, o.y, o.yaw, o.v, o.w))
            self._gathered = True
        if Stream.GROUND_TRUTH in due and _any_subscribed(self.truth_pubs):
            t = sim.truth_states()
            self._truth_seq += 1
            self._truth_frames.append(self._truth.pack(
                self._truth_seq, stamp, t.x, t.y, t.yaw, t.v, t.w))
            self._gathered = True

    def poll(self) -> None:
        """Send what was gathered once max_delay has passed; retry full sockets."""
        if self._gathered:
            now = self.clock()
            if now - self._last_send >= self.max_delay:
                self._send(now)
        if self.writer.pending:
            self.writer.flush()

    def _send(self, now: float) -> None:
        self._last_send = now
        if not self._gathered:
            return
        writer = self.writer
        for pub, frames in ((self.clock_pub, self._clock), (self.tf_pub, self._tf_frames)):
            if frames:
                writer.write(pub, frames[0] if len(frames) == 1 else b"".join(frames))
                frames.clear()
        for pubs, gathered in ((self.odom_pubs, self._odom_frames),
                               (self.truth_pubs, self._truth_frames)):
            if len(gathered) == 1:
                writer.write_each(pubs, gathered[0])
            elif gathered:
                # robot i's messages of every gathered publication, in order, in one frame
                writer.write_each(pubs, [b"".join(robot) for robot in zip(*gathered, strict=True)])
            gathered.clear()
        self._gathered = False
