"""Plane geometry helpers shared by the path planners and the path executors (pure, metres).

Distances take plain coordinates rather than point objects: the roadmap planner calls them in
its innermost loops.
"""
import math
from typing import Tuple

Point = Tuple[float, float]


def point_segment_distance(px: float, py: float, ax: float, ay: float,
                           bx: float, by: float) -> float:
    """Distance from the point (px, py) to the segment (ax, ay)-(bx, by) (a point if a == b)."""
    vx, vy = bx - ax, by - ay
    vv = vx * vx + vy * vy
    s = 0.0 if vv == 0.0 else max(0.0, min(1.0, ((px - ax) * vx + (py - ay) * vy) / vv))
    return math.hypot(ax + s * vx - px, ay + s * vy - py)


def cross(o: Point, u: Point, v: Point) -> float:
    """The z of (u - o) x (v - o): > 0 when o, u, v turn counter-clockwise, 0 when collinear."""
    return (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])


def segment_distance(p: Point, q: Point, a: Point, b: Point) -> float:
    """Smallest distance between the segments p-q and a-b (0 when they cross)."""
    d1, d2 = cross(a, b, p), cross(a, b, q)
    d3, d4 = cross(p, q, a), cross(p, q, b)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and d1 and d2 and d3 and d4:
        return 0.0                    # they cross
    return min(point_segment_distance(p[0], p[1], a[0], a[1], b[0], b[1]),
               point_segment_distance(q[0], q[1], a[0], a[1], b[0], b[1]),
               point_segment_distance(a[0], a[1], p[0], p[1], q[0], q[1]),
               point_segment_distance(b[0], b[1], p[0], p[1], q[0], q[1]))


def clamp(value: float, limit: float) -> float:
    """`value` limited to [-limit, limit]."""
    return max(-limit, min(limit, value))
