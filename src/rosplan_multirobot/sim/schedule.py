"""When the simulator publishes what, in sim time, independent of how fast it is stepped.

Each stream (clock, odometry, tf, ground truth, minimum robot distance) has its own rate in Hz of
sim time and is due on every k-th physics step, k = round(1 / (rate x physics step)), at least 1
(a rate above the physics rate is capped to it). A rate of 0 turns a stream off. The stepping loop
asks for the next step at which anything is due, steps the physics up to it, and publishes what
is due there, so a publication always carries the state of its own step, whatever the real-time
factor.
"""
from __future__ import annotations

import math
from enum import Enum
from typing import Dict, FrozenSet, Mapping


class Stream(Enum):
    CLOCK = "clock"
    ODOM = "odom"
    TF = "tf"
    GROUND_TRUTH = "ground_truth"
    DISTANCE = "distance"


class PublishSchedule:
    def __init__(self, physics_step: float, rates: Mapping[Stream, float], max_gap: float = 0.02):
        """rates: Hz of sim time per stream (0 or absent: off). max_gap: sim seconds after which
        the loop comes back even when nothing is due (to take in commands and door requests)."""
        if not physics_step > 0:
            raise ValueError("physics_step must be positive, got %r" % physics_step)
        self.physics_step = physics_step
        self.periods: Dict[Stream, int] = {}
        for stream, rate in rates.items():
            rate = float(rate)
            if not math.isfinite(rate) or rate < 0:
                raise ValueError("the %s rate must be a finite number >= 0 Hz, got %r"
                                 % (stream.value, rate))
            if rate > 0:
                self.periods[stream] = max(1, int(round(1.0 / (rate * physics_step))))
        self.max_gap_steps = max(1, int(round(max_gap / physics_step)))
        # The pattern repeats every `_cycle` steps; the loop asks about every cycle, so the
        # answers within one are kept (a frozenset per cycle costs as much as a send).
        cycle = self.max_gap_steps
        for period in self.periods.values():
            cycle = cycle * period // math.gcd(cycle, period)
        self._cycle = cycle if cycle <= 100_000 else 0
        self._due: Dict[int, FrozenSet[Stream]] = {}

    def mismatches(self, rates: Mapping[Stream, float]) -> Dict[Stream, float]:
        """The streams of `rates` that get another rate than asked (a whole number of physics
        steps apart): stream -> the rate it gets."""
        return {stream: self.rate(stream) for stream, rate in rates.items()
                if rate > 0 and abs(self.rate(stream) - rate) > 1e-6 * rate}

    def rate(self, stream: Stream) -> float:
        """The rate the stream really gets (Hz of sim time; 0 when off)."""
        period = self.periods.get(stream)
        return 1.0 / (period * self.physics_step) if period else 0.0

    def next_step(self, step: int) -> int:
        """The first step after `step` at which a stream is due, or the loop must come back."""
        nearest = step + self.max_gap_steps
        for period in self.periods.values():
            nearest = min(nearest, (step // period + 1) * period)
        return nearest

    def due(self, step: int) -> FrozenSet[Stream]:
        phase = step % self._cycle if self._cycle else step
        due = self._due.get(phase)
        if due is None:
            due = frozenset(s for s, period in self.periods.items() if step % period == 0)
            if self._cycle:
                self._due[phase] = due
        return due
