"""The simulator's prebuilt TCPROS frames: byte for byte what genpy would send, read back with the
message classes, for any number of robots and frame names of any length."""
import io
import math
import struct

import numpy as np
import pytest

pytest.importorskip("nav_msgs.msg")
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

from rosplan_multirobot.ros.convert.wire import (  # noqa: E402
    FramePair,
    OdometryFrames,
    TransformFrames,
    clock_frame,
    split_stamp,
)

NAMES = ["robot1", "r2", "robot_with_a_long_name_12", "ü"]


def unframe(frame):
    data = bytes(frame)
    (length,) = struct.unpack("<I", data[:4])
    assert length == len(data) - 4
    return data[4:]


def genpy_bytes(msg):
    buf = io.BytesIO()
    msg.serialize(buf)
    return buf.getvalue()


def states(n, k=0):
    i = np.arange(n, dtype=float) + k
    return 1.5 * i - 2.0, -0.25 * i, np.linspace(-math.pi, math.pi, n) + 0.1 * k, 0.1 * i, -0.2 * i


def test_odometry_frames_are_what_genpy_sends():
    frames = OdometryFrames([FramePair(n + "/odom", n + "/base_footprint") for n in NAMES])
    x, y, yaw, v, w = states(len(NAMES))
    packed = frames.pack(7, 12_345_678_901, x, y, yaw, v, w)
    assert len(packed) == len(NAMES)
    for i, frame in enumerate(packed):
        body = unframe(frame)
        msg = Odometry().deserialize(body)
        assert (msg.header.seq, msg.header.stamp.secs, msg.header.stamp.nsecs) == (7, 12, 345678901)
        assert msg.header.frame_id == NAMES[i] + "/odom"
        assert msg.child_frame_id == NAMES[i] + "/base_footprint"
        p = msg.pose.pose
        assert (p.position.x, p.position.y, p.position.z) == (x[i], y[i], 0.0)
        assert (p.orientation.x, p.orientation.y) == (0.0, 0.0)
        assert 2 * math.atan2(p.orientation.z, p.orientation.w) == pytest.approx(
            math.remainder(yaw[i], 2 * math.pi), abs=1e-12)
        assert (msg.twist.twist.linear.x, msg.twist.twist.angular.z) == (v[i], w[i])
        assert list(msg.pose.covariance) == [0.0] * 36
        assert genpy_bytes(msg) == body


def test_each_pack_replaces_the_previous_values():
    frames = OdometryFrames([FramePair("a/odom", "a/base"), FramePair("b/odom", "b/base")])
    first = [bytes(f) for f in frames.pack(1, 10**9, *states(2))]
    second = frames.pack(2, 2 * 10**9, *states(2, k=3))
    msg = Odometry().deserialize(unframe(second[1]))
    assert msg.header.seq == 2 and msg.header.stamp.secs == 2
    assert msg.pose.pose.position.x == states(2, k=3)[0][1]
    # the frames of the first publication are unchanged (a writer may still be sending them)
    assert Odometry().deserialize(unframe(first[1])).header.seq == 1


def test_one_tf_message_holds_every_robot():
    frames = TransformFrames([FramePair(n + "/odom", n + "/base_footprint") for n in NAMES])
    x, y, yaw, _, _ = states(len(NAMES))
    body = unframe(frames.pack(5_000_000_001, x, y, yaw))
    msg = TFMessage().deserialize(body)
    assert [t.child_frame_id for t in msg.transforms] == [n + "/base_footprint" for n in NAMES]
    for i, t in enumerate(msg.transforms):
        assert (t.header.stamp.secs, t.header.stamp.nsecs) == (5, 1)
        assert t.header.frame_id == NAMES[i] + "/odom"
        assert (t.transform.translation.x, t.transform.translation.y) == (x[i], y[i])
        assert t.transform.rotation.z == pytest.approx(math.sin(yaw[i] / 2))
        assert t.transform.rotation.w == pytest.approx(math.cos(yaw[i] / 2))
    assert genpy_bytes(msg) == body


def test_clock_frame():
    msg = Clock().deserialize(unframe(clock_frame(3_000_000_007)))
    assert (msg.clock.secs, msg.clock.nsecs) == (3, 7)


def test_split_stamp_is_exact_for_long_runs():
    # 86.4 million steps of 10 ms (ten days) in integer nanoseconds
    assert split_stamp(86_400_000 * 10_000_000) == (864_000, 0)
    assert split_stamp(1_999_999_999) == (1, 999_999_999)
