"""Pacing sim time against wall time at a real-time factor, without making up lost time.

A process that did not get the CPU for a while is behind its factor. Catching up by running flat
out is what a stopwatch wants and what the robots cannot take: the nodes that drive them were
starved by the same load, and a sim racing seconds of sim time ahead of them has the robots
execute stale commands (a drive to a cell centre ran 0.3 m on, into the next cell, in a 16-robot
warehouse at factor 3). So only up to `max_catch_up` wall seconds are made up, and no more sim
time than the caller's `max_burst` (the stepping loop's: one cycle); beyond that the pace
restarts from where the sim is: sim time slows down, it never jumps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class Pacer:
    real_time_factor: float      # sim s per wall s; 0: as fast as possible
    max_catch_up: float = 0.1    # wall s of lost time that is made up
    _wall0: float = 0.0
    _sim0: float = 0.0

    def __post_init__(self) -> None:
        if not self.real_time_factor >= 0:
            raise ValueError("real-time factor must be >= 0 (0: as fast as possible), got %r"
                             % self.real_time_factor)
        if not self.max_catch_up > 0:
            raise ValueError("max_catch_up must be > 0 wall s, got %r" % self.max_catch_up)

    def restart(self, sim_time: float, wall: float) -> None:
        """Pace from here (after a pause, or at the start)."""
        self._wall0, self._sim0 = wall, sim_time

    def after_step(self, sim_time: float, wall: float, max_burst: float = math.inf) -> float:
        """The sim has reached `sim_time` at `wall`: the wall seconds to sleep before the next
        step (0 when behind). Behind by more than max_catch_up, or by more than `max_burst`
        sim s, the pace restarts here; the lag is returned negative then, for the caller to
        report."""
        if self.real_time_factor == 0:
            return 0.0
        lag = wall - (self._wall0 + (sim_time - self._sim0) / self.real_time_factor)
        if lag > min(self.max_catch_up, max_burst / self.real_time_factor):
            self.restart(sim_time, wall)
            return -lag
        return max(0.0, -lag)
