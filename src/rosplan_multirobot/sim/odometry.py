"""Wheel odometry: the robot's own estimate of its motion, integrated from the true motion of each
step plus optional noise and a systematic drift (seeded, so a run is reproducible).

Noise model (the usual odometry error growth): the variance of the error grows with the distance
travelled and the angle turned. odom_noise is the standard deviation, in metres, of the position
error after 1 m of travel (and, in radians, of the heading error after 1 m or 1 rad of motion);
odom_drift is a systematic heading error in radians per metre travelled (a wheel-radius mismatch).
"""
from __future__ import annotations

import math

import numpy as np


class Odometry:
    def __init__(self, count: int, noise: float = 0.0, drift: float = 0.0, seed: int = 0):
        if noise < 0:
            raise ValueError("odom_noise must be >= 0, got %r" % noise)
        self.noise = noise
        self.drift = drift
        self.rng = np.random.default_rng(seed)
        self.x = np.zeros(count)
        self.y = np.zeros(count)
        self.yaw = np.zeros(count)
        self.v = np.zeros(count)     # body-frame forward speed estimate
        self.w = np.zeros(count)

    def reset(self, index: int) -> None:
        self.x[index] = self.y[index] = self.yaw[index] = 0.0
        self.v[index] = self.w[index] = 0.0

    def update(self, forward: np.ndarray, turn: np.ndarray, dt: float) -> None:
        """forward: distance each robot moved along its heading this step (m); turn: its change of
        heading (rad). Both are the true motion; the estimate gets the errors."""
        if self.noise > 0:
            n = len(forward)
            forward = forward + self.rng.standard_normal(n) * self.noise * np.sqrt(np.abs(forward))
            turn = turn + self.rng.standard_normal(n) * self.noise * np.sqrt(
                np.abs(turn) + np.abs(forward))
        if self.drift:
            turn = turn + self.drift * np.abs(forward)
        mid = self.yaw + 0.5 * turn
        self.x += forward * np.cos(mid)
        self.y += forward * np.sin(mid)
        self.yaw = np.arctan2(np.sin(self.yaw + turn), np.cos(self.yaw + turn))
        self.v = forward / dt
        self.w = turn / dt


def wrap_angle(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))
