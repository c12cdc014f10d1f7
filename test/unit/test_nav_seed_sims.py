"""The seed's simulations 2 and 3 on worlds/corridors.yaml through the online planner."""
import os

import pytest
from seed_sims import SIM2, SIM2_ORDER

from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.grid.checker import find_conflicts
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import PlanRequest
from rosplan_multirobot.world import load_world

WORLD = os.path.join(os.path.dirname(__file__), "..", "..", "worlds", "corridors.yaml")


def corridor_planner(model="heading"):
    return GridNavigator(Grid.from_world(load_world(WORLD)), motion_model=model)


def facing_inward(start):
    return 0 if start[0] < 5 else 2


def as_paths(outcomes):
    return ({r: [(s.x, s.y) for s in o.steps] for r, o in outcomes.items()},
            {r: o.steps[0].step for r, o in outcomes.items()})


@pytest.mark.parametrize("model", ["heading", "four_connected"])
def test_simulation2_all_eight_arrive_without_conflicts(model):
    planner = corridor_planner(model)
    outcomes = {}
    for robot in SIM2_ORDER:
        start, goal = SIM2[robot]
        outcomes[robot] = planner.plan(PlanRequest(robot, start, facing_inward(start), goal, 0))
        assert outcomes[robot].success, outcomes[robot].message
    for robot, o in outcomes.items():
        assert (o.steps[0].x, o.steps[0].y) == SIM2[robot][0]
        assert (o.steps[-1].x, o.steps[-1].y) == SIM2[robot][1]
        assert [s.step for s in o.steps] == list(range(0, o.arrival_step + 1))
    paths, starts = as_paths(outcomes)
    grid = planner.grid
    assert find_conflicts(paths, starts, is_free=grid.is_free) == []


def test_simulation3_later_requests_start_at_base_time():
    planner = corridor_planner()
    out = {}
    out["robot1"] = planner.plan(PlanRequest("robot1", (1, 1), 0, (8, 3)))
    out["robot2"] = planner.plan(PlanRequest("robot2", (8, 1), 2, (3, 5)))
    assert out["robot1"].steps[0].step == 0 and out["robot2"].steps[0].step == 0

    def advance_to(step):
        for robot, o in out.items():
            s = o.steps[min(step - o.steps[0].step, len(o.steps) - 1)]
            ok, msg = planner.progress(robot, (s.x, s.y), s.step)
            assert ok, msg

    advance_to(5)
    assert planner.base_time == 5
    out["robot3"] = planner.plan(PlanRequest("robot3", (1, 5), 0, (8, 4)))
    assert out["robot3"].success and out["robot3"].steps[0].step == 5
    advance_to(7)
    assert planner.base_time == 7
    out["robot4"] = planner.plan(PlanRequest("robot4", (5, 7), 2, (2, 1)))
    out["robot5"] = planner.plan(PlanRequest("robot5", (9, 2), 2, (2, 2)))
    for robot in ("robot4", "robot5"):
        assert out[robot].success, out[robot].message
        assert out[robot].steps[0].step == 7
    full = corridor_planner()  # re-check the whole plans, released past included
    paths, starts = as_paths(out)
    assert find_conflicts(paths, starts, is_free=full.grid.is_free) == []
    for robot, goal in (("robot1", (8, 3)), ("robot2", (3, 5)), ("robot3", (8, 4)),
                        ("robot4", (2, 1)), ("robot5", (2, 2))):
        assert (out[robot].steps[-1].x, out[robot].steps[-1].y) == goal
