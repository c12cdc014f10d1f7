"""A scenario's `orders` section (scenario/order_spec.py), the progress line of a run whose plans
are spliced (scenario/progress.py) and the figures of an order stream (scenario/order_feed.py)."""
import copy
import os

import pytest
import yaml

from rosplan_multirobot.scenario.generate import launch_text, orders_file_text
from rosplan_multirobot.scenario.load import scenario_from_dict
from rosplan_multirobot.scenario.model import ScenarioError
from rosplan_multirobot.scenario.order_feed import OrderRecord, busy_seconds, order_metrics
from rosplan_multirobot.scenario.outcome import makespan
from rosplan_multirobot.scenario.progress import MissionProgress

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEPOT = os.path.join(ROOT, "docs", "examples", "depot")
with open(os.path.join(DEPOT, "orders.yaml")) as f:
    ORDERS = yaml.safe_load(f)


def load(data):
    return scenario_from_dict(data, os.path.join(DEPOT, "orders.yaml"), DEPOT)


def test_the_shipped_order_scenario_draws_its_stream_and_feeds_it_instead_of_a_goal():
    s = load(copy.deepcopy(ORDERS))
    assert s.orders is not None and len(s.orders.orders) >= 3
    assert s.orders.goal_fact(s.orders.orders[0]).startswith("(crate_on crate_order1 ")
    text = launch_text(s, "/tmp/x")
    assert 'type="order_feeder"' in text and 'type="mission_runner"' not in text
    assert '<arg name="splice_goals" default="true"/>' in text
    feed = orders_file_text(s)
    assert '"item": "crate_order1"' in feed and '"item_type": "crate"' in feed
    # the same stream from the same seed
    assert [o.arrival for o in load(copy.deepcopy(ORDERS)).orders.orders] == [o.arrival for o in s.orders.orders]


def test_splice_false_is_the_baseline():
    data = copy.deepcopy(ORDERS)
    data["orders"]["splice"] = False
    assert '<arg name="splice_goals" default="false"/>' in launch_text(load(data), "/tmp/x")


@pytest.mark.parametrize("change, message", [
    (lambda o: o.update(rate_per_hour=-1), "orders: rate_per_hour: expected more than 0"),
    (lambda o: o.update(rate_per_hour=1e9), "at most 36000"),
    (lambda o: o.update(pickups=["nowhere"]), "orders: pickups: unknown waypoint 'nowhere'"),
    (lambda o: o.update(drops=[]), "orders: drops: no waypoint given"),
    (lambda o: o.update(duration=0), "duration: expected more than 0"),
    (lambda o: o.pop("item"), "orders.item: missing"),
    (lambda o: o.update(item={"type": "crate"}), "orders.item: expected"),
    (lambda o: o.update(item={"type": "Crate!", "at": "crate_on"}), "orders.item.type: expected a lower-case"),
    (lambda o: o.update(item={"type": "box", "at": "crate_on"}), "orders.item.type: box is not a type"),
    (lambda o: o.update(item={"type": "crate", "at": "parked"}), "orders.pickups: bay_a:"),
    (lambda o: o.update(splice="yes"), "orders.splice: expected true or false"),
    (lambda o: o.update(colour="red"), "orders: unknown key(s) colour"),
])
def test_a_bad_orders_section_names_the_key(change, message):
    data = copy.deepcopy(ORDERS)
    change(data["orders"])
    with pytest.raises(ScenarioError) as e:
        load(data)
    assert message in str(e.value)


def test_without_orders_an_empty_goal_is_still_refused():
    data = copy.deepcopy(ORDERS)
    del data["orders"]
    with pytest.raises(ScenarioError, match="goals: empty"):
        load(data)


def test_spliced_plans_fold_into_the_running_one_in_the_progress_line():
    p = MissionProgress({})
    p.on_plan(1, [{"action_id": 0, "name": "travel", "params": {"bot": "c1"}}])
    p.on_dispatch(1, 0, "travel", {"bot": "c1"}, 1.0)
    p.on_plan(2, [{"action_id": 0, "name": "travel", "params": {"bot": "c2"}}])   # parsed, then spliced
    p.on_dispatch(1, 1, "travel", {"bot": "c2"}, 2.0)                             # under plan 1's id
    assert p.plans == 1 and p.plan_id == 1 and sorted(p.actions) == [0, 1]
    assert "1 plans spliced in" in p.stage
    p.on_goals([{"id": 1, "state": "achieved"}, {"id": 2, "state": "running"}])
    assert "orders 1/2 achieved, 1 running" in p.line()
    # a replan (its own id dispatched) stays a new plan
    p.on_plan(3, [{"action_id": 0, "name": "travel", "params": {"bot": "c1"}}])
    p.on_dispatch(3, 0, "travel", {"bot": "c1"}, 3.0)
    assert p.plans == 2 and p.plan_id == 3


def test_a_spliced_action_takes_its_shifted_planned_times_from_its_dispatch():
    p = MissionProgress({})
    p.on_plan(1, [{"action_id": 0, "name": "travel", "params": {"bot": "c1"},
                   "dispatch_time": 0.0, "duration": 10.0}])
    p.on_dispatch(1, 0, "travel", {"bot": "c1"}, 1.0, 0.0, 10.0)
    # plan 2 from 0 s on its own; spliced at 12.5 s of plan 1 (its start moved there)
    p.on_plan(2, [{"action_id": 0, "name": "travel", "params": {"bot": "c2"},
                   "dispatch_time": 0.0, "duration": 5.0}])
    p.on_dispatch(1, 1, "travel", {"bot": "c2"}, 13.5, 12.5, 5.0)
    spliced = next(a for a in p.snapshot()["actions"] if a["id"] == 1)
    assert (spliced["plan_id"], spliced["planned_start"], spliced["planned_duration"]) == (1, 12.5, 5.0)
    assert makespan(p.history[-1]) == 17.5
    # an action its plan message listed keeps that message's times
    p.on_plan(3, [{"action_id": 0, "name": "travel", "params": {"bot": "c1"},
                   "dispatch_time": 2.0, "duration": 4.0}])
    p.on_dispatch(3, 0, "travel", {"bot": "c1"}, 20.0, 99.0, 99.0)
    assert (p.actions[0].planned_start, p.actions[0].planned_duration) == (2.0, 4.0)


def test_order_figures():
    records = [OrderRecord("a", 10.0, 10.0, 1, "achieved", 40.0), OrderRecord("b", 20.0, 20.0, 2, "achieved", 80.0),
               OrderRecord("c", 30.0, 30.0, 3, "failed", 50.0, "no plan for it"), OrderRecord("d", 90.0)]
    m = order_metrics(records, 360.0, 2, {"r1": [(0.0, 90.0), (80.0, 180.0)], "r2": []}, window=60.0)
    assert (m["achieved"], m["failed"], m["open"]) == (2, 1, 1)
    assert m["tasks_per_hour"] == 20.0 and m["completion_mean_s"] == 45.0 and m["completion_p95_s"] == 60.0
    assert m["utilisation"] == 0.25          # r1 busy 180 of 360 s, r2 idle
    assert m["failures"] == [{"order": "c", "reason": "no plan for it"}]
    assert m["tasks_per_hour_window"] == 60.0    # a finished by 60 s, b after
    assert busy_seconds({"r": [(-5.0, 5.0), (3.0, 4.0)]}, 0.0, 10.0) == 5.0
