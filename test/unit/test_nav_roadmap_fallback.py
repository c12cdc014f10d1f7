"""The roadmap backend's fallback to the complete search (nav/roadmap/complete_bridge.py, issue
26): batches prioritized planning leaves without trajectories are planned again by LaCAM on the
world's cells, standing robots included, and every trajectory held afterwards passes the
sampled checker (robots apart by the safety distance, clear of walls)."""
import math

import pytest

from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.complete.params import CompleteParams
from rosplan_multirobot.nav.navigator import Outcome, PlanRequest
from rosplan_multirobot.nav.roadmap import MotionLimits, RoadmapCache, RoadmapNavigator
from rosplan_multirobot.nav.roadmap.checker import check_trajectories
from rosplan_multirobot.nav.roadmap.complete_bridge import (
    PoseMover,
    follow_lag,
    plan_complete_roadmap,
    timed_poses,
)
from rosplan_multirobot.nav.roadmap.reservations import TrajectoryTable
from rosplan_multirobot.nav.roadmap.trajectory import TimedPose, Trajectory
from rosplan_multirobot.world import parse_world

SAFETY = 0.46


def world(rows, waypoints, resolution=0.5):
    return parse_world({"name": "fallback", "resolution": resolution, "origin": [0, 0],
                        "grid": rows, "waypoints": waypoints})


# a one-lane corridor (y = 2) whose only passing place, the pocket under its middle, is taken
POCKET = world(["#######", "#.....#", "###.###", "#######"], {"w": [1, 2], "e": [5, 2], "p": [3, 1]})
# r1 stands at the end of a dead end (1, 1); r0 in its mouth (2, 1) wants r1's cell
DEAD_END = world(["#######", "##.#..#", "#.....#", "#######"], {"end": [1, 1], "mouth": [2, 1]})


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmaps")))


def navigator(w, cache, standing, enabled=True):
    nav = RoadmapNavigator(w, cache=cache, safety_distance=SAFETY, robots=sorted(standing))
    nav.complete.enabled = enabled
    for robot, (cell, heading) in standing.items():
        assert nav.park_on(robot, cell, heading).success
    return nav


def assert_safe(nav):
    report = check_trajectories(nav.trajectories(), SAFETY, free=nav.roadmap.free)
    assert report.ok, (report.conflicts, report.wall_violations)


def test_a_swap_through_a_pocket_a_standing_robot_holds(cache):
    standing = {"a": ((1, 2), 0), "b": ((5, 2), 2), "c": ((3, 1), 1)}
    requests = [PlanRequest("a", (1, 2), 0, (5, 2)), PlanRequest("b", (5, 2), 2, (1, 2))]
    prioritized = navigator(POCKET, cache, standing, enabled=False).plan_batch(requests)
    assert sum(a.success for a in prioritized) < 2, [a.message for a in prioritized]
    nav = navigator(POCKET, cache, standing)
    answers = nav.plan_batch(requests)
    assert [a.outcome for a in answers] == [Outcome.PLANNED] * 2, [a.message for a in answers]
    assert [a.steps[-1].cell for a in answers] == [(5, 2), (1, 2)]
    assert all("complete search over 3 robots" in a.message for a in answers)
    # c left the pocket to let them by: it is told as a yield move, and ends in the pocket
    moves = [a.yields["c"] for a in answers if "c" in a.yields]
    assert moves and moves[0][0].cell == (3, 1) == moves[0][-1].cell
    assert any(s.cell != (3, 1) for s in moves[0])
    assert_safe(nav)
    assert nav.last_complete is not None and nav.last_complete.ok


def test_a_robot_standing_on_the_goal_in_a_dead_end_moves_out(cache):
    standing = {"r0": ((2, 1), 2), "r1": ((1, 1), 0)}
    request = PlanRequest("r0", (2, 1), 2, (1, 1))
    before = navigator(DEAD_END, cache, standing, enabled=False).plan(request)
    assert before.outcome is Outcome.BLOCKED, before.message
    nav = navigator(DEAD_END, cache, standing)
    answer = nav.plan(request)
    assert answer.success, answer.message
    assert answer.steps[-1].cell == (1, 1)
    assert list(answer.yields) == ["r1"]
    assert answer.yields["r1"][0].cell == (1, 1) != answer.yields["r1"][-1].cell
    assert_safe(nav)
    assert nav.standing_robots == []


def test_a_follower_round_a_corner_starts_once_its_leader_has_driven_the_lag():
    centre = lambda c: ((c[0] + 0.5) * 0.5, (c[1] + 0.5) * 0.5)
    limits = MotionLimits()
    # the leader leaves (1, 0) north; the follower enters it from the west; a third robot
    # follows straight behind the follower
    paths = [[(1, 0), (1, 1)], [(0, 0), (1, 0)], [(-1, 0), (0, 0)]]
    poses = [centre(p[0]) + (a,) for p, a in zip(paths, (math.pi / 2, 0.0, 0.0), strict=True)]
    timed = timed_poses(centre, paths, poses, 10.0, limits, follow_lag(0.5, SAFETY))
    drives = [next(p.time for p in seq if (p.x, p.y) != (seq[0].x, seq[0].y)) for seq in timed]
    drive = math.ceil(0.5 / limits.speed / limits.tick - 1e-9) * limits.tick
    starts = [d - drive for d in drives]
    lag = math.ceil(follow_lag(0.5, SAFETY) * drive / limits.tick - 1e-9) * limits.tick
    assert starts[0] == pytest.approx(10.0)
    assert starts[1] == pytest.approx(10.0 + lag) == pytest.approx(starts[2])
    trajectories = {str(i): Trajectory(seq) for i, seq in enumerate(timed)}
    assert check_trajectories(trajectories, SAFETY).ok
    # without the lag the corner follower comes within 0.71 cells of its leader
    eager = timed_poses(centre, paths, poses, 10.0, limits, 0.0)
    close = check_trajectories({str(i): Trajectory(s) for i, s in enumerate(eager)}, SAFETY)
    assert not close.ok and close.min_distance == pytest.approx(0.5 / math.sqrt(2), abs=0.01)


def test_the_search_waits_for_a_robot_on_its_way_through_its_paths():
    grid = Grid(5, 3, [])
    centre = lambda c: ((c[0] + 0.5) * 0.5, (c[1] + 0.5) * 0.5)
    table = TrajectoryTable(SAFETY)
    # d drives the middle row west, through (2, 1) at about t = 2 s, and parks at (0, 1)
    table.reserve("d", Trajectory([TimedPose(0.0, *centre((4, 1)), math.pi),
                                   TimedPose(4.0, *centre((0, 1)), math.pi)]))
    movers = [PoseMover("a", (2, 0), centre((2, 0)) + (math.pi / 2,), ((2, 2),))]
    plan = plan_complete_roadmap(grid, centre, 0.5, table, movers, {}, MotionLimits(),
                                 CompleteParams(), lambda: 0.0)
    assert plan.ok, plan.reason
    assert plan.start_time == pytest.approx(4.0)      # once d has arrived
    traj = plan.trajectories["a"]
    assert traj.start_time == pytest.approx(0.0) and traj.goal == pytest.approx(centre((2, 2)))
    assert check_trajectories({"a": traj, "d": table.trajectory("d")}, SAFETY).ok


def test_cells_narrower_than_the_safety_distance_are_not_searched():
    grid = Grid(4, 1, [])
    centre = lambda c: ((c[0] + 0.5) * 0.4, 0.2)
    movers = [PoseMover("a", (0, 0), (0.2, 0.2, 0.0), ((3, 0),))]
    plan = plan_complete_roadmap(grid, centre, 0.4, TrajectoryTable(SAFETY), movers, {},
                                 MotionLimits(), CompleteParams(), lambda: 0.0)
    assert not plan.ok and "narrower than the safety distance" in plan.reason


def test_a_goal_only_a_parked_robot_outside_the_instance_holds_is_named(cache):
    nav = navigator(DEAD_END, cache, {"r0": ((2, 1), 2), "r1": ((4, 2), 0)})
    # r1 drives into the dead end and parks there for good: r0 cannot end there
    assert nav.plan(PlanRequest("r1", (4, 2), 2, (1, 1))).success
    answer = nav.plan(PlanRequest("r0", (2, 1), 2, (1, 1)))
    assert answer.outcome is Outcome.BLOCKED
    assert "r1" in answer.message
    assert_safe(nav)
