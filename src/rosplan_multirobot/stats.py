"""Percentiles of measured figures, by one rule for every report that gives them (the dispatch
latency log line, an order stream's figures, the fleet benchmarks' tables)."""
import math
from typing import Sequence


def nearest_rank(values: Sequence[float], share: float) -> float:
    """The `share` (0 < share <= 1; 0.95 for a p95) percentile of `values` by the nearest-rank
    rule: the ceil(share * n)-th smallest of the n values, always one of them (no interpolation,
    so a p95 of few samples is the largest rather than a value nobody measured)."""
    if not values:
        raise ValueError("nearest_rank: no values to take the %g percentile of" % (100.0 * share))
    if not 0.0 < share <= 1.0:
        raise ValueError("nearest_rank: share %r is outside (0, 1]" % (share,))
    ordered = sorted(values)
    return ordered[max(0, math.ceil(share * len(ordered)) - 1)]
