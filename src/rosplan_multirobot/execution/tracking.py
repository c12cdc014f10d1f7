"""The unicycle tracking law for timed poses: feedforward velocities from the reference's
derivative plus feedback on the error in the robot's frame (the standard Kanayama law), so small
lags do not accumulate. One place for it: the ROS path executor (execution/timed.py) and the
benchmark's open-loop driving of planned trajectories (bench/trajectory_drive.py) both call it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

from ..angles import wrap_angle

Pose = Tuple[float, float, float]


@dataclass(frozen=True)
class TrackingGains:
    gain_x: float = 2.0       # 1/s on the error along the robot's heading
    gain_y: float = 8.0       # 1/m^2: turn rate per metre of lateral error per m/s of speed
    gain_yaw: float = 3.0     # 1/s on the heading error
    min_lateral_speed: float = 0.05   # m/s: the lateral term still steers at (near) zero speed


def reference_velocity(now: Pose, ahead: Pose, dt: float) -> Tuple[float, float]:
    """Linear and angular speed of the reference between two of its poses dt apart."""
    if dt <= 0:
        return 0.0, 0.0
    return (math.hypot(ahead[0] - now[0], ahead[1] - now[1]) / dt,
            wrap_angle(ahead[2] - now[2]) / dt)


def tracking_command(pose: Pose, reference: Pose, v_ref: float, w_ref: float,
                     gains: TrackingGains = TrackingGains()) -> Tuple[float, float]:
    """(linear, angular) command that drives the robot at `pose` onto `reference`, which moves at
    (v_ref, w_ref). Unclamped: the caller applies its robot's limits."""
    x, y, yaw = pose
    dx, dy = reference[0] - x, reference[1] - y
    ex = math.cos(yaw) * dx + math.sin(yaw) * dy
    ey = -math.sin(yaw) * dx + math.cos(yaw) * dy
    eyaw = wrap_angle(reference[2] - yaw)
    v = v_ref * math.cos(eyaw) + gains.gain_x * ex
    w = (w_ref + gains.gain_y * max(v_ref, gains.min_lateral_speed) * ey
         + gains.gain_yaw * math.sin(eyaw))
    return v, w
