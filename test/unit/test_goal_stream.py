"""The goal stream (dispatch/goal_stream.py): orders checked whole before anything is stored,
answered with ids, queued by priority, followed to achieved or failed with the reason."""
import os

import pytest

from rosplan_multirobot.dispatch.goal_stream import GoalRequestError, GoalState, GoalStream
from rosplan_multirobot.pddl import parse_domain
from rosplan_multirobot.pddl.parser import parse_fact

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
with open(os.path.join(ROOT, "domains", "doors", "domain.pddl")) as f:
    DOMAIN = parse_domain(f.read(), "domains/doors/domain.pddl")
OBJECTS = {"robot1": "robot", "robot2": "robot", "wp1": "waypoint", "wp2": "waypoint"}


def check(text):
    atom = parse_fact(text, DOMAIN, OBJECTS, numeric=False)
    return "(%s)" % " ".join(atom.atom)


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def stream(**kw):
    clock = Clock()
    return GoalStream(clock, check, **kw), clock


def test_orders_get_ids_and_wait_by_priority_then_arrival():
    s, _ = stream()
    a = s.add(["(visited wp1)"])
    b = s.add(["(visited wp2)", "( robot_at  robot1 wp2 )"], priority=5)
    c = s.add(["(robot_at robot2 wp1)"], priority=5)
    assert (a.id, b.id, c.id) == (1, 2, 3)
    assert b.facts == ("(visited wp2)", "(robot_at robot1 wp2)")
    assert [o.id for o in s.queued()] == [2, 3, 1]
    assert [o["state"] for o in s.status()] == ["queued"] * 3


@pytest.mark.parametrize("facts,priority,deadline,message", [
    ([], 0, None, "facts: empty"),
    ("(visited wp1)", 0, None, "facts: a list of PDDL atoms, got str"),
    (["(visited wp1)", "(visited wp9)"], 0, None, "facts[1] (visited wp9): "),
    (["(visited wp1)", "(flies robot1)"], 0, None, "facts[1] (flies robot1): "),
    (["(visited wp1)", "(visited  wp1)"], 0, None, "facts[1]: (visited wp1) twice"),
    (["(visited wp1)", 7], 0, None, "facts[1]: a PDDL atom as text, got int"),
    (["(visited wp1)"], 10 ** 9, None, "priority: an integer within"),
    (["(visited wp1)"], 1.5, None, "priority: an integer within"),
    (["(visited wp1)"], 0, float("inf"), "deadline: seconds from now, finite and above 0"),
    (["(visited wp1)"], 0, -3, "deadline: seconds from now, finite and above 0"),
])
def test_a_bad_request_names_what_is_wrong_and_stores_nothing(facts, priority, deadline, message):
    s, _ = stream()
    s.add(["(visited wp2)"])
    with pytest.raises(GoalRequestError) as e:
        s.add(facts, priority, deadline)
    assert message in str(e.value)
    assert [o["id"] for o in s.status()] == [1]
    assert s.add(["(visited wp1)"]).id == 2          # no id was used up


def test_a_flood_of_orders_is_refused_past_max_open():
    s, _ = stream(max_open=2)
    s.add(["(visited wp1)"])
    s.add(["(visited wp2)"])
    with pytest.raises(GoalRequestError, match="2 orders are open already"):
        s.add(["(robot_at robot1 wp1)"])
    s.refresh(lambda fact: fact == "(visited wp1)")     # one achieved: room for one more
    assert s.add(["(robot_at robot1 wp1)"]).id == 3


def test_lifecycle_planned_running_achieved():
    s, clock = stream()
    a = s.add(["(visited wp1)", "(visited wp2)"])
    s.planned([a.id], plan=1)
    assert a.state is GoalState.PLANNED and a.plan == 1 and s.queued() == []
    assert s.running(1) == [a] and a.state is GoalState.RUNNING
    assert s.refresh(lambda fact: fact == "(visited wp1)") == []    # one of two facts
    clock.now = 130.0
    assert s.refresh(lambda fact: True) == [a]
    assert (a.state, a.finished, a.reason) == (GoalState.ACHIEVED, 130.0, "")


def test_a_failed_plan_requeues_its_orders_until_max_attempts():
    s, _ = stream(max_attempts=2)
    a = s.add(["(visited wp1)"])
    other = s.add(["(visited wp2)"])
    for plan in (1, 2):
        s.planned([a.id], plan)
        s.running(plan)
        s.requeue(plan, "robot1 blocked at the door")
    assert other.state is GoalState.QUEUED and other.attempts == 0
    assert a.state is GoalState.FAILED
    assert a.reason == "robot1 blocked at the door (in 2 plans, none achieved it)"


def test_requeued_orders_keep_their_ids_and_the_reason():
    s, _ = stream()
    a = s.add(["(visited wp1)"])
    s.planned([a.id], 4)
    assert s.requeue(4, "action 3 failed") == [a]
    assert (a.id, a.state, a.reason) == (1, GoalState.QUEUED, "action 3 failed")


def test_deadline_passes_before_the_facts_hold():
    s, clock = stream()
    a = s.add(["(visited wp1)"], deadline=30)
    b = s.add(["(visited wp2)"])
    clock.now = 131.0
    assert s.refresh(lambda fact: False) == [a]
    assert a.state is GoalState.FAILED and a.reason == "deadline passed (30.0 s after it came)"
    assert b.state is GoalState.QUEUED


def test_transitions_are_checked_whole_before_any_change():
    s, _ = stream()
    a = s.add(["(visited wp1)"])
    b = s.add(["(visited wp2)"])
    s.planned([b.id], 1)
    with pytest.raises(GoalRequestError, match="goal order 2 is planned, not queued"):
        s.planned([a.id, b.id], 2)
    assert a.state is GoalState.QUEUED and b.plan == 1
    with pytest.raises(GoalRequestError, match="no goal order 9"):
        s.fail([a.id, 9], "no plan")
    assert a.state is GoalState.QUEUED
    s.fail([a.id], "no plan: (visited wp1) is unreachable")
    assert a.state is GoalState.FAILED and a.reason.startswith("no plan")
    with pytest.raises(GoalRequestError, match="goal order 1 is failed"):
        s.fail([a.id], "again")


def test_a_fact_reached_for_an_instant_counts_though_it_no_longer_holds():
    """robot1 reached wp1 for order a and left it at once for order b: a is achieved."""
    s, clock = stream()
    a, b = s.add(["(robot_at robot1 wp1)", "(visited wp2)"]), s.add(["(robot_at robot1 wp2)"])
    s.reach(["(robot_at robot1 wp1)"])
    assert s.refresh(lambda fact: fact == "(visited wp2)") == [a]      # robot1 has left wp1
    assert a.state is GoalState.ACHIEVED and b.state is GoalState.QUEUED
    s.reach(["(robot_at robot1 wp2)"])
    b_closed = s.refresh(lambda fact: False)
    assert b_closed == [b] and b.state is GoalState.ACHIEVED


def test_facts_reached_before_an_order_came_do_not_count_for_it():
    s, clock = stream()
    s.reach(["(visited wp1)"])
    a = s.add(["(visited wp1)"])
    assert s.refresh(lambda fact: False) == [] and a.state is GoalState.QUEUED
