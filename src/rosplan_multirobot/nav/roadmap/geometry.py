"""Plane geometry for the roadmap backend: the free space of a disc-shaped robot in a world's
occupancy grid, and the closest approach of two robots moving at constant velocity.

Exact tests rather than sampling: a point is free when the disc of radius `clearance` around it
touches no blocked cell (point-to-rectangle distance), a segment is free when every blocked cell
near it is farther than `clearance` from the segment (segment-to-rectangle distance). Cells are
closed rectangles, so a robot exactly `clearance` from a wall is free.
"""
from __future__ import annotations

import math
from typing import Iterable, Iterator, Optional, Sequence, Tuple

from ...geometry import Point as Point
from ...geometry import cross
from ...geometry import point_segment_distance as point_segment_distance
from ...world import World

SEPARATION_SLACK = 1e-6   # m; "no nearer than now" allows for rounding in the distance tests
# below this share of the safety distance a start is not beside another robot but on it
SEPARATION_MIN_SHARE = 0.25


def allowed_distance(safety: float, gap: float) -> float:
    """How near a robot may come to another that stands still, when `gap` separates them now:
    the safety distance, or, for robots already closer (stopped too near each other after a
    failed drive), the gap itself -- the robot may move away or along, never nearer. Without
    this, two robots stopped within the safety distance would each hold the other's start for
    good and neither could ever be planned again. A gap under a quarter of the safety distance
    (a start on top of the other robot) keeps the safety distance: such a start is refused."""
    if gap >= safety or gap < SEPARATION_MIN_SHARE * safety:
        return safety
    return gap - SEPARATION_SLACK


def point_rect_distance(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    dx = max(x0 - px, 0.0, px - x1)
    dy = max(y0 - py, 0.0, py - y1)
    return math.hypot(dx, dy)


def _segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool:
    d1, d2 = cross(c, d, a), cross(c, d, b)
    d3, d4 = cross(a, b, c), cross(a, b, d)
    return d1 * d2 < 0 and d3 * d4 < 0   # proper crossing; touching is distance 0 below


def segment_rect_distance(a: Point, b: Point, x0: float, y0: float, x1: float, y1: float) -> float:
    """Distance between segment ab and the closed rectangle [x0, x1] x [y0, y1] (0 if they meet)."""
    if x0 <= a[0] <= x1 and y0 <= a[1] <= y1:
        return 0.0
    corners = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    for i in range(4):
        if _segments_cross(a, b, corners[i], corners[(i + 1) % 4]):
            return 0.0
    best = min(point_rect_distance(a[0], a[1], x0, y0, x1, y1),
               point_rect_distance(b[0], b[1], x0, y0, x1, y1))
    for cx, cy in corners:
        best = min(best, point_segment_distance(cx, cy, a[0], a[1], b[0], b[1]))
    return best


class FreeSpace:
    """Where the centre of a disc of radius `clearance` may be, in a grid of blocked cells."""

    def __init__(self, blocked: Iterable[Tuple[int, int]], width: int, height: int,
                 resolution: float, origin: Point, clearance: float):
        if clearance <= 0:
            raise ValueError("clearance must be positive, got %r" % clearance)
        self.blocked = frozenset(blocked)
        self.width, self.height = width, height
        self.resolution = resolution
        self.origin = (float(origin[0]), float(origin[1]))
        self.clearance = clearance

    @classmethod
    def from_world(cls, world: World, clearance: float,
                   open_doors: Optional[Sequence[str]] = None) -> "FreeSpace":
        """Walls and closed doors are blocked (None = the doors' initial states); the grid's
        outside counts as wall, so the robot stays inside the map."""
        return cls(world.blocked(open_doors), world.width, world.height, world.resolution,
                   world.origin, clearance)

    @property
    def bounds(self) -> Tuple[float, float, float, float]:
        ox, oy = self.origin
        return ox, oy, ox + self.width * self.resolution, oy + self.height * self.resolution

    def _cells_near(self, xmin: float, ymin: float, xmax: float,
                    ymax: float) -> Iterator[Tuple[float, float, float, float]]:
        r, (ox, oy) = self.resolution, self.origin
        c = self.clearance
        for cx in range(int(math.floor((xmin - c - ox) / r)), int(math.floor((xmax + c - ox) / r)) + 1):
            for cy in range(int(math.floor((ymin - c - oy) / r)),
                            int(math.floor((ymax + c - oy) / r)) + 1):
                if (cx, cy) in self.blocked or not (0 <= cx < self.width and 0 <= cy < self.height):
                    yield (ox + cx * r, oy + cy * r, ox + (cx + 1) * r, oy + (cy + 1) * r)

    def point_free(self, x: float, y: float) -> bool:
        c = self.clearance
        for rect in self._cells_near(x, y, x, y):
            if point_rect_distance(x, y, *rect) < c:
                return False
        return True

    def segment_free(self, a: Point, b: Point) -> bool:
        c = self.clearance
        for rect in self._cells_near(min(a[0], b[0]), min(a[1], b[1]),
                                     max(a[0], b[0]), max(a[1], b[1])):
            if segment_rect_distance(a, b, *rect) < c:
                return False
        return True


def closest_approach(p0: Point, v_p: Point, q0: Point, v_q: Point, duration: float) -> float:
    """Smallest distance between p(s) = p0 + v_p s and q(s) = q0 + v_q s for s in [0, duration]
    (closed form: the squared distance is a quadratic in s)."""
    dx, dy = p0[0] - q0[0], p0[1] - q0[1]
    wx, wy = v_p[0] - v_q[0], v_p[1] - v_q[1]
    ww = wx * wx + wy * wy
    s = 0.0
    if ww > 0.0:
        s = max(0.0, min(duration, -(dx * wx + dy * wy) / ww))
    return math.hypot(dx + wx * s, dy + wy * s)
