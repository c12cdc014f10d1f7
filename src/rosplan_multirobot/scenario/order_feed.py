"""What an order stream's run measured (issue 30): tasks per hour, time from order to
completion, robot utilisation. Pure: the order_feeder node (ros/nodes/order_feeder.py) collects
the records, and bench/lifelong_live.py reads them back from result.json."""
from __future__ import annotations

import math
import statistics
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from ..stats import nearest_rank


@dataclass
class OrderRecord:
    name: str
    arrival: float                 # sim s from the stream's start, as planned
    added: Optional[float] = None  # sim s it was handed to rosplan_mission
    order_id: int = 0              # rosplan_mission's id (0: refused)
    state: str = "not added"       # the last state rosplan_mission gave it
    finished: Optional[float] = None   # sim s from the stream's start it was achieved or failed
    reason: str = ""


def busy_seconds(intervals: Mapping[str, Sequence[Tuple[float, float]]], start: float, end: float) -> float:
    """Robot-seconds within [start, end] covered by some action of the robot (intervals may
    overlap: a robot's own actions run in sequence, but overlaps are merged anyway)."""
    total = 0.0
    for spans in intervals.values():
        last = start
        for a, b in sorted((max(start, a), min(end, b)) for a, b in spans):
            if b <= last:
                continue
            total += b - max(a, last)
            last = b
    return total


def order_metrics(records: Sequence[OrderRecord], span: float, robots: int,
                  intervals: Mapping[str, Sequence[Tuple[float, float]]],
                  window: Optional[float] = None) -> Dict[str, object]:
    """The run's figures over `span` sim seconds (the stream's start to the run's end), and the
    tasks per hour within `window` (the stream's duration: orders finished while orders still
    arrive, the lifelong measure; the drain after it does not dilute it)."""
    achieved = [r for r in records if r.state == "achieved" and r.finished is not None]
    waits = [r.finished - r.arrival for r in achieved if r.finished is not None]
    hours = span / 3600.0 if span > 0 else math.nan
    failed = [r for r in records if r.state == "failed"]
    return {
        "orders": len(records), "achieved": len(achieved), "failed": len(failed),
        "open": len(records) - len(achieved) - len(failed),
        "span_s": round(span, 1),
        "tasks_per_hour": round(len(achieved) / hours, 1) if span > 0 else 0.0,
        "completion_mean_s": round(statistics.mean(waits), 1) if waits else None,
        "completion_p95_s": round(nearest_rank(waits, 0.95), 1) if waits else None,
        "utilisation": round(busy_seconds(intervals, 0.0, span) / (robots * span), 3)
        if robots and span > 0 else None,
        "failures": [{"order": r.name, "reason": r.reason[:300]} for r in failed[:5]],
        "window_s": window,
        "tasks_per_hour_window": round(sum(1 for r in achieved if r.finished is not None and r.finished <= window)
                                       / (window / 3600.0), 1) if window else None,
    }


def summary_line(m: Mapping[str, object]) -> str:
    return ("%s of %s orders achieved (%s failed, %s open) in %s s: %s tasks/h, order to completion "
            "mean %s s, p95 %s s, utilisation %s" % (
                m["achieved"], m["orders"], m["failed"], m["open"], m["span_s"], m["tasks_per_hour"],
                m["completion_mean_s"], m["completion_p95_s"], m["utilisation"]))


def due(records: List[OrderRecord], now: float) -> List[OrderRecord]:
    """The orders not yet added whose arrival has come, in arrival order."""
    return [r for r in records if r.added is None and r.arrival <= now]
