"""Durations of simulated actions (the blocks2 manipulators, the rover domain's rovers): the
planned duration times a random factor, so the dispatch modes can be compared under variable
durations.

noise = 0.2 draws the factor uniformly from [0.8, 1.2]; the generator is seeded per node so a run
is reproducible.
"""
from __future__ import annotations

import random


class DurationModel:
    def __init__(self, noise: float = 0.0, seed: int = 0, minimum: float = 0.0):
        if not 0.0 <= noise < 1.0:
            raise ValueError("duration_noise must be in [0, 1), got %r" % (noise,))
        self.noise = noise
        self.minimum = minimum
        self._rng = random.Random(seed)

    def factor(self) -> float:
        if self.noise == 0.0:
            return 1.0
        return self._rng.uniform(1.0 - self.noise, 1.0 + self.noise)

    def sample(self, planned: float) -> float:
        """Actual duration in seconds for an action planned to last `planned` seconds."""
        return max(self.minimum, max(0.0, planned) * self.factor())
