"""The simulator's state messages in ROS 1 wire format, packed for every robot at once.

TCPROS sends a message as a little-endian uint32 length followed by the serialised fields. The
simulator's odometry, ground truth and transforms name constant frames, so all their bytes but
the sequence numbers, the stamps and a few float64 fields are the same in every publication:
each frame is built once, and a publication scatters the changing values into the prebuilt bytes
with one numpy assignment per message kind, however many robots there are. genpy would build and
serialise one nested message per robot (about 90 struct calls for an Odometry).

No rospy here: only bytes and numpy (the unit tests read the frames back with genpy).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Any, List, Sequence, Tuple

import numpy as np

NANOSECONDS = 1_000_000_000

# float64 slots of nav_msgs/Odometry after its two frame names: pose.pose (position x, y, z,
# orientation x, y, z, w), pose.covariance (36), twist.twist (linear x, y, z, angular x, y, z),
# twist.covariance (36).
_ODOM_FLOATS = 7 + 36 + 6 + 36
_ODOM_SLOTS = (0, 1, 5, 6, 43, 48)          # position x, y; orientation z, w; linear x; angular z
# geometry_msgs/Transform after a TransformStamped's frame names: translation x, y, z, rotation
# x, y, z, w.
_TRANSFORM_FLOATS = 7
_TRANSFORM_SLOTS = (0, 1, 5, 6)             # translation x, y; rotation z, w


def split_stamp(stamp_ns: int) -> Tuple[int, int]:
    """(secs, nsecs) of a time in integer nanoseconds."""
    return divmod(int(stamp_ns), NANOSECONDS)


def _string(text: str) -> bytes:
    data = text.encode("utf-8")
    return struct.pack("<I", len(data)) + data


def _offsets(rows: List[List[int]], width: int) -> np.ndarray:
    return np.array(rows, dtype=np.intp).reshape(len(rows), width)


def _framed(body: bytes) -> bytes:
    return struct.pack("<I", len(body)) + body


class ScatterFrames:
    """A byte buffer holding one or more frames, and where the changing fields of each of its n
    records lie: F float64 and U uint32 slots per record, at any (unaligned) byte offsets.

    The packers write the new values into `floats` (n, F) and `uints` (n, U), views of one packed
    record per message; fill() scatters all their bytes into the buffer with a single indexed
    assignment (one per field kind cost half as much again at 50 robots)."""

    def __init__(self, data: bytes, float_offsets: np.ndarray, uint_offsets: np.ndarray) -> None:
        self.buffer = np.frombuffer(bytearray(data), dtype=np.uint8)
        count, float_slots = float_offsets.shape
        uint_slots = uint_offsets.shape[1]
        record = np.dtype([("floats", "<f8", (float_slots,)), ("uints", "<u4", (uint_slots,))])
        self._records = np.zeros(count, dtype=record)
        self.floats: np.ndarray = self._records["floats"]
        self.uints: np.ndarray = self._records["uints"]
        index = np.concatenate([self._byte_index(float_offsets, 8),
                                self._byte_index(uint_offsets, 4)], axis=1)
        self._index = index.reshape(-1)
        self._record_bytes = self._records.view(np.uint8).reshape(-1)

    @staticmethod
    def _byte_index(offsets: np.ndarray, width: int) -> np.ndarray:
        offsets = np.asarray(offsets, dtype=np.intp)
        return (offsets[:, :, None] + np.arange(width)).reshape(offsets.shape[0], -1)

    def fill(self) -> bytes:
        """The buffer with record i's floats and uints in message i, as bytes."""
        if self._index.size:
            self.buffer[self._index] = self._record_bytes
        return self.buffer.tobytes()


def _columns(out: np.ndarray, *columns: Any) -> None:
    for k, column in enumerate(columns):
        out[:, k] = column


@dataclass(frozen=True)
class FramePair:
    """A stamped message's header.frame_id and child_frame_id."""
    frame_id: str
    child_frame_id: str


class OdometryFrames:
    """nav_msgs/Odometry frames for n robots (one message each), all packed in one call."""

    def __init__(self, frames: Sequence[FramePair]) -> None:
        data, floats, uints, self._bounds = bytearray(), [], [], []
        for pair in frames:
            start = len(data)
            names = _string(pair.frame_id) + _string(pair.child_frame_id)
            body = struct.pack("<III", 0, 0, 0) + names + bytes(8 * _ODOM_FLOATS)
            data += _framed(body)
            first_float = start + 4 + 12 + len(names)
            floats.append([first_float + 8 * k for k in _ODOM_SLOTS])
            uints.append([start + 4, start + 8, start + 12])
            self._bounds.append((start, len(data)))
        self._scatter = ScatterFrames(bytes(data), _offsets(floats, len(_ODOM_SLOTS)),
                                      _offsets(uints, 3))
        self.count = len(frames)

    def pack(self, seq: int, stamp_ns: int, x: np.ndarray, y: np.ndarray, yaw: np.ndarray,
             v: np.ndarray, w: np.ndarray) -> List[memoryview]:
        """One framed message per robot: pose (x, y, yaw) and body twist (v forward, w turn)."""
        half = 0.5 * np.asarray(yaw, dtype=float)
        scatter = self._scatter
        _columns(scatter.floats, x, y, np.sin(half), np.cos(half), v, w)
        secs, nsecs = split_stamp(stamp_ns)
        scatter.uints[:] = (seq & 0xFFFFFFFF, secs, nsecs)
        data = memoryview(scatter.fill())
        return [data[a:b] for a, b in self._bounds]


class TransformFrames:
    """One tf2_msgs/TFMessage frame holding a planar transform for each of n frame pairs."""

    def __init__(self, frames: Sequence[FramePair]) -> None:
        body, floats, uints = bytearray(struct.pack("<I", len(frames))), [], []
        for pair in frames:
            start = 4 + len(body)               # offsets count the frame's length prefix
            names = _string(pair.frame_id) + _string(pair.child_frame_id)
            body += struct.pack("<III", 0, 0, 0) + names + bytes(8 * _TRANSFORM_FLOATS)
            first_float = start + 12 + len(names)
            floats.append([first_float + 8 * k for k in _TRANSFORM_SLOTS])
            uints.append([start + 4, start + 8])        # stamp; each transform's seq stays 0
        self._scatter = ScatterFrames(_framed(bytes(body)), _offsets(floats, len(_TRANSFORM_SLOTS)),
                                      _offsets(uints, 2))
        self.count = len(frames)

    def pack(self, stamp_ns: int, x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> bytes:
        half = 0.5 * np.asarray(yaw, dtype=float)
        scatter = self._scatter
        _columns(scatter.floats, x, y, np.sin(half), np.cos(half))
        scatter.uints[:] = split_stamp(stamp_ns)
        return scatter.fill()


def clock_frame(stamp_ns: int) -> bytes:
    """A framed rosgraph_msgs/Clock."""
    secs, nsecs = split_stamp(stamp_ns)
    return struct.pack("<III", 8, secs, nsecs)
