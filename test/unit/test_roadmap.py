"""Roadmap backend core: geometry, trajectories, the OMPL roadmap and its cache, the trajectory
table, and prioritized planning on the seed's simulations 2 and 3 (timed poses, no ROS)."""
import math
import os
from itertools import pairwise

import pytest
from seed_sims import SIM2, SIM2_ORDER

from rosplan_multirobot.nav.navigator import Outcome, PlanRequest
from rosplan_multirobot.nav.roadmap import (
    MotionLimits,
    ReservationConflict,
    RoadmapCache,
    RoadmapNavigator,
    RoadmapParams,
    RoadmapPlanner,
    TimedPose,
    Trajectory,
    TrajectoryTable,
    build_roadmap,
    check_trajectories,
)
from rosplan_multirobot.nav.roadmap.geometry import FreeSpace, closest_approach
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORRIDORS = os.path.join(ROOT, "worlds", "corridors.yaml")
SAFETY = 0.46


@pytest.fixture(scope="module")
def world():
    return load_world(CORRIDORS)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmap_cache")))


@pytest.fixture
def navigator(world, cache):
    return RoadmapNavigator(world, cache=cache, safety_distance=SAFETY)


# --- geometry ------------------------------------------------------------------------------
def test_free_space_keeps_the_clearance_from_walls(world):
    free = FreeSpace.from_world(world, 0.21)
    assert free.point_free(*world.cell_center((1, 1)))      # 0.25 m from the walls
    assert not free.point_free(0.65, 0.75)                  # 0.15 m from the west wall
    # from row 1 straight up into the wall block of row 3 at x = 4
    assert not free.segment_free(world.cell_center((4, 2)), world.cell_center((4, 4)))
    assert free.segment_free(world.cell_center((1, 1)), world.cell_center((9, 1)))


def test_closest_approach_of_two_robots_passing_head_on():
    # one along y = 0 eastwards, one along y = 0.3 westwards, 4 m apart, 1 m/s each
    d = closest_approach((0.0, 0.0), (1.0, 0.0), (4.0, 0.3), (-1.0, 0.0), 10.0)
    assert d == pytest.approx(0.3)
    # within 1 s they only get to 2 m apart (in x)
    assert closest_approach((0.0, 0.0), (1.0, 0.0), (4.0, 0.0), (-1.0, 0.0), 1.0) == pytest.approx(2.0)


# --- trajectories ----------------------------------------------------------------------------
def test_trajectory_interpolates_and_parks_for_good():
    t = Trajectory([TimedPose(1.0, 0.0, 0.0, 0.0), TimedPose(3.0, 2.0, 0.0, 0.0)])
    assert t.position(2.0) == pytest.approx((1.0, 0.0))
    assert t.position(100.0) == pytest.approx((2.0, 0.0))
    assert t.length() == pytest.approx(2.0)
    # a robot standing at (2, 0.5) from t = 50 meets the parked robot at 0.5 m
    assert t.min_distance_after(50.0, (2.0, 0.5)) == pytest.approx(0.5)
    # before its first pose the robot stands on it (it holds its start until then)
    assert t.min_distance_to_motion(0.0, 0.5, (0.0, 1.0), (0.1, 1.0)) == pytest.approx(1.0)
    assert t.position(0.0) == pytest.approx((0.0, 0.0))


def test_closed_form_distance_matches_dense_sampling():
    t = Trajectory([TimedPose(0.0, 0.0, 0.0, 0.0), TimedPose(2.0, 2.0, 0.0, 0.0),
                    TimedPose(3.0, 2.0, 0.0, 1.57), TimedPose(5.0, 2.0, 2.0, 1.57)])
    a, b = (3.0, -1.0), (0.0, 2.0)
    closed = t.min_distance_to_motion(0.5, 4.5, a, b)
    sampled = min(math.dist(t.position(0.5 + 4.0 * k / 4000),
                            (a[0] + (b[0] - a[0]) * k / 4000, a[1] + (b[1] - a[1]) * k / 4000))
                  for k in range(4001))
    assert closed == pytest.approx(sampled, abs=1e-3)


# --- roadmap and cache ---------------------------------------------------------------------
def test_roadmap_links_every_waypoint_into_one_component(world, cache):
    rm = cache.get(world)
    labels = rm.components()
    assert {labels[v] for v in rm.waypoints.values()} == {labels[rm.waypoints["wp1_1"]]}
    assert set(rm.waypoints) == set(world.waypoints)
    assert rm.num_vertices == RoadmapParams().milestones + len(world.waypoints)
    for a, b in rm.edges():
        assert rm.free.segment_free(rm.points[a], rm.points[b])


def test_roadmap_is_reproducible_for_a_seed_and_differs_across_seeds(world):
    small = RoadmapParams(milestones=60)
    one, two = build_roadmap(world, small), build_roadmap(world, small)
    other = build_roadmap(world, RoadmapParams(milestones=60, seed=2))
    assert one.points == two.points and one.edges() == two.edges()
    assert one.points != other.points


def test_cache_reads_back_the_same_roadmap_from_file(world, tmp_path):
    params = RoadmapParams(milestones=60)
    first = RoadmapCache(str(tmp_path))
    built = first.get(world, params)
    assert first.hits == {"memory": 0, "file": 0, "built": 1}
    assert first.get(world, params) is built and first.hits["memory"] == 1
    second = RoadmapCache(str(tmp_path))
    loaded = second.get(world, params)
    assert second.hits == {"memory": 0, "file": 1, "built": 0}
    assert loaded.points == built.points and loaded.edges() == built.edges()
    assert loaded.waypoints == built.waypoints
    # other parameters are another key, hence another file
    second.get(world, RoadmapParams(milestones=61))
    assert len(os.listdir(str(tmp_path))) == 2


def test_corrupt_cache_file_is_rebuilt(world, tmp_path):
    params = RoadmapParams(milestones=40)
    built = RoadmapCache(str(tmp_path)).get(world, params)
    (path,) = [os.path.join(str(tmp_path), f) for f in os.listdir(str(tmp_path))]
    with open(path, "w") as f:
        f.write("{not json")
    again = RoadmapCache(str(tmp_path))
    assert again.get(world, params).points == built.points
    assert again.hits["built"] == 1


# --- table ---------------------------------------------------------------------------------
def test_reserving_a_conflicting_trajectory_raises_and_keeps_the_table():
    table = TrajectoryTable(0.5)
    table.reserve("a", Trajectory([TimedPose(0, 0, 0, 0), TimedPose(4, 4, 0, 0)]))
    head_on = Trajectory([TimedPose(0, 4, 0.2, math.pi), TimedPose(4, 0, 0.2, math.pi)])
    with pytest.raises(ReservationConflict, match="comes within 0.200 m of a"):
        table.reserve("b", head_on)
    assert table.robots == ["a"]
    # parking on a's path after a has gone by is fine; parking before it is not
    table.reserve("c", Trajectory([TimedPose(0, 2, 2, 0), TimedPose(3, 2, 0.3, 0)]))
    with pytest.raises(ReservationConflict, match="passes within"):
        table.reserve("d", Trajectory([TimedPose(0, 3, 3, 0), TimedPose(1, 3, 0.3, 0)]))


def test_release_moves_the_base_time_and_an_arrival_becomes_a_standing():
    table = TrajectoryTable(0.5)
    table.reserve("a", Trajectory([TimedPose(0, 0, 0, 0), TimedPose(4, 4, 0, 0)]))
    table.reserve("b", Trajectory([TimedPose(0, 0, 2, 0), TimedPose(2, 2, 2, 0)]))
    assert table.release_before("a", 3.0)
    assert table.trajectory("a").start_time == 3.0
    assert table.trajectory("a").position(3.0) == pytest.approx((3.0, 0.0))
    assert table.trajectory("a").position(0.0) == pytest.approx((3.0, 0.0))   # it is there now
    assert table.base_time == 0.0            # b still holds t = 0
    table.release_before("b", 2.5)           # b arrived: it stands on its goal for good
    assert table.standing_robots == ["b"] and table.arrived_at("b") == 2.0
    assert table.base_time == 3.0            # a standing does not pin the base
    table.release_before("a", 1.0)           # never backwards
    assert table.base_time == 3.0
    taken = table.take("a")
    assert table.robots == ["b"] and table.take("a") is None
    table.restore("a", taken)
    assert sorted(table.robots) == ["a", "b"]


# --- planning ------------------------------------------------------------------------------
def test_single_robot_path_is_free_and_no_faster_than_the_straight_line(world, cache):
    rm = cache.get(world)
    limits = MotionLimits()
    planner = RoadmapPlanner(rm, limits)
    table = TrajectoryTable(SAFETY)
    start, goal = world.cell_center((1, 1)), world.cell_center((9, 8))
    plan = planner.plan(table, "robot1", start, 0.0, goal, 0.0)
    assert plan.success, plan.reason
    traj = plan.trajectory
    assert traj.poses[0].time == 0.0 and (traj.poses[0].x, traj.poses[0].y) == start
    assert traj.goal == goal
    assert traj.end_time >= math.dist(start, goal) / limits.speed
    for a, b in pairwise(traj.poses):
        assert rm.free.segment_free((a.x, a.y), (b.x, b.y))
        if (a.x, a.y) != (b.x, b.y):   # a drive never exceeds the planned speed
            assert math.dist((a.x, a.y), (b.x, b.y)) <= limits.speed * (b.time - a.time) + 1e-9


def plan_sim2(navigator, world):
    answers = {}
    for robot in SIM2_ORDER:
        start, goal = SIM2[robot]
        heading = 0 if start[0] == 1 else 2   # facing the far side
        answers[robot] = navigator.plan(PlanRequest(robot, start, heading, goal))
    return answers


def test_simulation_2_all_eight_arrive_without_conflict(navigator, world):
    answers = plan_sim2(navigator, world)
    for robot, answer in answers.items():
        assert answer.success, answer.message
        last = answer.steps[-1]
        assert (last.x, last.y) == SIM2[robot][1]
        assert answer.steps[0].time == 0.0
    report = check_trajectories(navigator.trajectories(), SAFETY, free=navigator.roadmap.free)
    assert report.conflicts == [] and report.wall_violations == []
    assert report.min_distance >= SAFETY - 1e-6


def test_simulation_3_later_robots_start_at_the_base_time(navigator, world):
    nav = navigator
    first = {"robot1": ((1, 1), (8, 3)), "robot2": ((8, 1), (3, 5))}
    for robot, (s, g) in first.items():
        assert nav.plan(PlanRequest(robot, s, 0, g)).success
    answers = {robot: nav.plan(PlanRequest(robot, s, 0, g)) for robot, (s, g) in first.items()}
    tick = nav.tick
    # at t = 5 s both robots report the last pose they have reached by then
    for robot, answer in answers.items():
        reached = [s for s in answer.steps if s.step * tick <= 5.0][-1]
        ok, text = nav.progress(robot, (reached.x, reached.y), reached.step)
        assert ok, text
    base = nav.base_time
    assert 0 < base <= 5.0 / tick
    a3 = nav.plan(PlanRequest("robot3", (1, 5), 0, (8, 4)))
    assert a3.success, a3.message
    assert a3.steps[0].step == base and a3.steps[0].time == 0.0
    for robot, s, g in (("robot4", (5, 7), (2, 1)), ("robot5", (9, 2), (2, 2))):
        answer = nav.plan(PlanRequest(robot, s, 2, g, earliest_start_step=int(7.0 / tick)))
        assert answer.success, answer.message
        assert answer.steps[0].step == 35
    report = check_trajectories(nav.trajectories(), SAFETY, free=nav.roadmap.free)
    assert report.ok, report.conflicts


def test_sub_goal_off_the_path_is_refused_and_changes_nothing(navigator):
    answer = navigator.plan(PlanRequest("robot1", (1, 1), 0, (9, 1)))
    mid = answer.steps[len(answer.steps) // 2]
    ok, text = navigator.progress("robot1", (5, 5), mid.step)
    assert not ok and "not on its reserved path" in text
    ok, text = navigator.progress("robot1", (9, 1), answer.arrival_step + 100)
    assert not ok and "outside its reserved path" in text
    assert not navigator.progress("ghost", (1, 1), 0).ok
    assert navigator.base_time == 0
    ok, _ = navigator.progress("robot1", (mid.x, mid.y), mid.step)
    assert ok and navigator.base_time == mid.step
    held = navigator.reservations()["robot1"]
    assert held[0][2] == mid.step and held[-1][:2] == (9, 1)


def test_goal_next_to_a_parked_robot_is_refused(navigator):
    assert navigator.plan(PlanRequest("robot1", (1, 1), 0, (5, 1))).success
    answer = navigator.plan(PlanRequest("robot2", (1, 4), 0, (5, 1)))
    assert not answer.success
    assert "where robot1 parks for good" in answer.message


def test_a_robot_parked_in_a_dead_end_blocks_it_until_cancelled(world, cache):
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY)
    nav.planner.max_expansions = 3000
    assert nav.plan(PlanRequest("robot1", (1, 7), 0, (4, 7))).success
    blocked = nav.plan(PlanRequest("robot2", (1, 5), 1, (5, 7)))
    assert not blocked.success and "robot2" in blocked.message
    assert nav.cancel("robot1")
    assert nav.plan(PlanRequest("robot2", (1, 5), 1, (5, 7))).success


def test_bad_requests_get_specific_messages(navigator):
    assert "off the 11x10 map" in navigator.plan(PlanRequest("r", (20, 1), 0, (1, 1))).message
    assert "wall or a closed door" in navigator.plan(PlanRequest("r", (1, 1), 0, (4, 3))).message
    assert "start heading 7" in navigator.plan(PlanRequest("r", (1, 1), 7, (2, 1))).message
    assert navigator.plan(PlanRequest("a", (1, 1), 0, (9, 1))).success
    clash = navigator.plan(PlanRequest("b", (1, 1), 0, (9, 8)))   # where a stands at t = 0
    assert clash.outcome is Outcome.BLOCKED and clash.blocking == ("a",)
    assert navigator.table.robots == ["a"]               # the failed request changed nothing


def test_coarse_filter_never_rejects_a_close_pass():
    """far_from is a shortcut of the planner: it may say "maybe close" too often, never
    "far" when the closed form finds the robots within the distance."""
    import random
    rng = random.Random(4)
    close_cases = 0
    for _ in range(300):
        poses, t = [], 0.0
        x, y = rng.uniform(0, 5), rng.uniform(0, 5)
        for _ in range(rng.randint(1, 6)):
            poses.append(TimedPose(t, x, y, 0.0))
            t += rng.uniform(0.0, 2.5)
            x, y = x + rng.uniform(-1, 1), y + rng.uniform(-1, 1)
        traj = Trajectory(poses)
        t0 = rng.uniform(-1, 12)
        t1 = t0 + rng.uniform(0, 3)
        a = (rng.uniform(0, 5), rng.uniform(0, 5))
        b = (a[0] + rng.uniform(-1, 1), a[1] + rng.uniform(-1, 1))
        close = traj.min_distance_to_motion(t0, t1, a, b) < 0.5
        box = (min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))
        if close:
            close_cases += 1
            assert not traj.far_from(t0, t1, *box, 0.5)
    assert close_cases >= 10   # the sample does exercise close passes


def test_doors_are_passable_only_when_opened(tmp_path):
    doors = load_world(os.path.join(ROOT, "worlds", "doors.yaml"))
    cache = RoadmapCache(str(tmp_path))
    closed = RoadmapNavigator(doors, cache=cache, safety_distance=SAFETY)
    # wp5 (8, 2) -> wp8 (10, 2) goes through door b at (9, 2), closed initially
    answer = closed.plan(PlanRequest("robot2", (8, 2), 0, (10, 2)))
    assert not answer.success and "cannot be reached" in answer.message
    opened = RoadmapNavigator(doors, cache=cache, safety_distance=SAFETY, open_doors=["a", "b"])
    answer = opened.plan(PlanRequest("robot2", (8, 2), 0, (10, 2)))
    assert answer.success, answer.message
    assert closed.plan(PlanRequest("robot1", (9, 2), 0, (8, 2))).message.endswith("is a wall or a closed door")
