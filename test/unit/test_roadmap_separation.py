"""Roadmap backend: two robots stopped nearer to each other than the safety distance (a failed
drive in the warehouse's door corridor left one right behind the other) are not stuck for good.
Each may be planned away from the other -- never nearer than it is now -- and the timed-pose
executor lets it leave; a path towards the other robot is still refused."""
import math
import os

import pytest

from rosplan_multirobot.execution.sync import PlanBoard, Step
from rosplan_multirobot.execution.timed_sync import timed_blockers
from rosplan_multirobot.nav.navigator import Outcome, PlanRequest
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAFETY = 0.46
IN_CORRIDOR = (4.67, 2.87, -math.pi / 2)   # cell (9, 5), facing the dock door, off-centre
AT_MOUTH = (4.74, 3.25, -math.pi / 2)      # cell (9, 6), 0.39 m behind it
DOOR_S = (10, 2)
AISLE_WEST = (2, 6)


@pytest.fixture(scope="module")
def world():
    return load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmap_cache")))


def stopped_too_close(world, cache):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY,
                           robots=["robot14", "robot15"], open_doors=["dock_door"])
    nav.park("robot14", IN_CORRIDOR)
    nav.park("robot15", AT_MOUTH)
    assert math.dist(IN_CORRIDOR[:2], AT_MOUTH[:2]) < SAFETY
    return nav


def test_the_front_robot_is_planned_away_from_the_one_stopped_behind_it(world, cache):
    nav = stopped_too_close(world, cache)
    answer = nav.plan(PlanRequest("robot14", (9, 5), 3, DOOR_S))
    assert answer.outcome is Outcome.PLANNED, answer.message
    traj = nav.table.trajectory("robot14")
    behind = AT_MOUTH[:2]
    gap = math.dist((traj.poses[0].x, traj.poses[0].y), behind)
    # it never comes nearer to robot15 than where it starts
    assert traj.min_distance_to_motion(traj.start_time, traj.end_time + 1.0,
                                       behind, behind) >= gap - 1e-3
    assert math.dist(traj.goal, behind) > SAFETY


def test_the_robot_behind_is_planned_away_from_the_front_one(world, cache):
    nav = stopped_too_close(world, cache)
    answer = nav.plan(PlanRequest("robot15", (9, 6), 1, AISLE_WEST))
    assert answer.outcome is Outcome.PLANNED, answer.message
    traj = nav.table.trajectory("robot15")
    front = IN_CORRIDOR[:2]
    gap = math.dist((traj.poses[0].x, traj.poses[0].y), front)
    assert traj.min_distance_to_motion(traj.start_time, traj.end_time + 1.0,
                                       front, front) >= gap - 1e-3


def test_a_path_through_the_robot_stopped_too_close_is_still_refused(world, cache):
    nav = stopped_too_close(world, cache)
    # robot15's only way to the dock is through robot14, which stands in the corridor (and
    # is not asked to move aside here)
    plan = nav.planner.plan(nav.table, "robot15", AT_MOUTH[:2], AT_MOUTH[2],
                            world.cell_center(DOOR_S), nav.table.base_time, (),
                            nav.disabled_edges())
    assert plan.outcome is Outcome.BLOCKED and plan.blocking == {"robot14"}, plan.reason


def step(k, x, y):
    return Step(k, 0, 0, 0, 0, 0.0, (x, y, 0.0))


def test_the_executor_lets_a_robot_leave_one_standing_too_close_but_not_approach_it():
    board = PlanBoard()
    board.paths["robot15"] = [step(0, 4.74, 3.25)]
    board.progress["robot15"] = 0          # reported its only pose: it stands there
    start = step(0, 4.75, 2.80)
    away = timed_blockers(board, "robot14", start, step(5, 4.75, 2.25), SAFETY)
    towards = timed_blockers(board, "robot14", start, step(5, 4.75, 3.00), SAFETY)
    assert away == []
    assert towards == [("robot15", math.inf)]


def test_a_new_goal_behind_the_closed_door_is_not_reached_through_it(world, tmp_path):
    """A point new to the roadmap is linked to what it sees with every door open; its links
    through a closed door count as closed too, from the first request on."""
    nav = RoadmapNavigator(world, cache=RoadmapCache(str(tmp_path)), safety_distance=SAFETY,
                           robots=["robot1"])
    # in front of the door and just behind it, both new to the roadmap: 1 m apart, linked
    # straight through the door
    assert nav.park_on("robot1", (9, 5), 3).success
    answer = nav.plan(PlanRequest("robot1", (9, 5), 3, (9, 3)))
    assert answer.outcome is Outcome.DISCONNECTED, answer.message

