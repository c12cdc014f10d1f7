"""The navigation contract (nav/navigator.py) on both backends: one answer type with an outcome,
every request validated before anything changes, every known robot always reserved where it
stands, progress reports the robot cannot have made refused, shared waypoints, yield moves."""
import math
import os

import pytest

from rosplan_multirobot.nav.grid.checker import find_conflicts
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import INT32_MAX, Ack, NavAnswer, Outcome, PlanRequest
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator, check_trajectories
from rosplan_multirobot.world import load_world, open_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORRIDORS = os.path.join(ROOT, "worlds", "corridors.yaml")
SAFETY = 0.46
ROBOTS = ["robot%d" % i for i in range(1, 9)]


@pytest.fixture(scope="module")
def corridors():
    return load_world(CORRIDORS)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmap_cache")))


def make(backend, world, cache, robots=ROBOTS, **kwargs):
    if backend == "grid":
        return GridNavigator.from_world(world, robots=robots, **kwargs)
    return RoadmapNavigator(world, cache=cache, safety_distance=SAFETY, robots=robots, **kwargs)


BACKENDS = ["grid", "roadmap"]


def conflict_free(nav):
    """Every reservation held now (paths, yield moves, standings) is conflict-free."""
    if isinstance(nav, RoadmapNavigator):
        report = check_trajectories(nav.trajectories(), SAFETY, free=nav.roadmap.free)
        return report.conflicts == [] and report.wall_violations == []
    held = nav.reservations()
    paths = {r: [(x, y) for x, y, _ in cells] for r, cells in held.items()
             if not nav.table.reservation(r).standing}
    starts = {r: held[r][0][2] for r in paths}
    standing = {r: cells for r, cells in held.items() if r not in paths}
    for r, cells in standing.items():        # a standing holds each of its cells for good
        for k, (x, y, step) in enumerate(cells):
            paths["%s#%d" % (r, k)] = [(x, y)]
            starts["%s#%d" % (r, k)] = step
    return find_conflicts(paths, starts, is_free=nav.grid.is_free) == []


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_answer_has_an_outcome_and_names_the_robots_in_the_way(backend, corridors, cache):
    nav = make(backend, corridors, cache)
    assert nav.park_on("robot1", (1, 4), 0).success
    answer = nav.plan(PlanRequest("robot2", (1, 3), 0, (9, 4)))
    assert isinstance(answer, NavAnswer) and answer.outcome is Outcome.PLANNED
    assert isinstance(nav.progress("robot2", answer.steps[0].cell, answer.steps[0].step), Ack)
    bad = nav.plan(PlanRequest("robot3", (1, 1), 0, (4, 3)))                # a wall
    assert bad.outcome is Outcome.BAD_REQUEST
    blocked = nav.plan(PlanRequest("robot3", (1, 4), 0, (9, 1)))            # robot1 stands there
    assert blocked.outcome is Outcome.BLOCKED and blocked.blocking == ("robot1",)


@pytest.mark.parametrize("backend", BACKENDS)
def test_unknown_robots_are_refused_and_an_empty_list_serves_nobody(backend, corridors, cache):
    nav = make(backend, corridors, cache, robots=["robot1"])
    answer = nav.plan(PlanRequest("intruder", (1, 1), 0, (9, 1)))
    assert answer.outcome is Outcome.BAD_REQUEST and "unknown robot" in answer.message
    assert nav.park_on("intruder", (1, 1)).outcome is Outcome.BAD_REQUEST
    assert not nav.progress("intruder", (1, 1), 0).ok
    assert nav.reservations() == {}
    nobody = make(backend, corridors, cache, robots=[])
    assert nobody.plan(PlanRequest("robot1", (1, 1), 0, (9, 1))).outcome is Outcome.BAD_REQUEST


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("step", [INT32_MAX, INT32_MAX - 5, 10 ** 6, -7])
def test_a_start_step_out_of_bounds_is_refused_before_anything_is_reserved(backend, step,
                                                                           corridors, cache):
    nav = make(backend, corridors, cache)
    assert nav.park_on("robot1", (1, 1), 0).success
    before = nav.reservations()
    answer = nav.plan(PlanRequest("robot1", (1, 1), 0, (9, 1), step))
    assert answer.outcome is Outcome.BAD_REQUEST and "earliest_start_step" in answer.message
    assert nav.reservations() == before
    # what is reserved is what is answered: a later good request still fits int32
    good = nav.plan(PlanRequest("robot1", (1, 1), 0, (9, 1)))
    assert good.success and good.arrival_step <= INT32_MAX


def test_a_robot_holds_its_cell_until_a_later_start_step(corridors, cache):
    nav = make("grid", corridors, cache)
    assert nav.park_on("robot2", (1, 3), 0).success
    later = nav.plan(PlanRequest("robot2", (1, 3), 0, (1, 5), 20))
    assert later.success and later.steps[0].step == 20
    cell = nav.grid.cell_id((1, 3))
    assert all(nav.table.owner_at(cell, t) == "robot2" for t in range(0, 21))
    other = nav.plan(PlanRequest("robot1", (1, 1), 0, (1, 8)))
    assert other.success
    assert all(s.cell != (1, 3) or s.step > 20 for s in other.steps), other.steps
    assert conflict_free(nav)


def test_a_timed_robot_holds_its_start_until_a_later_start_step(corridors, cache):
    nav = make("roadmap", corridors, cache)
    assert nav.park_on("robot2", (1, 3), 0).success
    later = nav.plan(PlanRequest("robot2", (1, 3), 0, (5, 4), 100))      # 20 s from now
    assert later.success and later.steps[0].step == 100
    other = nav.plan(PlanRequest("robot1", (1, 1), 1, (1, 8)))
    assert other.success, other.message
    p = corridors.cell_center((1, 3))
    traj = nav.table.trajectory("robot1")
    assert traj.min_distance_to_motion(0.0, 20.0, p, p) >= SAFETY - 1e-6
    assert conflict_free(nav)


def corridor_world():
    """One row of free cells, (1, 1) .. (10, 1)."""
    return open_world(12, 3, name="one_row")


def test_a_report_ahead_of_what_the_robot_can_have_reached_is_refused_on_the_grid(cache):
    nav = make("grid", corridor_world(), cache)
    # robot1 runs east along the row first; robot7 follows it through (5, 1) later
    first = nav.plan(PlanRequest("robot1", (2, 1), 0, (8, 1)))
    second = nav.plan(PlanRequest("robot7", (1, 1), 0, (7, 1)))
    assert first.success and second.success
    ahead = next(s for s in second.steps if s.cell == (5, 1))
    ok, text = nav.progress("robot7", ahead.cell, ahead.step)
    assert not ok and "robot1" in text
    held = nav.reservations()["robot7"]
    assert held[0][2] == second.steps[0].step                 # nothing released
    # once robot1 reports having passed, the same report is accepted
    past = next(s for s in first.steps if s.cell == (7, 1))
    assert nav.progress("robot1", past.cell, past.step).ok
    assert nav.progress("robot7", ahead.cell, ahead.step).ok
    assert conflict_free(nav)


def test_a_report_ahead_of_what_the_robot_can_have_reached_is_refused_on_the_roadmap(cache):
    nav = make("roadmap", corridor_world(), cache)
    first = nav.plan(PlanRequest("robot1", (2, 1), 0, (8, 1)))
    second = nav.plan(PlanRequest("robot7", (1, 1), 0, (7, 1)))
    assert first.success and second.success, (first.message, second.message)
    ahead = next(s for s in second.steps if s.cell == (5, 1))
    ok, text = nav.progress("robot7", ahead.cell, ahead.step)
    assert not ok and "robot1" in text
    assert nav.table.trajectory("robot7").start_time == pytest.approx(second.steps[0].step * 0.2)
    past = next(s for s in first.steps if s.cell == (8, 1))
    assert nav.progress("robot1", past.cell, past.step).ok
    assert nav.progress("robot7", ahead.cell, ahead.step).ok


@pytest.mark.parametrize("backend", BACKENDS)
def test_park_replaces_a_path_at_once_and_an_arrival_becomes_a_standing(backend, corridors, cache):
    nav = make(backend, corridors, cache)
    answer = nav.plan(PlanRequest("robot1", (1, 1), 0, (8, 1)))
    assert answer.success
    last = answer.steps[-1]
    assert nav.progress("robot1", last.cell, last.step).ok
    assert nav.standing_robots == ["robot1"]
    # the repeated report of the arrival (a heartbeat) is accepted, nothing changes
    assert nav.progress("robot1", last.cell, last.step).ok
    again = nav.plan(PlanRequest("robot1", (8, 1), 2, (1, 1)))
    assert again.success and nav.standing_robots == []
    x, y = corridors.cell_center(again.steps[2].cell)
    parked = nav.park("robot1", (x, y, math.pi))
    assert parked.success and nav.standing_robots == ["robot1"]
    assert nav.cancel("robot1").ok and nav.standing_robots == ["robot1"]


def test_a_robot_stopped_between_cells_holds_both(corridors, cache):
    nav = make("grid", corridors, cache)
    x, y = corridors.cell_center((4, 1))
    assert nav.park("robot1", (x + 0.2, y, 0.0)).success       # 0.2 m towards (5, 1)
    assert sorted(c[:2] for c in nav.reservations()["robot1"]) == [(4, 1), (5, 1)]
    answer = nav.plan(PlanRequest("robot2", (1, 1), 0, (8, 1)))
    assert answer.success
    assert {(4, 1), (5, 1)}.isdisjoint({s.cell for s in answer.steps})
    assert conflict_free(nav)


def test_a_timed_robot_parked_off_centre_starts_its_next_path_where_it_stands(corridors, cache):
    """Planned from the cell's centre, the others would be let up to the safety distance from
    a point the robot is not at (two robots touched in the warehouse after a stopped drive)."""
    nav = make("roadmap", corridors, cache)
    x, y = corridors.cell_center((4, 1))
    assert nav.park("robot1", (x + 0.2, y, math.pi - 0.05)).success
    answer = nav.plan(PlanRequest("robot1", (4, 1), 2, (1, 1)))
    assert answer.success, answer.message
    first = answer.steps[0].pose
    assert math.hypot(first[0] - (x + 0.2), first[1] - y) < 1e-6
    assert abs(first[2] - (math.pi - 0.05)) < 1e-6
    # a robot following from the east keeps the safety distance from where robot1 really is
    behind = nav.plan(PlanRequest("robot2", (8, 1), 2, (5, 1)))
    assert behind.success, behind.message
    assert conflict_free(nav)
    # parked on the line to the next cell, asking from the cell its odometry gives: where it
    # stands too (in the warehouse, a path from the centre started 0.2 m from the robot and
    # another robot was let past that point into it)
    x, y = corridors.cell_center((2, 1))
    edge = x + corridors.resolution / 2 + 0.01
    assert corridors.cell_of(edge, y) == (3, 1)
    alone = make("roadmap", corridors, cache)
    assert alone.park("robot4", (edge, y, math.pi)).success
    answer = alone.plan(PlanRequest("robot4", (2, 1), 2, (1, 1)))
    assert answer.success, answer.message
    assert math.hypot(answer.steps[0].pose[0] - edge, answer.steps[0].pose[1] - y) < 1e-6
    # parked closer to a wall than the roadmap's margin: from the nearest point it can use
    x, y = corridors.cell_center((6, 2))
    assert nav.park("robot3", (x, y + 0.05, 0.0)).success
    answer = nav.plan(PlanRequest("robot3", (6, 2), 0, (7, 2)))
    assert answer.success, answer.message
    first = answer.steps[0].pose
    assert nav.roadmap.free.point_free(first[0], first[1])
    assert 0.0 < math.hypot(first[0] - x, first[1] - y - 0.05) < 0.05


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_refused_parking_still_holds_the_robot(backend, corridors, cache):
    nav = make(backend, corridors, cache)
    through = nav.plan(PlanRequest("robot1", (1, 1), 0, (8, 1)))
    assert through.success
    on_its_way = through.steps[len(through.steps) // 2].cell
    x, y = corridors.cell_center(on_its_way)
    parked = nav.park("robot2", (x, y, 0.0))
    assert parked.outcome is Outcome.BLOCKED and parked.blocking == ("robot1",)
    assert "robot2" in nav.standing_robots
    # robot1 must replan: its new path avoids where robot2 stands
    again = nav.plan(PlanRequest("robot1", (1, 1), 0, (8, 1)))
    assert again.success, again.message
    assert on_its_way not in {s.cell for s in again.steps} or again.yields


@pytest.mark.parametrize("backend", BACKENDS)
def test_three_robots_sent_to_one_waypoint_all_get_a_slot(backend, corridors, cache):
    nav = make(backend, corridors, cache)
    wp = corridors.waypoints["wp3_5"]
    requests = [PlanRequest("robot1", (1, 4), 0, wp), PlanRequest("robot2", (8, 4), 2, wp),
                PlanRequest("robot3", (8, 5), 2, wp)]
    answers = nav.plan_batch(requests)
    assert [a.outcome for a in answers] == [Outcome.PLANNED] * 3, [a.message for a in answers]
    ends = [a.steps[-1].cell for a in answers]
    slots = {wp, (2, 5), (4, 5), (3, 4)}
    assert len(set(ends)) == 3 and set(ends) <= slots, ends
    assert conflict_free(nav)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_swap_across_the_corridors_succeeds(backend, corridors, cache):
    nav = make(backend, corridors, cache)
    assert nav.park_on("robot1", (1, 4), 0).success and nav.park_on("robot2", (9, 4), 2).success
    answers = nav.plan_batch([PlanRequest("robot1", (1, 4), 0, (9, 4)),
                              PlanRequest("robot2", (9, 4), 2, (1, 4))])
    assert all(a.success for a in answers), [a.message for a in answers]
    assert [a.steps[-1].cell for a in answers] == [(9, 4), (1, 4)]
    assert conflict_free(nav)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_robot_standing_idle_on_a_goal_moves_aside(backend, corridors, cache):
    nav = make(backend, corridors, cache, slots={})
    assert nav.park_on("robot3", (5, 7), 2).success          # at the end of a pocket
    answer = nav.plan(PlanRequest("robot7", (1, 7), 0, (5, 7)))
    assert answer.success, answer.message
    assert list(answer.yields) == ["robot3"]
    moved = answer.yields["robot3"]
    assert moved[0].cell == (5, 7) and moved[-1].cell != (5, 7)
    assert answer.steps[-1].cell == (5, 7)
    assert conflict_free(nav)


@pytest.mark.parametrize("backend", BACKENDS)
def test_two_robots_meeting_head_on_in_an_aisle_both_get_a_path(backend, cache):
    """The roadmap warehouse rostest's deadlock: robot9 and robot10 face each other in the
    cross aisle, each asking to pass the other, every way round blocked by standing robots. Each
    was planned through the other, and the other then had no yield move (it cannot turn and leave
    before a path that starts at once reaches it): both refused, batch after batch."""
    world = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
    walls = {"robot1": (4, 10), "robot2": (8, 10), "robot3": (7, 9), "robot4": (5, 13),
             "robot5": (7, 13)}
    nav = make(backend, world, cache, robots=["robot9", "robot10"] + sorted(walls), slots={})
    for robot, cell in walls.items():
        assert nav.park_on(robot, cell).success
    assert nav.park_on("robot9", (5, 10), 0).success and nav.park_on("robot10", (6, 10), 2).success
    answers = nav.plan_batch([PlanRequest("robot9", (5, 10), 0, (7, 12)),
                              PlanRequest("robot10", (6, 10), 2, (5, 12))])
    assert all(a.success for a in answers), [a.message for a in answers]
    assert [a.steps[-1].cell for a in answers] == [(7, 12), (5, 12)]
    assert (5, 9) in {s.cell for s in answers[0].steps}       # robot9 dodged into aisle b3
    assert answers[1].waited > 0                              # robot10 waited for it
    assert conflict_free(nav)


def test_a_rotation_of_three_robots_in_a_ring_succeeds(cache):
    world = open_world(6, 5, waypoints={"a": (1, 1), "b": (4, 1), "c": (4, 3)})
    for backend in BACKENDS:
        nav = make(backend, world, cache, robots=["r1", "r2", "r3"])
        for r, c in (("r1", (1, 1)), ("r2", (4, 1)), ("r3", (4, 3))):
            assert nav.park_on(r, c).success
        answers = nav.plan_batch([PlanRequest("r1", (1, 1), 0, (4, 1)),
                                  PlanRequest("r2", (4, 1), 1, (4, 3)),
                                  PlanRequest("r3", (4, 3), 2, (1, 1))])
        assert all(a.success for a in answers), (backend, [a.message for a in answers])
        assert conflict_free(nav)


def test_roadmap_start_headings_never_give_times_that_go_back(cache):
    """A south-facing start (heading 3, yaw 3 pi / 2 unwrapped) used to give a turn of
    negative duration: "timed poses go back in time", failing a whole batch."""
    world = open_world(12, 12)
    from rosplan_multirobot.nav.roadmap import FreeSpace, Roadmap, RoadmapParams
    free = FreeSpace.from_world(world, 0.21)
    points = [world.cell_center(c) for c in [(8, 8), (6, 6), (1, 1), (1, 10)]]
    roadmap = Roadmap(points, [(0, 1), (2, 3)], {}, free, RoadmapParams())
    nav = RoadmapNavigator(world, roadmap=roadmap, safety_distance=SAFETY)
    answers = nav.plan_batch([PlanRequest("other", (1, 1), 1, (1, 10)),
                              PlanRequest("r", (8, 8), 3, (6, 6))])
    assert [a.outcome for a in answers] == [Outcome.PLANNED] * 2, [a.message for a in answers]
    times = [p.time for p in nav.table.trajectory("r").poses]
    assert times == sorted(times)


def test_one_failing_request_never_fails_the_batch(corridors, cache, monkeypatch):
    nav = make("roadmap", corridors, cache)
    real = nav._search

    def broken(r, *args, **kwargs):
        if r.robot == "robot2":
            raise ValueError("a planner bug")
        return real(r, *args, **kwargs)

    monkeypatch.setattr(nav, "_search", broken)
    batch = [PlanRequest("robot1", (1, 1), 0, (9, 1)), PlanRequest("robot2", (1, 3), 0, (9, 4)),
             PlanRequest("robot3", (1, 5), 0, (9, 5))]
    nav.complete.enabled = False
    answers = nav.plan_batch(batch)
    assert [a.outcome for a in answers] == [Outcome.PLANNED, Outcome.SEARCH_LIMIT,
                                            Outcome.PLANNED]
    assert "planner failed" in answers[1].message
    # the complete search, which does not use the broken planner, gives robot2 its path
    rescued = make("roadmap", corridors, cache)
    sound = rescued._search

    def broken_again(r, *args, **kwargs):
        if r.robot == "robot2":
            raise ValueError("a planner bug")
        return sound(r, *args, **kwargs)

    monkeypatch.setattr(rescued, "_search", broken_again)
    answers = rescued.plan_batch(batch)
    assert [a.outcome for a in answers] == [Outcome.PLANNED] * 3, [a.message for a in answers]
    assert "complete search" in answers[1].message


def test_closing_and_opening_a_door_changes_the_roadmap_edges(cache):
    doors = load_world(os.path.join(ROOT, "worlds", "doors.yaml"))
    nav = RoadmapNavigator(doors, cache=cache, safety_distance=SAFETY, robots=["robot2"])
    through = PlanRequest("robot2", (8, 2), 0, (10, 2))       # door b at (9, 2), closed
    assert nav.plan(through).outcome is Outcome.DISCONNECTED
    assert nav.set_door("b", True).ok
    answer = nav.plan(through)
    assert answer.success and (9, 2) in {s.cell for s in answer.steps}
    refused = nav.set_door("b", False)                        # robot2 is planned through it
    assert not refused.ok and "robot2" in refused.message
    last = answer.steps[-1]
    assert nav.progress("robot2", last.cell, last.step).ok    # it has passed: it may close
    assert nav.set_door("b", False).ok
    back = nav.plan(PlanRequest("robot2", (10, 2), 2, (8, 2)))
    assert back.outcome is Outcome.DISCONNECTED
    assert not nav.set_door("z", True).ok


def test_the_grid_batch_does_not_depend_on_the_arrival_order(corridors, cache):
    from seed_sims import SIM2
    reqs = [PlanRequest(r, s, 0 if s[0] < 5 else 2, g) for r, (s, g) in SIM2.items()]
    results = []
    for order in (reqs, list(reversed(reqs)), sorted(reqs, key=lambda r: r.goal)):
        nav = make("grid", corridors, cache)
        for r in reqs:
            assert nav.park_on(r.robot, r.start, r.heading).success
        answers = nav.plan_batch(order)
        assert all(a.success for a in answers)
        results.append({r.robot: a.steps for r, a in zip(order, answers, strict=True)})
        assert conflict_free(nav)
    assert results[0] == results[1] == results[2]


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_report_faster_than_the_robot_can_drive_is_refused(backend, cache):
    nav = make(backend, corridor_world(), cache)
    now = [0.0]
    nav.clock = lambda: now[0]
    answer = nav.plan(PlanRequest("robot1", (1, 1), 0, (9, 1)))
    assert answer.success
    far = next(s for s in answer.steps if s.cell == (7, 1))     # 3 m along the row
    now[0] = 0.5
    before = nav.reservations()
    ok, text = nav.progress("robot1", far.cell, far.step)
    assert not ok and "cannot have reached step" in text
    assert nav.reservations() == before                           # nothing released
    now[0] = 4.0                                                   # 3 m in 4 s: possible
    assert nav.progress("robot1", far.cell, far.step).ok
