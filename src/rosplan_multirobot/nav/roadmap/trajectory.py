"""Timed poses: a robot's planned motion as a piecewise-linear function of time.

Between two consecutive poses the robot moves at constant velocity (straight line) or turns in
place (same position, new yaw). Before its first pose the robot stands on it (it is there now,
whatever the plan time of the others: a path that starts later holds its start until then), and
after its last pose it stands there for good (parking), so a trajectory's position is defined at
every time.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from itertools import pairwise
from typing import Dict, List, Optional, Sequence, Tuple

from ...angles import wrap_angle as wrap_angle
from .geometry import closest_approach


@dataclass(frozen=True)
class TimedPose:
    time: float     # s from the path's time origin
    x: float
    y: float
    yaw: float      # rad, heading while (or after) reaching this pose


class Trajectory:
    def __init__(self, poses: Sequence[TimedPose]):
        if not poses:
            raise ValueError("a trajectory needs at least one timed pose")
        for a, b in pairwise(poses):
            if b.time < a.time:
                raise ValueError("timed poses go back in time: %.3f after %.3f" % (b.time, a.time))
        self.poses: List[TimedPose] = list(poses)
        self.times: List[float] = [p.time for p in self.poses]
        self._boxes: Optional[List[Tuple[float, float, float, float]]] = None

    BUCKET = 1.0   # s; time span of one bounding box of the coarse filter

    def _bucket_boxes(self) -> List[Tuple[float, float, float, float]]:
        """Bounding box of the positions in each BUCKET-second slice from start_time to
        end_time (lazily; the poses never change after construction)."""
        if self._boxes is None:
            t0, b = self.times[0], self.BUCKET
            n = int(math.floor((self.times[-1] - t0) / b)) + 1
            boxes = [[math.inf, math.inf, -math.inf, -math.inf] for _ in range(n)]

            def add(k: int, x: float, y: float) -> None:
                box = boxes[min(max(k, 0), n - 1)]
                box[0], box[1] = min(box[0], x), min(box[1], y)
                box[2], box[3] = max(box[2], x), max(box[3], y)

            for i, p in enumerate(self.poses):
                add(int(math.floor((p.time - t0) / b)), p.x, p.y)
                if i:
                    q = self.poses[i - 1]
                    # a piece crossing bucket borders adds its positions at those borders
                    k = int(math.floor((q.time - t0) / b)) + 1
                    while t0 + k * b < p.time:
                        x, y = self.position(t0 + k * b)
                        add(k - 1, x, y)
                        add(k, x, y)
                        k += 1
            self._boxes = [(box[0], box[1], box[2], box[3]) for box in boxes]
        return self._boxes

    def far_from(self, t0: float, t1: float, xmin: float, ymin: float, xmax: float,
                 ymax: float, distance: float) -> bool:
        """True if, during [t0, t1], this robot stays more than `distance` outside the box
        (a cheap test: False means "maybe close", not "close")."""
        if t0 < self.times[0]:
            x, y = self.poses[0].x, self.poses[0].y
            if not (x < xmin - distance or x > xmax + distance
                    or y < ymin - distance or y > ymax + distance):
                return False
            if t1 < self.times[0]:
                return True
        boxes = self._bucket_boxes()
        start, b = self.times[0], self.BUCKET
        if t1 >= self.times[-1]:
            x, y = self.poses[-1].x, self.poses[-1].y
            if not (x < xmin - distance or x > xmax + distance
                    or y < ymin - distance or y > ymax + distance):
                return False
        k0 = max(0, int(math.floor((t0 - start) / b)))
        k1 = min(len(boxes) - 1, int(math.floor((t1 - start) / b)))
        for k in range(k0, k1 + 1):
            bx0, by0, bx1, by1 = boxes[k]
            if not (bx1 < xmin - distance or bx0 > xmax + distance
                    or by1 < ymin - distance or by0 > ymax + distance):
                return False
        return True

    @property
    def start_time(self) -> float:
        return self.times[0]

    @property
    def end_time(self) -> float:
        return self.times[-1]

    @property
    def goal(self) -> Tuple[float, float]:
        return self.poses[-1].x, self.poses[-1].y

    def length(self) -> float:
        return sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in pairwise(self.poses))

    def length_between(self, t0: float, t1: float) -> float:
        """Metres driven between times t0 and t1."""
        if t1 <= t0:
            return 0.0
        points = [self.position(t0)]
        lo = bisect.bisect_right(self.times, t0)
        hi = bisect.bisect_left(self.times, t1)
        points += [(p.x, p.y) for p in self.poses[lo:hi]]
        points.append(self.position(t1))
        return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in pairwise(points))

    def position(self, t: float) -> Tuple[float, float]:
        """Where the robot is at time t (its first pose before start_time, parked after the end)."""
        p = self.poses
        if t <= self.times[0]:
            return p[0].x, p[0].y
        if t >= self.times[-1]:
            return p[-1].x, p[-1].y
        i = bisect.bisect_right(self.times, t) - 1
        a, b = p[i], p[i + 1]
        span = b.time - a.time
        s = 0.0 if span <= 0 else (t - a.time) / span
        return a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)

    def pose(self, t: float) -> Tuple[float, float, float]:
        """Position and yaw at time t; yaw turns along the shorter way between two poses."""
        p = self.poses
        if t <= self.times[0]:
            return p[0].x, p[0].y, p[0].yaw
        if t >= self.times[-1]:
            return p[-1].x, p[-1].y, p[-1].yaw
        i = bisect.bisect_right(self.times, t) - 1
        a, b = p[i], p[i + 1]
        span = b.time - a.time
        s = 0.0 if span <= 0 else (t - a.time) / span
        return (a.x + s * (b.x - a.x), a.y + s * (b.y - a.y),
                wrap_angle(a.yaw + s * wrap_angle(b.yaw - a.yaw)))

    def box_during(self, t0: float, t1: float) -> Tuple[float, float, float, float]:
        """Bounding box (xmin, ymin, xmax, ymax) of the positions during [t0, t1]."""
        (xa, ya), (xb, yb) = self.position(t0), self.position(t1)
        xs, ys = [xa, xb], [ya, yb]
        lo = bisect.bisect_right(self.times, t0)
        hi = bisect.bisect_left(self.times, t1)
        for p in self.poses[lo:hi]:
            xs.append(p.x)
            ys.append(p.y)
        return min(xs), min(ys), max(xs), max(ys)

    def trimmed_before(self, t: float) -> "Trajectory":
        """The part of the trajectory from time t on (t clamped into [start, end])."""
        if t <= self.start_time:
            return self
        if t >= self.end_time:
            last = self.poses[-1]
            return Trajectory([TimedPose(self.end_time, last.x, last.y, last.yaw)])
        i = bisect.bisect_right(self.times, t)
        x, y, yaw = self.pose(t)
        return Trajectory([TimedPose(t, x, y, yaw)] + self.poses[i:])

    def min_distance_to_motion(self, t0: float, t1: float, a: Tuple[float, float],
                               b: Tuple[float, float]) -> float:
        """Smallest distance between this trajectory and a robot going from a (at t0) to b (at
        t1) at constant velocity (before its first pose, this robot stands on it). Closed form
        per pair of constant-velocity pieces."""
        span = t1 - t0
        vx, vy = ((b[0] - a[0]) / span, (b[1] - a[1]) / span) if span > 0 else (0.0, 0.0)
        times, poses = self.times, self.poses
        best = math.inf
        if t0 < times[0]:
            end = min(t1, times[0])
            best = closest_approach(a, (vx, vy), (poses[0].x, poses[0].y), (0.0, 0.0), end - t0)
        lo = max(t0, times[0])
        if t1 < lo:
            return best
        i = max(0, bisect.bisect_right(times, lo) - 1)
        n = len(times)
        t = lo
        while True:
            # piece i runs from times[i] to times[i+1] (or to +inf after the last pose)
            if i >= n - 1:
                end = t1
                px, py = poses[-1].x, poses[-1].y
                wx = wy = 0.0
                p_start = (px, py)
            else:
                end = min(t1, times[i + 1])
                pa, pb = poses[i], poses[i + 1]
                d = pb.time - pa.time
                wx, wy = ((pb.x - pa.x) / d, (pb.y - pa.y) / d) if d > 0 else (0.0, 0.0)
                p_start = (pa.x + wx * (t - pa.time), pa.y + wy * (t - pa.time))
            if end >= t:
                q_start = (a[0] + vx * (t - t0), a[1] + vy * (t - t0))
                dist = closest_approach(q_start, (vx, vy), p_start, (wx, wy), end - t)
                if dist < best:
                    best = dist
            if end >= t1 or i >= n - 1:
                return best
            t = end
            i += 1

    def min_distance_after(self, t0: float, point: Tuple[float, float]) -> float:
        """Smallest distance between this trajectory and a robot standing at `point` from t0 on,
        for good (the parking test)."""
        horizon = max(t0, self.end_time) + 1.0
        return self.min_distance_to_motion(t0, horizon, point, point)


class MotionIndex:
    """Which of a set of trajectories may come within some distance of a motion: their
    positions bucketed by BUCKET seconds of absolute time, plus their standing before their first
    pose and after their last. A cheap filter ("maybe near"), never "near" for sure."""

    BUCKET = 1.0

    def __init__(self, trajectories: Sequence["Trajectory"]):
        b = self.BUCKET
        self.trajectories = list(trajectories)
        self._buckets: Dict[int, List[Tuple[int, float, float, float, float]]] = {}
        for k, t in enumerate(self.trajectories):
            k0, k1 = int(math.floor(t.start_time / b)), int(math.floor(t.end_time / b))
            for kb in range(k0, k1 + 1):
                lo, hi = max(kb * b, t.start_time), min((kb + 1) * b, t.end_time)
                self._buckets.setdefault(kb, []).append((k,) + t.box_during(lo, hi))
        # (start time, x, y, index) latest start first, (end time, x, y, index) earliest first:
        # where each stands before its first pose and after its last
        self._by_start = sorted(((t.start_time, t.poses[0].x, t.poses[0].y, k)
                                 for k, t in enumerate(self.trajectories)), reverse=True)
        self._by_end = sorted((t.end_time, t.poses[-1].x, t.poses[-1].y, k)
                              for k, t in enumerate(self.trajectories))

    def near(self, ta: float, tb: float, xmin: float, ymin: float, xmax: float, ymax: float,
             distance: float) -> List[int]:
        """Indices of the trajectories that may come within `distance` of the box during
        [ta, tb], in index order."""
        found = set()
        lo_x, lo_y, hi_x, hi_y = xmin - distance, ymin - distance, xmax + distance, ymax + distance
        b = self.BUCKET
        for kb in range(int(math.floor(ta / b)), int(math.floor(tb / b)) + 1):
            for k, x0, y0, x1, y1 in self._buckets.get(kb, ()):
                if not (x1 < lo_x or x0 > hi_x or y1 < lo_y or y0 > hi_y):
                    found.add(k)
        for start, x, y, k in self._by_start:   # standing on its first pose before it starts
            if start <= ta:
                break
            if lo_x <= x <= hi_x and lo_y <= y <= hi_y:
                found.add(k)
        for end, x, y, k in self._by_end:       # parked on its last pose after it ends
            if end >= tb:
                break
            if lo_x <= x <= hi_x and lo_y <= y <= hi_y:
                found.add(k)
        return sorted(found) if len(found) > 1 else list(found)
