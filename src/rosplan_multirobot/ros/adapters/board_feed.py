"""The plan board of every goto interface in one process, fed once per message.

Each goto follows its path against a board of every robot's path and progress (execution/
sync.py), learnt from /robot_paths, nav's yield moves and /sub_goal_achieved. Alone, a robot's
process keeps one board. A fleet host with a board per robot handled every message once per
robot: at 100 robots each progress report and heartbeat ran 100 callbacks (about 20,000 a
second) and each path was converted 100 times, and the host fell seconds behind its odometry.
The robots of one process share one board instead (a robot's own path on it is never its
blocker), and each message is handled once; a yield move also goes to its robot's own core,
which drives it between actions.
"""
import threading
from typing import Any, Dict, List

import rospy

from rosplan_multirobot.execution.goto import GotoCore
from rosplan_multirobot.execution.sync import PlanBoard
from rosplan_multirobot.msg import RobotPath, SubGoalAchieved
from rosplan_multirobot.ros.convert.path_msgs import steps_from_msg

PATHS_TOPIC = "/robot_paths"
REPORTS_TOPIC = "/sub_goal_achieved"


class BoardFeed:
    _feeds: Dict[str, "BoardFeed"] = {}
    _feeds_lock = threading.Lock()

    @classmethod
    def of_process(cls, yields_topic: str) -> "BoardFeed":
        """This process's feed for nav's yield topic `yields_topic` (created at the first ask)."""
        with cls._feeds_lock:
            feed = cls._feeds.get(yields_topic)
            if feed is None:
                feed = cls._feeds[yields_topic] = cls(yields_topic)
            return feed

    def __init__(self, yields_topic: str) -> None:
        self.yields_topic = yields_topic
        self.board = PlanBoard()
        self.lock = threading.Lock()
        self._cores: Dict[str, GotoCore] = {}
        self._subscribers: List[Any] = []

    def join(self, core: GotoCore) -> None:
        """`core` (built on this feed's board and lock) gets its robot's yield moves; the
        topics are subscribed at the first join."""
        with self._feeds_lock:
            self._cores[core.robot] = core
            if self._subscribers:
                return
            self._subscribers = [
                rospy.Subscriber(PATHS_TOPIC, RobotPath, self._on_path, queue_size=50),
                rospy.Subscriber(self.yields_topic, RobotPath, self._on_yield, queue_size=50),
                rospy.Subscriber(REPORTS_TOPIC, SubGoalAchieved, self._on_report, queue_size=200)]

    def _on_path(self, msg: Any) -> None:
        steps = steps_from_msg(msg.steps)
        with self.lock:
            self.board.set_path(msg.robot_name, steps)

    def _on_report(self, msg: Any) -> None:
        with self.lock:
            self.board.report(msg.robot_name, msg.step, (msg.x, msg.y))

    def _on_yield(self, msg: Any) -> None:
        steps = steps_from_msg(msg.steps)
        with self.lock:
            self.board.set_path(msg.robot_name, steps)     # every robot learns it at once
        core = self._cores.get(msg.robot_name)
        if core is not None:
            core.take_yield(steps, msg.steps, msg.stamp.to_sec())
