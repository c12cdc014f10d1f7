"""Paths on the wire: the navigator's PathStep -> the PathStep message -> the path executor's
Step, and the navigator's Outcome <-> the PlanPath / ParkRobot outcome codes.

nav_multirobot answers PlanPath and publishes RobotPath with path_step_msg and OUTCOME_CODES;
every goto_waypoint interface reads them back with steps_from_msg and OUTCOMES, so a step and an
outcome mean the same on both sides.
"""
from typing import Any, Dict, List, Sequence

from geometry_msgs.msg import Pose2D

from rosplan_multirobot.execution.sync import Step
from rosplan_multirobot.msg import PathStep
from rosplan_multirobot.nav.navigator import Outcome
from rosplan_multirobot.nav.navigator import PathStep as NavPathStep
from rosplan_multirobot.srv import PlanPathResponse

# ROS messages have no type information: they are Any here.
Msg = Any

OUTCOME_CODES: Dict[Outcome, int] = {Outcome.PLANNED: PlanPathResponse.PLANNED,
                                     Outcome.BAD_REQUEST: PlanPathResponse.BAD_REQUEST,
                                     Outcome.DISCONNECTED: PlanPathResponse.DISCONNECTED,
                                     Outcome.BLOCKED: PlanPathResponse.BLOCKED,
                                     Outcome.SEARCH_LIMIT: PlanPathResponse.SEARCH_LIMIT,
                                     Outcome.QUEUED: PlanPathResponse.QUEUED}
OUTCOMES: Dict[int, Outcome] = {code: outcome for outcome, code in OUTCOME_CODES.items()}


def path_step_msg(step: NavPathStep) -> Msg:
    """PathStep message of one step of a planned path."""
    x, y, yaw = step.pose
    return PathStep(move=step.move, step=step.step, x=step.x, y=step.y, heading=step.heading,
                    pose=Pose2D(x, y, yaw), time=step.time)


def steps_from_msg(steps: Sequence[Msg]) -> List[Step]:
    """The path executor's steps of PathStep messages (their world pose included)."""
    return [Step(s.step, s.x, s.y, s.heading, s.move, s.time, (s.pose.x, s.pose.y, s.pose.theta))
            for s in steps]
