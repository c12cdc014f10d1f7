"""A robot that holds a path not yet driven and asks again (issue 26): when its new path is
taken back in the batch (NavigatorCore._finish_batch: a robot standing where it passes has no
yield move), the path it held before comes back -- and may cross paths planned for other
robots in the meantime, around its new one. The reservation table must never hold such a
conflict: after every batch, everything reserved passes the independent checker."""
import random

import pytest

from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.grid.checker import find_conflicts
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.grid.reservations import ReservationConflict, ReservationTable
from rosplan_multirobot.nav.navigator import Outcome, PlanRequest
from rosplan_multirobot.nav.roadmap.reservations import TrajectoryTable
from rosplan_multirobot.nav.roadmap.trajectory import TimedPose, Trajectory


def table_conflicts(nav):
    """What the checker finds in every reservation nav holds (paths, yield moves, standings;
    a standing is a robot parked on each of its cells from its step on)."""
    held = nav.reservations()
    paths, starts = {}, {}
    for robot, cells in held.items():
        if nav.table.reservation(robot).standing:
            for k, (x, y, step) in enumerate(cells):
                paths["%s#%d" % (robot, k)] = [(x, y)]
                starts["%s#%d" % (robot, k)] = step
        else:
            paths[robot] = [(x, y) for x, y, _ in cells]
            starts[robot] = cells[0][2]
    return find_conflicts(paths, starts, is_free=nav.grid.is_free)


def test_a_previous_path_comes_back_only_when_nothing_planned_since_crosses_it():
    # . . . #    r0 (1,2)  r2 (3,2)     # walls
    # # . . .    r3 (1,1)  r1 (2,1)
    # # . . #    r4 (0,0)             (x right, y up; row y=2 on top)
    # found by a randomized probe with the complete search off: in the second batch r3 gets a
    # new path, r1 is planned around it through (2,0), then r3's new path is taken back (r2
    # has no yield move) and its first path, parking on (2,0) at step 4, came back over r1's
    nav = GridNavigator(Grid(4, 3, [(0, 1), (0, 2), (3, 0), (3, 1)]), "heading",
                        robots=["r0", "r1", "r2", "r3", "r4"])
    nav.complete.enabled = False
    for robot, cell, heading in [("r0", (1, 2), 2), ("r1", (2, 1), 0), ("r2", (3, 2), 2),
                                 ("r3", (1, 1), 2), ("r4", (0, 0), 3)]:
        assert nav.park_on(robot, cell, heading).success
    first = nav.plan_batch([PlanRequest("r3", (1, 1), 2, (2, 0)),
                            PlanRequest("r2", (3, 2), 2, (1, 0)),
                            PlanRequest("r4", (0, 0), 3, (2, 1))])
    assert table_conflicts(nav) == []
    assert first[0].success and "r1" in first[2].yields    # r1 yields to (2, 2)
    held_r3 = nav.reservations()["r3"]
    assert nav.progress("r1", (2, 2), 2).ok
    second = nav.plan_batch([PlanRequest("r3", (1, 1), 2, (3, 2)),
                             PlanRequest("r1", (2, 2), 0, (0, 0)),
                             PlanRequest("r2", (3, 2), 2, (1, 0)),
                             PlanRequest("r4", (0, 0), 3, (1, 1))])
    assert table_conflicts(nav) == []
    for answer in second:
        assert answer.outcome in (Outcome.PLANNED, Outcome.BLOCKED)
    if not second[0].success:
        # BLOCKED means nothing changed for r3: it keeps the path it was answered before
        assert nav.reservations()["r3"] == held_r3


def test_the_grid_table_names_what_a_path_taken_out_would_collide_with():
    table = ReservationTable(6)                     # a corridor of cells 0..5
    table.reserve("a", 0, [0, 1, 2, 3])
    taken = table.take("a")
    assert table.conflicts_of("a", taken) == set()
    table.reserve("b", 0, [5, 4, 3, 3, 2])          # through a's goal, parks on its cell 2
    table.reserve("c", 0, [1])                      # parks on a's cell 1 (step 1)
    table.stand("d", [0], 0)                        # a standing is overruled, not a conflict
    assert table.conflicts_of("a", taken) == {"b", "c"}
    table.take("b")
    table.take("c")
    table.reserve("e", 0, [2, 1])                   # swaps cells 1 and 2 with a at step 2
    assert table.conflicts_of("a", taken) == {"e"}
    table.take("e")
    table.reserve("f", 0, [5, 4, 4, 4, 4, 3])       # parks on a's goal, after a's arrival
    assert table.conflicts_of("a", taken) == {"f"}


def test_the_grid_table_refuses_a_parking_where_another_robot_parks_later():
    table = ReservationTable(6)
    table.reserve("a", 0, [0, 1, 2, 3])             # parks on 3 from step 3
    with pytest.raises(ReservationConflict, match="where a parks"):
        table.reserve("b", 0, [5, 4, 3])            # would stand on 3 from step 2, for good
    assert table.reservation("b") is None and table.park_owner[3] == "a"


def test_the_roadmap_table_names_what_a_trajectory_taken_out_would_collide_with():
    table = TrajectoryTable(0.5)
    table.reserve("a", Trajectory([TimedPose(0, 0, 0, 0), TimedPose(4, 4, 0, 0)]))
    taken = table.take("a")
    assert table.conflicting("a", taken[0]) == set()
    table.reserve("b", Trajectory([TimedPose(0, 2, 2, 0), TimedPose(2, 2, 0, 0)]))  # parks on it
    table.reserve("c", Trajectory([TimedPose(0, 0, 3, 0), TimedPose(2, 2, 3, 0)]))  # far away
    table.stand("d", 4, 0, 0, 0)                    # a standing is overruled, not a conflict
    assert table.conflicting("a", taken[0]) == {"b"}


def random_case(rng):
    """A small grid with walls, 3-5 robots on free cells with random headings."""
    w, h = rng.randint(3, 5), rng.randint(2, 4)
    cells = [(x, y) for x in range(w) for y in range(h)]
    rng.shuffle(cells)
    n = rng.randint(3, min(5, len(cells) - 2))
    walls = cells[n:n + rng.randint(0, max(0, len(cells) - n - 2) // 2)]
    return Grid(w, h, walls), {"r%d" % i: (cells[i], rng.randint(0, 3)) for i in range(n)}


def free_cells(grid):
    return [(x, y) for x in range(grid.width) for y in range(grid.height) if grid.is_free((x, y))]


def where(nav, robot):
    """The robot's cell and heading now: where it stands, or the first cell it still holds."""
    res = nav.table.reservation(robot)
    cell = nav.grid.cell_of(res.current_cell)
    return cell, nav._headings.get(robot, 0)


@pytest.mark.parametrize("fallback", [False, True])
def test_no_batch_leaves_conflicting_reservations(fallback):
    """Batches of standing robots and of robots that hold a path not (or partly) driven and ask
    again, progress reports between them; the table is checked after every batch and report."""
    batches = 0
    for seed in range(40):
        rng = random.Random(seed)
        grid, start = random_case(rng)
        robots = sorted(start)
        nav = GridNavigator(grid, "heading" if seed % 2 else "four_connected", robots=robots)
        nav.complete.enabled = fallback
        nav.complete.max_nodes = 300      # a budget in configurations: the same on any machine
        for robot, (cell, heading) in start.items():
            assert nav.park_on(robot, cell, heading).success
        goals = free_cells(grid)
        for _ in range(4):
            asking = rng.sample(robots, rng.randint(1, len(robots)))
            requests = []
            for robot in asking:
                cell, heading = where(nav, robot)
                requests.append(PlanRequest(robot, cell, heading, rng.choice(goals)))
            answers = nav.plan_batch(requests)
            batches += 1
            assert table_conflicts(nav) == [], (seed, requests, [a.message for a in answers])
            for robot in robots:         # some drive a little: a step of their path reported
                res = nav.table.reservation(robot)
                if res.standing or rng.random() < 0.5:
                    continue
                i = min(res.first_kept + rng.randint(1, 3), len(res.cells) - 1)
                step = res.start_step + i
                nav.progress(robot, nav.grid.cell_of(res.cells[i]), step)
    assert batches == 160
