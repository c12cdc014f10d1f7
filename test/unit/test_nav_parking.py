"""Robots known to the grid planner are obstacles where they stand (GridNavigator.park): on the
seed's simulation 2, request orders that used to fail now succeed, and no path passes through
the start of a robot that has not asked yet unless that start cuts the goal off."""
import os
import random

import pytest
from seed_sims import SIM2

from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.grid.checker import find_conflicts
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import Outcome, PlanRequest
from rosplan_multirobot.world import load_world

WORLD = os.path.join(os.path.dirname(__file__), "..", "..", "worlds", "corridors.yaml")
# (1, 7) is the only way into robot6's goal (1, 8); (1, 4), robot3's start, is robot7's goal
CUTS_THE_GOAL_OFF = {("robot6", "robot4"), ("robot7", "robot3")}


def heading(start):
    return 0 if start[0] < 5 else 2


def parked_planner(model="heading"):
    planner = GridNavigator(Grid.from_world(load_world(WORLD)), motion_model=model)
    for robot, (start, _) in SIM2.items():
        parked = planner.park_on(robot, start, heading(start))
        assert parked.success, parked.message
    return planner


def plan_in_order(planner, order):
    """Plan in `order`; the (planned, waiting) pairs where a path crosses the start of a robot
    that has not asked yet and was given no yield move to get out of the way."""
    outcomes, crossed, yielded = {}, set(), set()
    for i, robot in enumerate(order):
        start, goal = SIM2[robot]
        out = planner.plan(PlanRequest(robot, start, heading(start), goal))
        assert out.success, out.message
        outcomes[robot] = out
        yielded |= set(out.yields)
        waiting = {SIM2[r][0]: r for r in order[i + 1:] if r not in yielded}
        crossed |= {(robot, waiting[(s.x, s.y)]) for s in out.steps if (s.x, s.y) in waiting}
    return outcomes, crossed


def assert_conflict_free(planner, outcomes):
    """Every reservation held now (the paths, the yield moves, the standings) is conflict-free."""
    held = planner.reservations()
    paths = {r: [(x, y) for x, y, _ in cells] for r, cells in held.items()}
    starts = {r: cells[0][2] for r, cells in held.items()}
    assert find_conflicts(paths, starts, is_free=planner.grid.is_free) == []
    for robot in outcomes:
        assert held[robot][-1][:2] == SIM2[robot][1]


ROBOT1_FIRST = ["robot1", "robot2", "robot3", "robot4", "robot5", "robot6", "robot7", "robot8"]


@pytest.mark.parametrize("model", ["heading", "four_connected"])
def test_robot1_robot2_robot3_first_all_arrive_and_nobody_crosses_a_waiting_start(model):
    planner = parked_planner(model)
    outcomes, crossed = plan_in_order(planner, ROBOT1_FIRST)
    assert crossed == set()
    for robot, out in outcomes.items():
        assert (out.steps[-1].x, out.steps[-1].y) == SIM2[robot][1]
    assert_conflict_free(planner, outcomes)


def test_without_parking_the_robot1_first_order_crosses_waiting_starts():
    planner = GridNavigator(Grid.from_world(load_world(WORLD)))
    _, crossed = plan_in_order(planner, ROBOT1_FIRST)
    assert crossed - CUTS_THE_GOAL_OFF


def test_random_orders_all_succeed_crossing_only_starts_that_cut_the_goal_off_or_yield():
    rng = random.Random(7)
    for _ in range(20):
        order = sorted(SIM2)
        rng.shuffle(order)
        planner = parked_planner()
        outcomes, crossed = plan_in_order(planner, order)
        assert crossed <= CUTS_THE_GOAL_OFF, (order, crossed)
        assert_conflict_free(planner, outcomes)


def test_a_parked_robot_holds_its_cell_and_does_not_pin_the_base_time():
    planner = GridNavigator(Grid.from_world(load_world(WORLD)))
    assert planner.park_on("robot2", (3, 1)).success
    out = planner.plan(PlanRequest("robot1", (1, 1), 0, (5, 1)))
    assert out.success and (3, 1) not in [(s.x, s.y) for s in out.steps]
    s = out.steps[3]
    assert planner.progress("robot1", (s.x, s.y), s.step)[0]
    assert planner.base_time == 3
    ok, text = planner.progress("robot2", (3, 1), 0)
    assert not ok and "has no path" in text
    assert planner.reservations()["robot2"] == [(3, 1, 0)]


def test_a_request_from_elsewhere_replaces_the_parking():
    planner = GridNavigator(Grid.from_world(load_world(WORLD)))
    assert planner.park_on("robot2", (3, 1)).success
    out = planner.plan(PlanRequest("robot2", (2, 2), 0, (6, 2)))
    assert out.success, out.message
    assert (out.steps[0].x, out.steps[0].y) == (2, 2)
    # (3, 1) is free again: robot1 may drive through it
    assert planner.table.owner_at(planner.grid.cell_id((3, 1)), 10) is None


def test_a_failed_request_keeps_the_parking():
    planner = GridNavigator(Grid.from_world(load_world(WORLD)))
    assert planner.park_on("robot2", (3, 1)).success
    assert not planner.plan(PlanRequest("robot2", (3, 1), 0, (4, 3))).success     # (4, 3) is a wall
    assert planner.reservations()["robot2"] == [(3, 1, 0)]


def test_park_refuses_bad_places_and_replaces_a_path_at_once():
    planner = GridNavigator(Grid.from_world(load_world(WORLD)), robots=["robot1", "robot2"])
    assert "unknown robot" in planner.park_on("ghost", (1, 1)).message
    assert planner.park_on("robot1", (4, 3)).outcome is Outcome.BAD_REQUEST     # a wall
    assert planner.park_on("robot1", (1, 1)).success
    out = planner.plan(PlanRequest("robot1", (1, 1), 0, (5, 1)))
    assert out.success
    # a robot stops on its way: its path is replaced by a standing where it is, in one step
    s = out.steps[3]
    assert planner.progress("robot1", (s.x, s.y), s.step).ok
    parked = planner.park_on("robot1", (s.x, s.y), 0)
    assert parked.success, parked.message
    assert planner.standing_robots == ["robot1"]
    assert planner.reservations()["robot1"] == [(s.x, s.y, planner.base_time)]
