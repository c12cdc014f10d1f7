"""Wheel odometry: the robot's own estimate of its motion, integrated from the true motion of each
step plus optional noise and a systematic drift (seeded, so a run is reproducible).

Noise model (the usual odometry error growth): the variance of the error grows with the distance
travelled and the angle turned. odom_noise is the standard deviation, in metres, of the position
error after 1 m of travel (and, in radians, of the heading error after 1 m or 1 rad of motion);
odom_drift is a systematic heading error in radians per metre travelled (a wheel-radius mismatch).
"""
from __future__ import annotations

import math
from typing import List

import numpy as np


class Odometry:
    """Per-robot state in plain lists: the simulator updates a handful of robots every physics
    step, and numpy's per-call overhead costs more than the arithmetic at that size."""

    def __init__(self, count: int, noise: float = 0.0, drift: float = 0.0, seed: int = 0):
        if noise < 0:
            raise ValueError("odom_noise must be >= 0, got %r" % noise)
        self.noise = noise
        self.drift = drift
        self.rng = np.random.default_rng(seed)
        self.x = [0.0] * count
        self.y = [0.0] * count
        self.yaw = [0.0] * count
        self.v = [0.0] * count      # body-frame forward speed estimate
        self.w = [0.0] * count

    def update(self, forward: List[float], turn: List[float], dt: float) -> None:
        """forward[i]: distance robot i moved along its heading this step (m); turn[i]: its change
        of heading (rad). Both are the true motion; the estimate gets the errors."""
        n = len(forward)
        draws = self.rng.standard_normal(2 * n).tolist() if self.noise > 0 else None
        noise, drift = self.noise, self.drift
        xs, ys, yaws, vs, ws = self.x, self.y, self.yaw, self.v, self.w
        cos, sin, sqrt, pi, two_pi = math.cos, math.sin, math.sqrt, math.pi, 2 * math.pi
        for i in range(n):
            ds, dth = forward[i], turn[i]
            if draws is not None:
                travelled = abs(ds)
                ds += draws[2 * i] * noise * sqrt(travelled)
                dth += draws[2 * i + 1] * noise * sqrt(abs(dth) + travelled)
            if drift:
                dth += drift * abs(ds)
            last_yaw = yaws[i]
            mid = last_yaw + 0.5 * dth
            xs[i] += ds * cos(mid)
            ys[i] += ds * sin(mid)
            yaw = last_yaw + dth
            if yaw > pi:
                yaw -= two_pi
            elif yaw < -pi:
                yaw += two_pi
            yaws[i] = yaw
            vs[i] = ds / dt
            ws[i] = dth / dt
