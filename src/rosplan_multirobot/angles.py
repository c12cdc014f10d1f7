"""Angles and grid headings, in one place for every module that turns a robot.

Yaw is in radians, counter-clockwise from +x (east). A grid heading counts quarter turns from
east: 0 east, 1 north, 2 west, 3 south (msg/PathStep.msg's `heading`).
"""
import math
from typing import Tuple

QUARTER_TURN = math.pi / 2

# The yaw of each grid heading, exact quarter turns in (-pi, pi] (a path follower's target).
HEADING_YAW: Tuple[float, float, float, float] = (0.0, math.pi / 2, math.pi, -math.pi / 2)


def wrap_angle(a: float) -> float:
    """`a` brought into [-pi, pi] (the same direction)."""
    return math.atan2(math.sin(a), math.cos(a))


def heading_of_yaw(yaw: float) -> int:
    """The grid heading nearest to `yaw`."""
    return int(round(yaw / QUARTER_TURN)) % 4


def yaw_of_heading(heading: int) -> float:
    """The yaw of a grid heading, computed as wrap_angle(heading * pi / 2) (for heading 3 this
    is one unit in the last place beyond -pi / 2, which HEADING_YAW holds exactly)."""
    return wrap_angle(heading * QUARTER_TURN)
