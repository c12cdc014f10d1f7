"""The priority order of prioritized planning after a failure, shared by the grid's batch
planner (nav/batch.py) and the roadmap's (RoadmapNavigator.plan_batch)."""
from __future__ import annotations

import random
from typing import List, Sequence, TypeVar

T = TypeVar("T")


def next_order(order: Sequence[T], failed: T, attempt: int, rng: random.Random) -> List[T]:
    """The order to try after attempt number `attempt` (0-based) of `order` failed at `failed`:
    the failed one goes first; when it keeps failing from among the first (every fourth
    attempt) a random order instead, a restart from the seeded `rng`."""
    if failed not in order[:attempt] or attempt % 4 != 3:
        return [failed] + [i for i in order if i != failed]
    shuffled = list(order)
    rng.shuffle(shuffled)
    return shuffled
