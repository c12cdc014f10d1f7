"""The knowledge base as the dispatcher reads it: a KnowledgeBase (knowledge/protocol.py) over
the client whose state is read once per change. The dispatcher core asks for the state at every
tick; the knowledge base's status/update topic says when it changed, so the state is read again
only then (and after every write through this view)."""
from typing import List, Optional, Sequence, Tuple

import rospy
from rosplan_knowledge_msgs.msg import StatusUpdate

from rosplan_multirobot.knowledge import Update
from rosplan_multirobot.knowledge.base import GoalLiteral
from rosplan_multirobot.pddl import And, State
from rosplan_multirobot.pddl.state import AtomKey
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient


class CachedKnowledgeBase:
    """client's knowledge, its state kept until the knowledge base announces a change; every
    error is the client's (a KnowledgeUnavailable when the knowledge base does not answer)."""

    def __init__(self, client: KnowledgeBaseClient, subscribe: bool = True,
                 write_timeout: Optional[float] = None) -> None:
        """write_timeout: wall seconds an update may take (the client's deadline by default)."""
        self.client = client
        self.write_timeout = write_timeout
        self._state: Optional[State] = None
        if subscribe:
            rospy.Subscriber(client.service("status/update"), StatusUpdate, lambda _: self.invalidate())

    def invalidate(self) -> None:
        self._state = None

    def state(self) -> State:
        state = self._state
        if state is None:
            state = self._state = self.client.state()
        return state

    def facts(self, predicate: str = "") -> List[AtomKey]:
        return self.client.facts(predicate)

    def function_values(self, name: str = "") -> List[Tuple[AtomKey, float]]:
        return self.client.function_values(name)

    def goal_literals(self, predicate: str = "") -> List[GoalLiteral]:
        return self.client.goal_literals(predicate)

    def goal(self) -> And:
        return self.client.goal()

    def instances_of(self, type_name: str = "", include_subtypes: bool = True,
                     include_constants: bool = True) -> List[str]:
        return self.client.instances_of(type_name, include_subtypes, include_constants)

    def metric(self) -> Optional[Tuple[str, str]]:
        return self.client.metric()

    def literals_hold(self, literals: Sequence[GoalLiteral]) -> List[bool]:
        return self.client.literals_hold(literals)

    def apply_all(self, updates: Sequence[Update], timeout: Optional[float] = None) -> None:
        try:
            self.client.apply_all(updates, timeout=self.write_timeout if timeout is None else timeout)
        finally:
            self.invalidate()
