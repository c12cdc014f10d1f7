"""earliest_start_step: a new path starts no earlier than the parked robots' arrivals."""
from rosplan_multirobot.execution.parking import earliest_start_step
from rosplan_multirobot.execution.sync import PlanBoard, Step


def path(first, cells):
    return [Step(first + i, x, y, 0) for i, (x, y) in enumerate(cells)]


def test_no_robot_has_arrived_leaves_the_base_time():
    board = PlanBoard()
    board.set_path("robot2", path(0, [(1, 1), (2, 1), (3, 1)]))
    board.report("robot2", 1, (2, 1))
    assert earliest_start_step(board, "robot1") is None


def test_the_latest_arrival_of_the_parked_robots_counts():
    board = PlanBoard()
    board.set_path("robot2", path(0, [(1, 1), (2, 1)]))          # arrives at step 1
    board.set_path("robot3", path(5, [(8, 5), (8, 4)]))          # arrives at step 6
    board.set_path("robot4", path(0, [(1, 3), (2, 3), (3, 3), (4, 3), (5, 3), (6, 3),
                                       (7, 3), (7, 2), (7, 1), (7, 0)]))   # still driving
    board.report("robot2", 1, (2, 1))
    board.report("robot3", 6, (8, 4))
    board.report("robot4", 4, (5, 3))
    assert earliest_start_step(board, "robot1") == 6


def test_the_requesting_robot_itself_does_not_count():
    board = PlanBoard()
    board.set_path("robot1", path(0, [(1, 1), (2, 1)]))
    board.report("robot1", 1, (2, 1))
    assert earliest_start_step(board, "robot1") is None
