"""What a failed goto puts back into the knowledge base.

goto_waypoint's at-start effect deletes robot_at(v, from); when the drive fails or is
cancelled the at-end effects never come, and without a robot_at for the robot every replan
finds no plan. The truthful fact is robot_at(v, w) for the waypoint the robot stands on, or
the nearest one when it stopped between waypoints (the next path is planned from its real
cell anyway).
"""
from __future__ import annotations

import math
from typing import Callable, Dict, Optional, Sequence, Tuple

from .matching import GroundFact, ground_effects

Cell = Tuple[int, int]


def nearest_waypoint(waypoints: Dict[str, Cell], cell_center: Callable[[Cell], Tuple[float, float]],
                     x: float, y: float) -> Optional[str]:
    """The waypoint whose cell centre is closest to (x, y); ties by name; None if no waypoint."""
    best = None
    for name in sorted(waypoints):
        cx, cy = cell_center(waypoints[name])
        d = math.hypot(cx - x, cy - y)
        if best is None or d < best[0] - 1e-9:
            best = (d, name)
    return best[1] if best else None


def location_facts(start_deletes: Sequence[Tuple[str, Sequence[str]]], bindings: Dict[str, str],
                   from_key: str, waypoint: str,
                   predicate_parameters: Optional[Dict[str, Sequence[str]]] = None,
                   location_predicate: str = "robot_at") -> list:
    """The at-start deletes of `location_predicate` re-added with `from_key` bound to
    `waypoint` (robot_at(v, from) becomes robot_at(v, waypoint))."""
    chosen = [(p, args) for p, args in start_deletes if p == location_predicate]
    where = dict(bindings)
    where[from_key] = waypoint
    return [GroundFact(True, f.predicate, f.values)
            for f in ground_effects(chosen, [], where, predicate_parameters)]
