"""What the dispatcher asks of the world: whether an action's conditions hold.

The dispatcher core reads any KnowledgeBase (knowledge/protocol.py): the ROS knowledge base
through its client (ros/nodes/dispatcher.py) or an offline State (StateKnowledge, the simulator).
"""
from typing import List

from rosplan_multirobot.knowledge.protocol import KnowledgeBase, KnowledgeUnavailable, StateKnowledge
from rosplan_multirobot.pddl import GroundAction, State

# the dispatcher's names for them (its callers import them from here)
__all__ = ["KnowledgeBase", "KnowledgeUnavailable", "StateKnowledge", "start_conditions_hold",
           "start_conditions_unsatisfied"]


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
