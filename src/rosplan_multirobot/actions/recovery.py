"""What a goto puts into the knowledge base when it ends elsewhere than planned.

goto_waypoint's at-start effect deletes robot_at(v, from); when the drive fails or is cancelled
the at-end effects never come, and without a robot_at for the robot every replan finds no plan.
The truthful fact is robot_at(v, w) for the waypoint w the robot is at -- within a tolerance of
one of w's slots (nav/slots.py; default half a cell) -- and nothing when it is at no waypoint:
recovery then drives it to the nearest waypoint it can reach first (ros/nodes/goto_waypoint.py). A yield
move that ends at another waypoint moves robot_at there the same way.
"""
from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from ..nav.slots import waypoint_at_pose, waypoints_near
from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from .matching import GroundFact, ground_effects

Cell = Tuple[int, int]


def recovered_waypoint(world: Any, x: float, y: float, tolerance: Optional[float] = None,
                       prefer: Sequence[str] = ()) -> Optional[str]:
    """The waypoint a robot at rest at (x, y) may be recorded at (one of `prefer` first: the
    goto's `from` and `to`), or None when it is farther than `tolerance` from every slot."""
    return waypoint_at_pose(world, x, y, tolerance, prefer)


def waypoints_by_distance(world: Any, x: float, y: float) -> List[str]:
    """Every waypoint, the nearest (by its nearest slot) first: where recovery drives a robot
    that is at none."""
    return waypoints_near(world, x, y, tolerance=float("inf"))


def location_facts(start_deletes: Sequence[Tuple[str, Sequence[str]]], bindings: Dict[str, str],
                   from_key: str, waypoint: str,
                   predicate_parameters: Optional[Mapping[str, Sequence[str]]] = None,
                   location_predicate: str = DEFAULT_VOCABULARY.at, add: bool = True) -> List[GroundFact]:
    """The at-start deletes of `location_predicate` with `from_key` bound to `waypoint`, as adds
    (robot_at(v, from) becomes robot_at(v, waypoint)) or, with add=False, as deletes."""
    chosen = [(p, args) for p, args in start_deletes if p == location_predicate]
    where = dict(bindings)
    where[from_key] = waypoint
    return [GroundFact(add, f.predicate, f.values)
            for f in ground_effects(chosen, [], where, predicate_parameters)]


def moved_location_facts(start_deletes: Sequence[Tuple[str, Sequence[str]]],
                         bindings: Dict[str, str], from_key: str, old: Optional[str], new: str,
                         predicate_parameters: Optional[Mapping[str, Sequence[str]]] = None,
                         location_predicate: str = DEFAULT_VOCABULARY.at) -> List[GroundFact]:
    """robot_at moved from `old` (None: unknown, nothing deleted) to `new`: deletes first."""
    facts = []
    if old is not None and old != new:
        facts += location_facts(start_deletes, bindings, from_key, old, predicate_parameters,
                                location_predicate, add=False)
    facts += location_facts(start_deletes, bindings, from_key, new, predicate_parameters,
                            location_predicate)
    return facts
