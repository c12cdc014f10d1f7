"""What the dispatcher knows about the world: a view it can ask whether conditions hold.

The same dispatcher core runs against the ROS knowledge base (ros/nodes/dispatcher.py fetches the state
through the KB services) and against an offline State (the simulator), so both implement this.
"""
from typing import List

from rosplan_multirobot.pddl import GroundAction, State


class KnowledgeUnavailable(RuntimeError):
    """The knowledge cannot be read now (the knowledge base does not answer)."""


class KnowledgeView:
    """Interface: `state()` returns the current State (or raises KnowledgeUnavailable)."""

    def state(self) -> State:
        raise NotImplementedError


class StateKnowledge(KnowledgeView):
    """A knowledge view over a State object that someone else (the simulator's executor) updates."""

    def __init__(self, state: State) -> None:
        self._state = state

    def state(self) -> State:
        return self._state


def start_conditions_hold(action: GroundAction, state: State) -> bool:
    """At-start and over-all conditions, as ROSPlan checks them before starting an action.

    Over-all conditions must hold from the instant after the start, so an action whose over-all
    condition is still false (sim1's goto through a door that is still opening) may not start.
    """
    return action.holds("at_start", state) and action.holds("over_all", state)


def start_conditions_unsatisfied(action: GroundAction, state: State) -> List[str]:
    """The false at-start and over-all conditions, each once (a domain may state one in both)."""
    missing = action.unsatisfied("at_start", state) + action.unsatisfied("over_all", state)
    return list(dict.fromkeys(missing))
