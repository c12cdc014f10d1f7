"""Whose feedback counts: an action's end is reported by the interface that accepted it.

Anyone who can reach the master can publish on the feedback topic. Two spoofed
ACTION_SUCCEEDED_TO_GOAL_STATE for a running goto made the dispatcher send the robot's next
action while it was still driving. The transport names every message's publisher (rospy's
``_connection_header['callerid']``, which the publisher cannot choose apart from its node name),
and that is the sender here (the ``interface`` KeyValue of the feedback is the sender's own
word and is not believed).

The rules, per running plan:
- the first ACTION_ENABLED of an action makes its sender the action's interface; an ENABLED
  from another node afterwards is refused;
- an end (succeeded, failed, precondition false) of an accepted action counts only from its
  interface;
- an end of an action nobody has accepted (upstream interfaces may answer without ENABLED; a
  precondition found false is answered at once) is refused from a node known as the interface
  of other robots only (an interface answers ActionRefusals naming its robot for the dispatches
  it does not take, so the dispatcher learns them), and accepted otherwise;
- feedback without a known sender (a message delivered in-process) is judged as before: the
  transport always names the sender of a message that crossed it.
"""
from __future__ import annotations

from typing import Dict, Optional, Set

from ..actions.feedback import ENABLED, ENDS, Feedback

MAX_NODES_PER_ROBOT = 16   # a robot's interfaces, not a flood of names


class FeedbackSources:
    def __init__(self) -> None:
        self.accepted_by: Dict[int, str] = {}          # action id -> its interface (this plan)
        self.robot_nodes: Dict[str, Set[str]] = {}     # robot -> interface nodes seen (all plans)

    def new_plan(self) -> None:
        self.accepted_by = {}

    def note_interface(self, robot: str, node: str) -> None:
        nodes = self.robot_nodes.setdefault(robot, set())
        if len(nodes) < MAX_NODES_PER_ROBOT:
            nodes.add(node)

    def refusal(self, action_id: int, code: Optional[Feedback], sender: Optional[str],
                robot: Optional[str]) -> str:
        """'' when this feedback may count, else why it is refused. robot: the action's
        robot by the plan (None: the action names none)."""
        if not sender or code is None:
            return ""
        owner = self.accepted_by.get(action_id)
        if owner is not None and owner != sender:
            return ("action %d is run by %s, which accepted it; %s is not its interface"
                    % (action_id, owner, sender))
        if owner is None and code in ENDS and robot:
            own = self.robot_nodes.get(robot, set())
            others = sorted(r for r, nodes in self.robot_nodes.items()
                            if r != robot and sender in nodes)
            if others and sender not in own:
                return ("%s is the interface of %s, not of %s (action %d)"
                        % (sender, ", ".join(others), robot, action_id))
        return ""

    def accept(self, action_id: int, code: Optional[Feedback], sender: Optional[str],
               robot: Optional[str]) -> None:
        """Record a feedback that counted: the first ENABLED names the action's interface."""
        if not sender or code != ENABLED:
            return
        self.accepted_by.setdefault(action_id, sender)
        if robot:
            self.note_interface(robot, sender)
