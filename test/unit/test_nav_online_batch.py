"""Online planner requests (bad input, replacement, doors) and batch planning with recovery."""
import os

from rosplan_multirobot.bench.movingai import read_map, read_scen
from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.grid.batch import BatchAgent, plan_batch
from rosplan_multirobot.nav.grid.checker import check_result_paths
from rosplan_multirobot.nav.grid.motion import make_model
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import PlanRequest
from rosplan_multirobot.world import load_world

WORLDS = os.path.join(os.path.dirname(__file__), "..", "..", "worlds")


def test_unknown_robot_and_unreachable_goal_leave_state_unchanged():
    planner = GridNavigator(Grid(5, 1, [(2, 0)]), "four_connected", robots=["r1"])
    assert "unknown robot" in planner.plan(PlanRequest("r9", (0, 0), 0, (1, 0))).message
    first = planner.plan(PlanRequest("r1", (0, 0), 0, (1, 0)))
    assert first.success
    out = planner.plan(PlanRequest("r1", (1, 0), 0, (4, 0)))
    assert not out.success and "cannot be reached" in out.message
    assert planner.reservations()["r1"][-1][:2] == (1, 0)   # previous path still held


def test_replanning_replaces_previous_reservations():
    planner = GridNavigator(Grid(4, 1, []), "four_connected")
    planner.plan(PlanRequest("r1", (0, 0), 0, (3, 0)))
    planner.plan(PlanRequest("r1", (0, 0), 0, (1, 0)))
    assert [c[:2] for c in planner.reservations()["r1"]] == [(0, 0), (1, 0)]


def test_door_b_opens_a_route_for_simulation1():
    world = load_world(os.path.join(WORLDS, "doors.yaml"))
    wp5, wp8 = world.waypoints["wp5"], world.waypoints["wp8"]
    closed = GridNavigator(Grid.from_world(world), "heading")
    assert "cannot be reached" in closed.plan(PlanRequest("robot2", wp5, 0, wp8)).message
    opened = GridNavigator(Grid.from_world(world, ["b"]), "heading")
    out = opened.plan(PlanRequest("robot2", wp5, 0, wp8))
    assert out.success and (9, 2) in [(s.x, s.y) for s in out.steps]


def test_random_restarts_rescue_a_fixed_order_failure():
    # a one-cell-wide corridor with a pocket: agent 0 parks in the corridor first and walls
    # agent 1 off; planning agent 1 first works
    grid = Grid(4, 2, [(0, 1), (2, 1), (3, 1)])
    model = make_model("four_connected", grid)
    agents = [BatchAgent((1, 1), (2, 0)), BatchAgent((0, 0), (3, 0))]
    fixed = plan_batch(model, agents)
    assert not fixed.success and fixed.failed_agent == 1
    rescued = plan_batch(model, agents, restarts=3, seed=1)
    assert rescued.success and not rescued.first_attempt_success and rescued.order[0] == 1
    assert check_result_paths(rescued.paths, grid.is_free) == []


def test_movingai_readers_and_a_small_benchmark_batch():
    root = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "mapf")
    grid = read_map(os.path.join(root, "random-32-32-10.map"))
    scen = read_scen(os.path.join(root, "random-32-32-10-random-1.scen"))
    assert (grid.width, grid.height) == (32, 32) and len(scen) == 461
    assert scen[0].start == (11, 6) and scen[0].goal == (7, 18)
    model = make_model("four_connected", grid)
    result = plan_batch(model, [BatchAgent(a.start, a.goal) for a in scen[:30]])
    assert result.success
    assert check_result_paths(result.paths, grid.is_free) == []
