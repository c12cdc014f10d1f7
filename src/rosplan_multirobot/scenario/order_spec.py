"""A scenario's order stream (issue 30): instead of one goal, transport orders arrive while the
fleet works, each a new item at a pickup waypoint to be brought to a drop waypoint.

    orders:
      rate_per_hour: 240          # Poisson arrivals, per hour of sim time
      duration: 300               # s of sim time during which orders arrive
      seed: 1
      pickups: [bay_a, bay_b]
      drops: [pack, dock]
      door_share: 0.25            # optional: the share crossing a door (scenario/orders.py)
      item: {type: crate, at: crate_on}   # each order: a new object of `type`, (at item pickup)
                                          # in the knowledge base, goal (at item drop)
      splice: true                # false: rosplan_mission's wait-for-the-plan baseline

The stream is drawn here (scenario/orders.py), so a bad rate or waypoint fails the scenario
file with the key at fault; `check_items` reads the item facts against the domain.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, NoReturn, Optional, Tuple

from ..pddl import Domain, PddlError
from ..pddl.parser import parse_fact
from ..world import World
from .orders import Order, OrderError, order_stream

Fail = Callable[[str], NoReturn]
ORDER_KEYS = ("rate_per_hour", "duration", "seed", "pickups", "drops", "door_share", "item", "splice")
ITEM_KEYS = ("type", "at", "prefix")
_NAME = re.compile(r"^[a-z][a-z0-9_]{0,40}$")


@dataclass
class OrderSpec:
    rate_per_hour: float
    duration: float
    seed: int
    pickups: List[str]
    drops: List[str]
    item_type: str
    item_at: str
    door_share: Optional[float] = None
    prefix: str = "item"
    splice: bool = True
    orders: List[Order] = field(default_factory=list)     # the drawn stream

    def item_of(self, order: Order) -> str:
        return "%s_%s" % (self.prefix, order.name)

    def init_fact(self, order: Order) -> Tuple[str, ...]:
        return (self.item_at, self.item_of(order), order.pickup)

    def goal_fact(self, order: Order) -> str:
        return "(%s %s %s)" % (self.item_at, self.item_of(order), order.drop)

    def as_dict(self) -> Dict[str, object]:
        data: Dict[str, object] = {
            "rate_per_hour": self.rate_per_hour, "duration": self.duration, "seed": self.seed,
            "pickups": list(self.pickups), "drops": list(self.drops),
            "item": {"type": self.item_type, "at": self.item_at, "prefix": self.prefix},
            "splice": self.splice}
        if self.door_share is not None:
            data["door_share"] = self.door_share
        return data


def parse_orders(raw: Any, world: World, fail: Fail) -> Optional[OrderSpec]:
    """The `orders` section (None when absent), its stream drawn; fail names the key at fault."""
    if raw is None:
        return None
    if not isinstance(raw, dict):
        fail("orders: expected a mapping with %s" % ", ".join(ORDER_KEYS))
    unknown = set(raw) - set(ORDER_KEYS)
    if unknown:
        fail("orders: unknown key(s) %s (known: %s)" % (", ".join(sorted(map(str, unknown))), ", ".join(ORDER_KEYS)))
    for key in ("rate_per_hour", "duration", "pickups", "drops", "item"):
        if key not in raw:
            fail("orders.%s: missing" % key)
    item = raw["item"]
    if not isinstance(item, dict) or set(item) - set(ITEM_KEYS) or not {"type", "at"} <= set(item):
        fail("orders.item: expected {type: <the domain's item type>, at: <its location predicate>}"
             " (and optionally prefix), got %r" % (item,))
    names = {k: item.get(k, "item" if k == "prefix" else None) for k in ITEM_KEYS}
    for key, value in names.items():
        if not isinstance(value, str) or not _NAME.match(value):
            fail("orders.item.%s: expected a lower-case PDDL name, got %r" % (key, value))
    splice = raw.get("splice", True)
    if not isinstance(splice, bool):
        fail("orders.splice: expected true or false, got %r" % (splice,))
    seed = raw.get("seed", 0)
    try:
        orders = order_stream(world, raw["rate_per_hour"], seed, raw["pickups"], raw["drops"],
                              raw["duration"], raw.get("door_share"))
    except OrderError as e:
        fail("orders: %s" % e)
    return OrderSpec(float(raw["rate_per_hour"]), float(raw["duration"]), int(seed),
                     list(raw["pickups"]), list(raw["drops"]), str(names["type"]), str(names["at"]),
                     raw.get("door_share"), str(names["prefix"]), splice, orders)


def check_items(spec: OrderSpec, domain: Domain, objects: Mapping[str, str], fail: Fail) -> None:
    """Every pickup and drop fact of an item reads against the domain: its type is known, the
    location predicate takes (item, waypoint); the item names clash with no object."""
    if spec.item_type not in domain.types and domain.types:
        fail("orders.item.type: %s is not a type of the domain (types: %s)"
             % (spec.item_type, ", ".join(sorted(domain.types))))
    sample = spec.item_of(spec.orders[0]) if spec.orders else spec.prefix + "_order1"
    clash = [o for o in objects if o.startswith(spec.prefix + "_order")]
    if clash:
        fail("orders.item.prefix: %s would clash with object %s" % (spec.prefix, clash[0]))
    known = dict(objects)
    known[sample] = spec.item_type
    for key, places in (("pickups", spec.pickups), ("drops", spec.drops)):
        for place in places:
            try:
                parse_fact("(%s %s %s)" % (spec.item_at, sample, place), domain, known,
                           numeric=False, filename="orders.%s" % key)
            except PddlError as e:
                fail("orders.%s: %s: %s" % (key, place, e.message))
