"""Roadmap backend: robots known to the navigator are obstacles where they stand
(RoadmapNavigator.park), a request without a collision-free path fails after exploring the
reserved time window only, and sub-goal reports near a cell border are accepted."""
import os

import pytest
from seed_sims import SIM2

from rosplan_multirobot.nav.navigator import Outcome, PlanRequest
from rosplan_multirobot.nav.roadmap import (
    RoadmapCache,
    RoadmapNavigator,
    TimedPose,
    Trajectory,
    check_trajectories,
)
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORRIDORS = os.path.join(ROOT, "worlds", "corridors.yaml")
SAFETY = 0.46
ROBOT1_FIRST = ["robot1", "robot2", "robot3", "robot4", "robot5", "robot6", "robot7", "robot8"]


@pytest.fixture(scope="module")
def world():
    return load_world(CORRIDORS)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmap_cache")))


def heading(start):
    return 0 if start[0] == 1 else 2


def navigator(world, cache, park=True):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY)
    if park:
        for robot, (start, _) in SIM2.items():
            parked = nav.park_on(robot, start, heading(start))
            assert parked.success, parked.message
    return nav


def test_robot1_alone_first_gives_the_standing_robots_in_its_way_yield_moves(world, cache):
    nav = navigator(world, cache)
    start, goal = SIM2["robot1"]
    answer = nav.plan(PlanRequest("robot1", start, heading(start), goal))
    assert answer.success, answer.message
    assert answer.yields, answer.message
    traj = nav.table.trajectory("robot1")
    for robot in ROBOT1_FIRST[1:]:
        p = world.cell_center(SIM2[robot][0])
        near = traj.min_distance_to_motion(traj.start_time, traj.end_time, p, p) < SAFETY
        # a robot robot1 passes was given a yield move; the others still stand
        assert near == (robot in answer.yields), (robot, answer.message)
        assert nav.table.is_standing(robot) == (robot not in answer.yields)
    for robot, steps in answer.yields.items():
        assert (steps[0].x, steps[0].y) == SIM2[robot][0]
    # every reservation held now, the yield moves and the standings included, is conflict-free
    report = check_trajectories(nav.trajectories(), SAFETY, free=nav.roadmap.free)
    assert report.conflicts == [] and report.wall_violations == []


def test_without_parking_robot3_fails_fast_in_the_robot1_first_order(world, cache):
    nav = navigator(world, cache, park=False)
    for robot in ROBOT1_FIRST[:2]:
        start, goal = SIM2[robot]
        assert nav.plan(PlanRequest(robot, start, heading(start), goal)).success
    start, goal = SIM2["robot3"]
    answer = nav.plan(PlanRequest("robot3", start, heading(start), goal))
    assert answer.outcome is Outcome.BLOCKED and "robot2" in answer.blocking
    # bounded by the reserved time window, not by the 200,000 expansions limit
    assert answer.expansions < 1000


def test_nobody_is_planned_through_a_parked_robot_that_can_be_avoided(world, cache):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY)
    assert nav.park_on("robot2", (5, 1), 0).success
    answer = nav.plan(PlanRequest("robot1", (1, 1), 0, (9, 1)))       # row 1 and 2 are open side by side
    assert answer.success, answer.message
    p = world.cell_center((5, 1))
    traj = nav.table.trajectory("robot1")
    assert traj.min_distance_to_motion(traj.start_time, traj.end_time, p, p) >= SAFETY - 1e-6
    assert "robot2" not in answer.message


def test_a_standing_robot_on_the_goal_is_given_a_yield_move(world, cache):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY, slots={})
    assert nav.park_on("robot3", (1, 4), 0).success
    a7 = nav.plan(PlanRequest("robot7", (9, 5), 2, (1, 4)))
    assert a7.success and list(a7.yields) == ["robot3"], a7.message
    moved = a7.yields["robot3"]
    assert (moved[0].x, moved[0].y) == (1, 4) and (moved[-1].x, moved[-1].y) != (1, 4)
    assert not nav.table.is_standing("robot3")         # its yield move is its path now
    report = check_trajectories(nav.trajectories(), SAFETY, free=nav.roadmap.free)
    assert report.conflicts == []


def test_parking_does_not_hold_back_the_base_time(world, cache):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY)
    assert nav.park_on("robot2", (1, 8), 0).success
    answer = nav.plan(PlanRequest("robot1", (1, 1), 0, (9, 1)))
    mid = answer.steps[len(answer.steps) // 2]
    assert nav.progress("robot1", (mid.x, mid.y), mid.step).ok
    assert nav.base_time == mid.step


def test_park_refuses_bad_places_and_replaces_a_path_at_once(world, cache):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY, robots=["r1", "r2"])
    assert "unknown robot" in nav.park_on("ghost", (1, 1)).message
    assert nav.park_on("r1", (4, 3)).outcome is Outcome.BAD_REQUEST       # a wall
    assert nav.park_on("r1", (1, 1)).success
    assert nav.plan(PlanRequest("r1", (1, 1), 0, (5, 1))).success
    parked = nav.park("r1", (1.2, 0.75, 0.0))         # stopped between cells on its way
    assert parked.success, parked.message
    assert nav.table.is_standing("r1") and nav.table.trajectory("r1").goal == (1.2, 0.75)


def test_a_report_of_a_planned_pose_on_a_cell_border_is_accepted(world, cache):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY)
    # driving east, the pose on x = 1.0 (the border of cells 1 and 2) is planned at 0.62 s: its
    # step is round(0.62 / 0.2) = 3, and at 3 ticks (0.6 s) the robot is still in cell 1
    border_x = world.origin[0] + 2 * world.resolution
    y = world.cell_center((2, 1))[1]
    traj = Trajectory([TimedPose(0.0, border_x - 0.25, y, 0.0),
                       TimedPose(0.62, border_x, y, 0.0),
                       TimedPose(1.24, border_x + 0.25, y, 0.0)])
    nav.table.reserve("robot1", traj)
    reported = world.cell_of(border_x, y)            # the cell steps_of gives that pose
    assert world.cell_of(*traj.position(3 * nav.tick)) != reported
    ok, text = nav.progress("robot1", reported, 3)
    assert ok, text
    ok, text = nav.progress("robot1", (5, 5), 4)
    assert not ok and "not on its reserved path" in text


# One of the orders in which sim2's eight requests reach nav_multirobot (the dispatcher starts
# all eight at once): planned one by one, robot3 finds no way past the others.
UNLUCKY = ["robot2", "robot1", "robot5", "robot6", "robot4", "robot3", "robot8", "robot7"]


def requests(order):
    return [PlanRequest(r, SIM2[r][0], heading(SIM2[r][0]), SIM2[r][1]) for r in order]


def test_planned_one_by_one_an_unlucky_order_leaves_a_robot_without_a_path(world, cache):
    nav = navigator(world, cache)
    nav.complete.enabled = False        # prioritized planning alone
    answers = {r.robot: nav.plan(r) for r in requests(UNLUCKY)}
    failed = [r for r, a in answers.items() if not a.success]
    assert failed and all(answers[r].outcome is Outcome.BLOCKED for r in failed)
    # with the complete search to fall back to, the same order leaves nobody without a path
    nav = navigator(world, cache)
    answers = {r.robot: nav.plan(r) for r in requests(UNLUCKY)}
    assert all(a.success for a in answers.values()), [a.message for a in answers.values()]
    assert check_trajectories(nav.trajectories(), SAFETY).ok


def test_planned_as_a_batch_the_same_order_gives_every_robot_a_path(world, cache):
    nav = navigator(world, cache)
    answers = nav.plan_batch(requests(UNLUCKY))
    assert [a.success for a in answers] == [True] * 8, [a.message for a in answers]
    # answers in request order; the table holds exactly these trajectories, conflict-free
    assert [a.steps[0].pose[:2] == world.cell_center(SIM2[r][0]) for r, a in
            zip(UNLUCKY, answers, strict=True)] == [True] * 8
    trajectories = {r: nav.table.trajectory(r) for r in UNLUCKY}
    assert all(trajectories[r].end_time / nav.tick == pytest.approx(a.arrival_step, abs=0.5)
               for r, a in zip(UNLUCKY, answers, strict=True))
    assert check_trajectories(trajectories, SAFETY).ok


def test_a_batch_keeps_a_bad_request_failing_and_plans_the_rest(world, cache):
    nav = navigator(world, cache)
    batch = requests(["robot1", "robot2"])
    batch.insert(1, PlanRequest("robot3", SIM2["robot3"][0], 0, (0, 0)))   # a wall
    answers = nav.plan_batch(batch)
    assert [a.success for a in answers] == [True, False, True]
    assert "wall" in answers[1].message
    assert nav.table.trajectory("robot3").goal == world.cell_center(SIM2["robot3"][0])


def test_a_batch_plans_the_same_whatever_order_its_requests_arrived_in(world, cache):
    first = navigator(world, cache).plan_batch(requests(UNLUCKY))
    second = navigator(world, cache).plan_batch(requests(sorted(UNLUCKY)))
    by_robot = {r: a.steps for r, a in zip(UNLUCKY, first, strict=True)}
    assert {r: a.steps for r, a in zip(sorted(UNLUCKY), second, strict=True)} == by_robot


WAREHOUSE = os.path.join(ROOT, "worlds", "warehouse.yaml")


def cut_off_later(cache, parks_at):
    """warehouse.yaml, dock door closed: robot a parks at the mouth of the door corridor (9, 6)
    at `parks_at` s (from (12, 6), or standing beside it from the start), so the corridor's
    dead end (9, 5) is cut off from then on; robot c stands far away until 60 s and then moves
    (the reserved time window is long); robot b, in the staging area, asks for (9, 5)."""
    world = load_world(WAREHOUSE)
    nav = RoadmapNavigator(world, cache=cache, robots=["a", "b", "c"], doors_passable=False)
    assert nav.park_on("b", (19, 12), 2).success
    west = 3.14159
    start = 1.0 if parks_at <= 1.0 else parks_at - 5.0
    x0 = 5.25 if parks_at <= 1.0 else 6.25
    nav.table.reserve("a", Trajectory([TimedPose(0.0, x0, 3.25, west),
                                       TimedPose(start, x0, 3.25, west),
                                       TimedPose(parks_at, 4.75, 3.25, west)]))
    nav.table.reserve("c", Trajectory([TimedPose(0.0, 0.75, 7.25, 0.0),
                                       TimedPose(60.0, 0.75, 7.25, 0.0),
                                       TimedPose(61.0, 1.25, 7.25, 0.0)]))
    return nav, nav.plan(PlanRequest("b", (19, 12), 2, (9, 5)))


def test_a_goal_cut_off_before_the_robot_can_get_there_is_refused_without_a_search(cache):
    # a parks at the corridor's mouth after 1 s; b needs ~20 s to get there. Searched, every
    # vertex at every tick up to 61 s was expanded (80 000 expansions) before the refusal
    _, answer = cut_off_later(cache, 1.0)
    assert answer.outcome is Outcome.BLOCKED, answer.message
    assert answer.expansions < 1000, answer.expansions


def test_a_goal_cut_off_only_after_the_robot_gets_there_is_planned(cache):
    # the same, a parking at 30 s: b gets into the corridor first (through the rack aisle at
    # x = 9) and parks at its end
    nav, answer = cut_off_later(cache, 30.0)
    assert answer.success, answer.message
    traj = nav.table.trajectory("b")
    assert traj.end_time < 30.0 and nav.world.cell_of(*traj.goal) == (9, 5)
