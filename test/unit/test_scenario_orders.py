"""Order streams (scenario/orders.py, issue 30): Poisson arrivals, seeded, pickups and drops from
the given sets, a share crossing the door; bad arguments refused by name."""
import os

import pytest

from rosplan_multirobot.scenario.orders import OrderError, door_sides, order_stream, warehouse_orders
from rosplan_multirobot.scenario.warehouses import generate_warehouse
from rosplan_multirobot.world import load_world, open_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WAREHOUSE = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
PICKUPS, DROPS = warehouse_orders(WAREHOUSE)


def test_the_shipped_warehouse_sets_are_pick_stations_and_drops_on_both_sides_of_the_door():
    assert PICKUPS == tuple(sorted("a%d" % i for i in range(1, 9)) + sorted("b%d" % i for i in range(1, 9)))
    assert set(DROPS) == {"st1", "st2", "d1", "d2", "d3", "dock"}


def test_the_same_seed_gives_the_same_stream_and_another_seed_another():
    a = order_stream(WAREHOUSE, 600, 4, PICKUPS, DROPS, 600.0)
    assert a == order_stream(WAREHOUSE, 600, 4, PICKUPS, DROPS, 600.0)
    assert a != order_stream(WAREHOUSE, 600, 5, PICKUPS, DROPS, 600.0)


def test_arrivals_are_ordered_within_the_duration_at_about_the_rate():
    orders = order_stream(WAREHOUSE, 3600, 1, PICKUPS, DROPS, 3600.0)   # one a second
    times = [o.arrival for o in orders]
    assert times == sorted(times) and 0 < times[0] and times[-1] < 3600.0
    assert 3400 < len(orders) < 3800          # Poisson: mean 3600, sd 60
    gaps = [b - a for a, b in zip(times[:-1], times[1:], strict=True)]
    assert 0.9 < sum(gaps) / len(gaps) < 1.1
    assert [o.name for o in orders[:3]] == ["order1", "order2", "order3"]


def test_every_order_goes_from_a_pickup_to_another_drop_and_the_share_crosses_the_door():
    orders = order_stream(WAREHOUSE, 3600, 2, PICKUPS, DROPS, 2000.0, door_share=0.4)
    side = door_sides(WAREHOUSE)
    for o in orders:
        assert o.pickup in PICKUPS and o.drop in DROPS and o.pickup != o.drop
        assert o.crosses_door == (side[o.pickup] != side[o.drop])
    share = sum(o.crosses_door for o in orders) / len(orders)
    assert 0.33 < share < 0.47
    # the default share where pairs cross and pairs stay
    default = order_stream(WAREHOUSE, 3600, 2, PICKUPS, DROPS, 2000.0)
    assert 0.18 < sum(o.crosses_door for o in default) / len(default) < 0.32


def test_a_generated_warehouse_has_orders_through_its_door_corridor():
    world = generate_warehouse(3, 16).world
    pickups, drops = warehouse_orders(world)
    assert all(p.startswith("rack") for p in pickups)
    assert any(d.startswith("room") for d in drops) and any(d.startswith("stage") for d in drops)
    orders = order_stream(world, 1800, 0, pickups, drops, 600.0)
    crossing = [o for o in orders if o.crosses_door]
    assert crossing and all(o.drop.startswith("room") for o in crossing)


def test_a_world_without_a_door_has_no_crossing_orders_and_refuses_a_share():
    world = open_world(8, 6, waypoints={"p1": (1, 1), "p2": (2, 1), "q1": (6, 4)})
    orders = order_stream(world, 3600, 0, ["p1", "p2"], ["q1"], 60.0)
    assert orders and not any(o.crosses_door for o in orders)
    with pytest.raises(OrderError, match="door_share: 0.5, but no pickup-drop pair"):
        order_stream(world, 3600, 0, ["p1", "p2"], ["q1"], 60.0, door_share=0.5)


@pytest.mark.parametrize("kwargs, message", [
    (dict(rate_per_hour=0), "rate_per_hour: expected more than 0"),
    (dict(rate_per_hour=-5), "rate_per_hour: expected more than 0"),
    (dict(rate_per_hour=1e6), "at most 36000 orders per hour"),
    (dict(rate_per_hour=float("nan")), "rate_per_hour: expected a finite number"),
    (dict(rate_per_hour="60"), "rate_per_hour: expected a finite number"),
    (dict(duration=0), "duration: expected more than 0"),
    (dict(duration=1e9), "orders expected, at most 100000"),
    (dict(seed=1.5), "seed: expected an integer"),
    (dict(seed=True), "seed: expected an integer"),
    (dict(pickups=[]), "pickups: no waypoint given"),
    (dict(drops=()), "drops: no waypoint given"),
    (dict(pickups="a1"), "pickups: expected a list"),
    (dict(pickups=["a1", "zz9"]), "pickups: unknown waypoint 'zz9' in world warehouse"),
    (dict(drops=["dock", "dock"]), "drops: waypoint 'dock' listed twice"),
    (dict(pickups=["a1"], drops=["a1"]), "no pair of two different waypoints"),
    (dict(door_share=1.5), "door_share: expected a share from 0 to 1"),
    (dict(pickups=["a1"], drops=["d1"], door_share=0.5), "every pickup-drop pair"),
])
def test_bad_arguments_are_refused_by_name(kwargs, message):
    args = dict(world=WAREHOUSE, rate_per_hour=600, seed=0, pickups=PICKUPS, drops=DROPS,
                duration=600.0)
    args.update(kwargs)
    with pytest.raises(OrderError, match=message):
        order_stream(**args)


def test_a_world_that_is_no_warehouse_has_no_default_sets():
    with pytest.raises(OrderError, match="world open: neither"):
        warehouse_orders(open_world(5, 5, waypoints={"x": (1, 1)}))
