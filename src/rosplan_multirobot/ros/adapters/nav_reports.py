"""The robots' progress reports (SubGoalAchieved) as nav_multirobot takes them: a report for a
robot counts only from the node that asked for the robot's latest path or parking (the
transport's callerid): anyone else's is refused and logged (rate limited), so a spoofed report
cannot release a robot's cells. Reports that arrive while a batch is planned are queued and
handed to the core before anyone is answered (NavigatorCore.plan_batch_current)."""
import re
from collections import deque
from typing import Any, Callable, Deque, Dict, List, Optional, Tuple

import rospy

from rosplan_multirobot.msg import SubGoalAchieved
from rosplan_multirobot.nav.navigator import Cell
from rosplan_multirobot.ros.adapters.log_limit import KeyedThrottle, WarningLimiter


def sender_of(msg: Any) -> Optional[str]:
    """The node that sent a message or a service request (the transport's word for it)."""
    header = getattr(msg, "_connection_header", None) or {}
    sender = header.get("callerid")
    return str(sender) if sender else None


class ProgressReports:
    def __init__(self, progress: Callable[[str, Cell, int], Any], changed: Callable[[], None]) -> None:
        self.progress = progress    # the navigator's progress(robot, cell, step) -> Ack
        self.changed = changed      # the reservations changed (markers)
        # robot -> the node that asked for its latest path or parking: its progress reporter
        self.reporters: Dict[str, str] = {}
        self.report_warnings = WarningLimiter()
        self.refusal_warnings = KeyedThrottle(5.0)
        self.arrived: Deque[SubGoalAchieved] = deque()

    def note_reporter(self, req: Any) -> None:
        sender = sender_of(req)
        if sender and (req.robot_name in self.reporters or len(self.reporters) < 10_000):
            self.reporters[req.robot_name] = sender

    def take_arrived(self) -> List[SubGoalAchieved]:
        taken = []
        while self.arrived:
            taken.append(self.arrived.popleft())
        return taken

    def late_reports(self) -> List[Tuple[str, Cell, int]]:
        """The reports that arrived while a batch was planned, from their robots' reporters
        (called by the core with the node's lock held)."""
        return [(msg.robot_name, (msg.x, msg.y), msg.step) for msg in self.take_arrived()
                if self.from_reporter(msg)]

    def from_reporter(self, msg: Any) -> bool:
        sender, reporter = sender_of(msg), self.reporters.get(msg.robot_name)
        if sender and reporter and sender != reporter:
            self.report_warnings.warn(
                "nav_multirobot: refused sub_goal_achieved for %s (step %s) from %s: its "
                "path was asked for by %s", msg.robot_name, msg.step, sender, reporter)
            return False
        return True

    def apply(self, msg: Any) -> None:
        """One report to the navigator (the node's lock held)."""
        if not self.from_reporter(msg):
            return
        try:
            ack = self.progress(msg.robot_name, (msg.x, msg.y), msg.step)
        except Exception as e:   # a bad message must not take the node down
            rospy.logerr("nav_multirobot: sub_goal_achieved: %s", e)
            return
        if ack.ok:
            rospy.logdebug("nav_multirobot: %s", ack.message)
            self.changed()
        else:
            # a refused report is repeated by the robot's heartbeat, each time with its
            # latest step: one line per robot and kind of refusal every 5 s
            kind = re.sub(r"-?\d+(\.\d+)?", "#", ack.message)[:80]
            self.refusal_warnings.warn((msg.robot_name, kind), "nav_multirobot: %s", ack.message)
