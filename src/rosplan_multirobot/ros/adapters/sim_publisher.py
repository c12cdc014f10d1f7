"""bullet_sim's publishing thread: /clock, every robot's odom, one /tf message for all robots and
every robot's ground truth, packed (ros/convert/wire.py) and written (ros/adapters/frame_writer.py) off the
physics loop.

The stepping loop hands over a StateSnapshot (a few arrays) whenever a stream is due and goes on
stepping. At most `backlog` snapshots wait: when publishing falls behind, the stepping loop waits
for it, so every stream keeps its rate in sim time and the real-time factor drops instead; a
subscriber that does not read only loses its own oldest messages.
"""
from __future__ import annotations

import queue
import threading
import warnings
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

import rospy
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage

from rosplan_multirobot.ros.adapters.frame_writer import Frame, FrameWriter
from rosplan_multirobot.ros.convert.wire import FramePair, OdometryFrames, TransformFrames, clock_frame
from rosplan_multirobot.sim import RobotStates

RETRY_PERIOD = 0.02     # wall s between retries of connections that had a full socket


@dataclass(frozen=True)
class StateSnapshot:
    stamp_ns: int
    clock: bool
    odom: Optional[RobotStates]     # for odom and tf: the robots' odometry estimate
    send_odom: bool
    send_tf: bool
    truth: Optional[RobotStates]


@dataclass(frozen=True)
class RobotFrames:
    name: str               # topics /<name>/odom, /<name>/ground_truth
    odom_frame: str         # <prefix>/odom
    base_frame: str         # <prefix>/base_footprint


def _publisher(topic: str, msg_type) -> rospy.Publisher:
    # queue_size=None is required (the writer owns the connections); rospy warns about it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SyntaxWarning)
        return rospy.Publisher(topic, msg_type, queue_size=None)


class StatePublisher:
    def __init__(self, robots: Sequence[RobotFrames], map_frame: str, backlog: int = 2,
                 max_pending: int = 10, threaded: bool = True) -> None:
        self.clock_pub = _publisher("/clock", Clock)
        self.tf_pub = _publisher("/tf", TFMessage)
        self.odom_pubs = [_publisher("/%s/odom" % r.name, Odometry) for r in robots]
        self.truth_pubs = [_publisher("/%s/ground_truth" % r.name, Odometry) for r in robots]
        pairs = [FramePair(r.odom_frame, r.base_frame) for r in robots]
        self._odom = OdometryFrames(pairs) if robots else None
        self._tf = TransformFrames(pairs) if robots else None
        self._truth = OdometryFrames([FramePair(map_frame, r.base_frame) for r in robots]) \
            if robots else None
        self._seq: Dict[str, int] = {"odom": 0, "truth": 0}
        self.writer = FrameWriter(max_pending)
        self._queue: "queue.Queue[Optional[StateSnapshot]]" = queue.Queue(maxsize=backlog)
        self._stopping = threading.Event()
        self._thread = None
        if threaded:
            self._thread = threading.Thread(target=self._run, name="bullet_sim_publisher",
                                            daemon=True)
            self._thread.start()

    # ---- the stepping loop's side ----------------------------------------------------------
    def wants(self) -> Dict[str, bool]:
        """Which robot streams have a subscriber now (the loop copies only what is wanted)."""
        subscribed = self.writer.subscribed
        return {"odom": any(subscribed(p) for p in self.odom_pubs),
                "tf": subscribed(self.tf_pub),
                "truth": any(subscribed(p) for p in self.truth_pubs)}

    def offer(self, snapshot: StateSnapshot) -> None:
        """Queue a snapshot; waits while the backlog is full (until close())."""
        if self._thread is None:
            self._write(snapshot)
            return
        while not self._stopping.is_set():
            try:
                self._queue.put(snapshot, timeout=0.2)
                return
            except queue.Full:
                continue

    def poll(self) -> None:
        """Unthreaded: retry the connections that had a full socket."""
        if self._thread is None and self.writer.pending:
            self.writer.flush()

    def close(self, timeout: float = 2.0) -> None:
        self._stopping.set()
        if self._thread is None:
            return
        try:
            self._queue.put_nowait(None)
        except queue.Full:
            pass
        self._thread.join(timeout)

    # ---- the publishing thread ---------------------------------------------------------------
    def _run(self) -> None:
        writer = self.writer
        while True:
            try:
                snapshot = self._queue.get(timeout=RETRY_PERIOD if writer.pending else 0.5)
            except queue.Empty:
                snapshot = None
            if snapshot is None and self._stopping.is_set():
                return
            try:
                if snapshot is not None:
                    self._write(snapshot)
                writer.flush()
            except Exception as e:      # a publishing bug must not silently stop the clock
                rospy.logerr_throttle(5.0, "bullet_sim: publishing failed: %r" % e)

    def _write(self, s: StateSnapshot) -> None:
        writer = self.writer
        if s.clock:
            writer.write(self.clock_pub, clock_frame(s.stamp_ns))
        odom = s.odom
        if odom is not None and self._tf is not None and s.send_tf:
            writer.write(self.tf_pub, self._tf.pack(s.stamp_ns, odom.x, odom.y, odom.yaw))
        if odom is not None and self._odom is not None and s.send_odom:
            self._seq["odom"] += 1
            self._write_each(self.odom_pubs, self._odom.pack(
                self._seq["odom"], s.stamp_ns, odom.x, odom.y, odom.yaw, odom.v, odom.w))
        truth = s.truth
        if truth is not None and self._truth is not None:
            self._seq["truth"] += 1
            self._write_each(self.truth_pubs, self._truth.pack(
                self._seq["truth"], s.stamp_ns, truth.x, truth.y, truth.yaw, truth.v, truth.w))

    def _write_each(self, publishers: List[rospy.Publisher], frames: Sequence[Frame]) -> None:
        subscribed, write = self.writer.subscribed, self.writer.write
        for pub, frame in zip(publishers, frames, strict=True):
            if subscribed(pub):
                write(pub, frame)
