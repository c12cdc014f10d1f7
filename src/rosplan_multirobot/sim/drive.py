"""Differential-drive command shaping: clamp the commanded twist to the robot's limits and move the
actual wheel speeds towards it no faster than the acceleration limits allow.

Vectorised over robots (numpy arrays indexed by robot number) because the simulator steps every
robot each physics step; a per-robot Python loop would dominate the step time at 50 robots.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np


@dataclass(frozen=True)
class DriveLimits:
    """TurtleBot 2 (Kobuki) figures."""
    max_linear_speed: float = 0.7      # m/s
    max_angular_speed: float = 3.14    # rad/s
    max_linear_accel: float = 1.0      # m/s^2
    max_angular_accel: float = 4.0     # rad/s^2

    def check(self) -> None:
        for name, value in self.__dict__.items():
            if not value > 0:
                raise ValueError("drive limit %s must be positive, got %r" % (name, value))


class DiffDrive:
    def __init__(self, count: int, limits: DriveLimits, command_timeout: float = 0.0):
        limits.check()
        self.limits = limits
        self.command_timeout = command_timeout   # s of sim time; 0 = a command holds forever
        self.target_v = np.zeros(count)
        self.target_w = np.zeros(count)
        self.v = np.zeros(count)
        self.w = np.zeros(count)
        self.last_command = np.zeros(count)
        self._settled = True     # speeds equal their targets: update() has nothing to do
        self._speeds = ([0.0] * count, [0.0] * count)

    def command(self, index: int, linear: float, angular: float, now: float) -> None:
        lim = self.limits
        # NaN/inf from a bad message must not reach the physics: treat them as "stop".
        if not np.isfinite(linear) or not np.isfinite(angular):
            linear = angular = 0.0
        self.target_v[index] = min(max(linear, -lim.max_linear_speed), lim.max_linear_speed)
        self.target_w[index] = min(max(angular, -lim.max_angular_speed), lim.max_angular_speed)
        self.last_command[index] = now
        self._settled = False

    def stop(self, index: int) -> None:
        self.target_v[index] = self.target_w[index] = 0.0
        self.v[index] = self.w[index] = 0.0
        self._settled = False
        self._speeds = (self.v.tolist(), self.w.tolist())

    def update(self, dt: float, now: float) -> None:
        """Advance the actual speeds by one step of dt seconds towards the targets."""
        if self.command_timeout > 0:
            stale = (now - self.last_command) > self.command_timeout
            if stale.any():
                self.target_v[stale] = 0.0
                self.target_w[stale] = 0.0
                self._settled = False
        if self._settled:
            return
        dv = self.limits.max_linear_accel * dt
        dw = self.limits.max_angular_accel * dt
        self.v += np.minimum(np.maximum(self.target_v - self.v, -dv), dv)
        self.w += np.minimum(np.maximum(self.target_w - self.w, -dw), dw)
        self._settled = bool((self.v == self.target_v).all() and (self.w == self.target_w).all())
        self._speeds = (self.v.tolist(), self.w.tolist())

    def speeds(self) -> Tuple[List[float], List[float]]:
        """(v, w) as lists of floats, as of the last update()."""
        return self._speeds
