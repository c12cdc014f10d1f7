"""Plan dispatch: ROSPlan's four modes, the multirobot supervisor (in plan order, as soon as
it is safe) and a plan-graph mode.

Pure Python (no rospy): the ROS node (ros/nodes/dispatcher.py) and the offline simulator
(simulation.py) drive the same PlanDispatcher.
"""
from .clock import ManualClock
from .dispatcher import CANCELLED, FAILED, RUNNING, SUCCEEDED, FailureKind, PlanDispatcher, PlanOutcome
from .knowledge import StateKnowledge
from .modes import MODES, make_policy
from .plan import PlanItem, Precedence, make_items

__all__ = ["PlanDispatcher", "PlanOutcome", "FailureKind", "PlanItem", "Precedence", "make_items",
           "StateKnowledge", "ManualClock", "MODES", "make_policy", "RUNNING", "SUCCEEDED",
           "FAILED", "CANCELLED"]
