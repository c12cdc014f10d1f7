"""ros/adapters/board_feed.py: the goto interfaces of one process share one plan board, fed once
per message; a yield move also reaches its own robot's core."""
from types import SimpleNamespace
from typing import Any, List

import pytest

from rosplan_multirobot.execution.goto import GotoCore, GotoSettings
from rosplan_multirobot.ros.adapters import board_feed
from rosplan_multirobot.ros.adapters.board_feed import BoardFeed


def path_msg(robot: str, cells: List[tuple], stamp: float = 0.0) -> Any:
    steps = [SimpleNamespace(step=i, x=x, y=y, heading=0, move="", time=float(i),
                             pose=SimpleNamespace(x=x + 0.5, y=y + 0.5, theta=0.0))
             for i, (x, y) in enumerate(cells)]
    return SimpleNamespace(robot_name=robot, steps=steps, stamp=SimpleNamespace(to_sec=lambda: stamp))


@pytest.fixture
def feed(monkeypatch: pytest.MonkeyPatch) -> Any:
    subscribed: List[tuple] = []
    monkeypatch.setattr(board_feed.rospy, "Subscriber",
                        lambda topic, _type, callback, queue_size: subscribed.append((topic, callback)))
    monkeypatch.setattr(BoardFeed, "_feeds", {})
    f = BoardFeed.of_process("/nav_multirobot/yields")
    cores = {}
    for robot in ("robot1", "robot2"):
        cores[robot] = GotoCore(robot, None, GotoSettings(None), None, None,  # type: ignore[arg-type]
                                board=f.board, board_lock=f.lock)
        f.join(cores[robot])
    return f, cores, dict(subscribed), len(subscribed)


def test_one_feed_per_process_and_its_topics_subscribed_once(feed: Any) -> None:
    f, cores, topics, count = feed
    assert BoardFeed.of_process("/nav_multirobot/yields") is f
    assert count == 3
    assert set(topics) == {"/robot_paths", "/nav_multirobot/yields", "/sub_goal_achieved"}
    assert all(core.board is f.board for core in cores.values())


def test_a_path_and_a_report_land_on_the_shared_board_once(feed: Any) -> None:
    f, cores, topics, _ = feed
    topics["/robot_paths"](path_msg("robot9", [(1, 1), (2, 1), (3, 1)]))
    topics["/sub_goal_achieved"](SimpleNamespace(robot_name="robot9", step=1, x=2, y=1))
    # both hosted robots see robot9 past (1, 1) and in (2, 1) until it has reached step 2
    assert f.board.blockers("robot1", (1, 1), 5) == []
    assert f.board.blockers("robot1", (2, 1), 5) == [("robot9", 2)]
    assert f.board.blockers("robot2", (2, 1), 5) == [("robot9", 2)]
    # a hosted robot's own path is every other hosted robot's blocker, never its own
    topics["/robot_paths"](path_msg("robot1", [(5, 5), (6, 5)]))
    assert f.board.blockers("robot2", (6, 5), 5) == [("robot1", 2)]
    assert f.board.blockers("robot1", (6, 5), 5) == []


def test_a_yield_move_is_every_robots_to_know_and_its_own_robots_to_drive(feed: Any) -> None:
    f, cores, topics, _ = feed
    topics["/nav_multirobot/yields"](path_msg("robot2", [(4, 4), (4, 5)], stamp=12.5))
    assert f.board.blockers("robot1", (4, 5), 5) == [("robot2", 2)]
    assert cores["robot2"].pending_yield is not None
    assert cores["robot2"].pending_yield.stamp == 12.5
    assert cores["robot1"].pending_yield is None
    # a yield move for a robot of another process only teaches the board
    topics["/nav_multirobot/yields"](path_msg("robot7", [(8, 8), (8, 9)]))
    assert f.board.blockers("robot1", (8, 9), 5) == [("robot7", 2)]
