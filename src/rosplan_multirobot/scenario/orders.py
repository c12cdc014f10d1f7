"""Order streams for missions that never end (issue 30): transport orders arriving one by one
while the fleet works, each "go to a pickup waypoint, then to a drop waypoint".

Arrivals are a Poisson process at `rate_per_hour` orders per hour of sim time, from time 0 up to
(not including) `duration` seconds. Each order's pickup is drawn from `pickups` and its drop
from `drops` (never its pickup). In a world with a door, `door_share` of the orders (drawn per
order) have their pickup and drop on the two sides of a door, so their robot drives through the
door corridor: the sides are the free regions the world has with every door closed. The rest keep
to one side where such pairs exist.

Pure and seeded: the same arguments give the same orders (`random.Random` seeded with a string,
no global state). Bad arguments raise OrderError naming the argument, and nothing is drawn.
`warehouse_orders` gives the pickup and drop sets of the shipped warehouse and of a generated
one (scenario/warehouses.py).
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

from ..world import World

MAX_RATE_PER_HOUR = 36000.0      # ten orders a second: beyond any fleet here, a typo
MAX_ORDERS = 100000              # expected orders of a stream (rate x duration) at most
DEFAULT_DOOR_SHARE = 0.25        # of the orders cross a door when some pair can


class OrderError(ValueError):
    """An order stream cannot be drawn from these arguments (the message says which and why)."""


@dataclass(frozen=True)
class Order:
    name: str                    # "order1", "order2", ... in arrival order
    arrival: float               # s of sim time
    pickup: str                  # waypoint
    drop: str                    # waypoint
    crosses_door: bool           # pickup and drop on two sides of a closed door


def door_sides(world: World) -> Dict[str, int]:
    """Waypoint -> index of the free region it lies in with every door closed."""
    side: Dict[str, int] = {}
    for i, group in enumerate(world.regions(open_doors=[])):
        for name in group:
            side[name] = i
    return side


def _check_set(world: World, names: Sequence[str], what: str) -> Tuple[str, ...]:
    if isinstance(names, str) or not isinstance(names, (list, tuple)):
        raise OrderError("%s: expected a list of waypoint names, got %r" % (what, names))
    if not names:
        raise OrderError("%s: no waypoint given (world %s)" % (what, world.name))
    seen = set()
    for name in names:
        if name not in world.waypoints:
            raise OrderError("%s: unknown waypoint %r in world %s (known: %s)"
                             % (what, name, world.name, ", ".join(sorted(world.waypoints))))
        if name in seen:
            raise OrderError("%s: waypoint %r listed twice" % (what, name))
        seen.add(name)
    return tuple(names)


def _check_number(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise OrderError("%s: expected a finite number, got %r" % (what, value))
    return float(value)


def order_stream(world: World, rate_per_hour: float, seed: int, pickups: Sequence[str],
                 drops: Sequence[str], duration: float,
                 door_share: Optional[float] = None) -> List[Order]:
    """The orders arriving in [0, duration) s. `door_share`: the share of orders crossing a door
    (default DEFAULT_DOOR_SHARE where some pickup-drop pair crosses one, else 0); a share above 0
    where no pair crosses, or below 1 where every pair does, is an error."""
    rate = _check_number(rate_per_hour, "rate_per_hour")
    if not 0 < rate <= MAX_RATE_PER_HOUR:
        raise OrderError("rate_per_hour: expected more than 0 and at most %g orders per hour, got %r"
                         % (MAX_RATE_PER_HOUR, rate_per_hour))
    horizon = _check_number(duration, "duration")
    if horizon <= 0:
        raise OrderError("duration: expected more than 0 s of sim time, got %r" % (duration,))
    if rate * horizon / 3600.0 > MAX_ORDERS:
        raise OrderError("rate_per_hour x duration: %.0f orders expected, at most %d"
                         % (rate * horizon / 3600.0, MAX_ORDERS))
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise OrderError("seed: expected an integer, got %r" % (seed,))
    picks = _check_set(world, pickups, "pickups")
    drop_set = _check_set(world, drops, "drops")
    side = door_sides(world)
    crossing = [(p, d) for p in picks for d in drop_set if p != d and side[p] != side[d]]
    staying = [(p, d) for p in picks for d in drop_set if p != d and side[p] == side[d]]
    if not crossing and not staying:
        raise OrderError("pickups and drops: no pair of two different waypoints (both are %s)"
                         % ", ".join(picks))
    if door_share is None:
        share = DEFAULT_DOOR_SHARE if crossing and staying else (1.0 if crossing else 0.0)
    else:
        share = _check_number(door_share, "door_share")
        if not 0 <= share <= 1:
            raise OrderError("door_share: expected a share from 0 to 1, got %r" % (door_share,))
        if share > 0 and not crossing:
            raise OrderError("door_share: %g, but no pickup-drop pair of world %s lies on two "
                             "sides of a door" % (share, world.name))
        if share < 1 and not staying:
            raise OrderError("door_share: %g, but every pickup-drop pair of world %s lies on two "
                             "sides of a door" % (share, world.name))
    rng = random.Random("orders:%d" % seed)
    orders: List[Order] = []
    t = rng.expovariate(rate / 3600.0)
    while t < horizon:
        across = rng.random() < share
        pickup, drop = rng.choice(crossing if across else staying)
        orders.append(Order("order%d" % (len(orders) + 1), t, pickup, drop, across))
        t += rng.expovariate(rate / 3600.0)
    return orders


def warehouse_orders(world: World) -> Tuple[Tuple[str, ...], Tuple[str, ...]]:
    """(pickups, drops) of the shipped warehouse (worlds/warehouse.yaml: the rack aisles' pick
    stations; the staging area and the dock bays behind the dock door) or of a generated
    warehouse (scenario/warehouses.py: the rack faces; the staging cells and the rooms behind
    the door corridor), told apart by their waypoint names."""
    names = sorted(world.waypoints)
    racks = [n for n in names if n.startswith("rack")]
    if racks:                                     # generated
        drops = [n for n in names if n.startswith(("stage", "room"))]
        return tuple(racks), tuple(drops)
    pickups = [n for n in names if len(n) == 2 and n[0] in "ab" and n[1].isdigit()]
    drops = [n for n in names if n.startswith("st") or n in ("d1", "d2", "d3", "dock")]
    if not pickups or not drops:
        raise OrderError("world %s: neither the shipped warehouse's waypoints (a1.., b1.., st1.., "
                         "d1.., dock) nor a generated one's (rack.., stage.., room..)" % world.name)
    return tuple(pickups), tuple(drops)
