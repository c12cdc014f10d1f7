"""A new path moves its robot only after the latest step the robot reported (grid backend,
Backend.report_floor). The robot's heartbeat re-sends its latest report (cell, step) while it
stands; a yield move that leaves the cell and comes back to it at that step made every board take
the old report as progress on the new move, so the robot behind drove into the cell the yielder
had not left yet (two robots touching at the door of a generated 32-robot warehouse)."""
import math
import os
from itertools import pairwise

from rosplan_multirobot.execution.sync import PlanBoard, Step
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import PlanRequest
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORRIDORS = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
POCKET = (1, 7)          # below the dead end (1, 8)


def first_move(steps):
    return next(s.step for prev, s in pairwise(steps) if s.cell != prev.cell)


def reported_at_pocket(nav=None):
    """robot1 drove into the pocket and reported every step; robot3 drives on elsewhere without
    reporting, so the base time stays 0, behind robot1's reports (robot2 waits beside robot1's
    start on the grid)."""
    if nav is None:
        nav = GridNavigator.from_world(CORRIDORS, robots=["robot1", "robot2", "robot3"])
        assert nav.park_on("robot2", (5, 7), 2).success
    assert nav.park_on("robot1", (4, 7), 2).success
    assert nav.park_on("robot3", (8, 2), 1).success
    assert nav.plan(PlanRequest("robot3", (8, 2), 1, (8, 6))).success
    path = nav.plan(PlanRequest("robot1", (4, 7), 2, POCKET))
    assert path.success, path.message
    for s in path.steps[1:]:
        assert nav.progress("robot1", s.cell, s.step).ok
    return nav, path.steps[-1].step


def test_a_yield_move_starts_after_the_yielders_latest_report():
    nav, last = reported_at_pocket()
    assert nav.base_time < last
    answer = nav.plan(PlanRequest("robot2", (5, 7), 2, (1, 8)))     # through robot1's cell
    assert answer.success, answer.message
    move = answer.yields["robot1"]
    assert all(s.cell == POCKET for s in move if s.step <= last)
    assert first_move(move) > last


def test_a_new_path_starts_after_the_robots_latest_report():
    nav, last = reported_at_pocket()
    assert nav.base_time < last
    answer = nav.plan(PlanRequest("robot1", POCKET, 2, (3, 7)))
    assert answer.success, answer.message
    assert first_move(answer.steps) > last
    # the heartbeat's old report names the start cell at a step of the new path: accepted,
    # and it moves nothing
    assert nav.progress("robot1", POCKET, last).ok


def test_why_on_a_board_an_old_report_on_a_path_back_to_the_cell_lets_the_next_robot_in():
    def steps(cells, first=0):
        return [Step(first + i, x, y, 0) for i, (x, y) in enumerate(cells)]
    board = PlanBoard()
    # out and back, then the old report (POCKET, step 3), which the move has there again: taken
    # as progress, so robot2, planned into POCKET right after robot1 leaves it, would drive in
    # by the plan order alone; the board holds it only because that progress puts robot1 in
    # POCKET after robot2's step (out of plan order), as long as the parked timeout
    board.set_path("robot1", steps([POCKET, (1, 6), (1, 6), POCKET, POCKET]))
    assert board.report("robot1", 3, POCKET)
    assert board.blockers("robot2", POCKET, 1) == [("robot1", math.inf)]
    # the same move after the report (it waits until step 3): robot2 waits for it
    board.set_path("robot1", steps([POCKET] * 4 + [(1, 6), (1, 6), POCKET]))
    assert board.report("robot1", 3, POCKET)
    assert board.blockers("robot2", POCKET, 4) == [("robot1", 4)]


def test_roadmap_a_new_path_starts_after_the_robots_latest_report():
    """The roadmap backend's steps are ticks of time: the same floor, in ticks."""
    from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator
    nav, last = reported_at_pocket(RoadmapNavigator(CORRIDORS, cache=RoadmapCache(), safety_distance=0.46,
                                                    robots=["robot1", "robot3"]))
    assert nav.base_time < last * nav.tick       # reports ahead of the base time
    answer = nav.plan(PlanRequest("robot1", POCKET, 2, (3, 7)))
    assert answer.success, answer.message
    assert first_move(answer.steps) > last, [(s.step, s.cell) for s in answer.steps[:4]]
