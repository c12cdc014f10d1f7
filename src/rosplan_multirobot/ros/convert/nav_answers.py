"""nav_multirobot's answers on the wire: a NavAnswer as a PlanPath or ParkRobot response, the
reservation table as GetReservations, the reserved paths as RViz markers."""
import colorsys
from typing import Any, List, Mapping, Sequence, Tuple

import rospy
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from rosplan_multirobot.msg import PathStep
from rosplan_multirobot.nav.navigator import NavAnswer, Outcome
from rosplan_multirobot.ros.convert.path_msgs import OUTCOME_CODES, path_step_msg
from rosplan_multirobot.srv import GetReservationsResponse, ParkRobotResponse, PlanPathResponse

Reservations = Mapping[str, Sequence[Tuple[int, int, int]]]    # robot -> (x, y, step) it holds


def plan_path_response(answer: NavAnswer) -> Any:
    """A planned path; a queued robot's path to its waiting place (success false, QUEUED); or
    the refusal with its outcome and the robots in the way."""
    if answer.outcome is Outcome.QUEUED:
        return PlanPathResponse(False, answer.message, [path_step_msg(s) for s in answer.steps],
                                answer.arrival_step, PlanPathResponse.QUEUED, list(answer.blocking))
    if not answer.success:
        return PlanPathResponse(False, answer.message, [], -1, OUTCOME_CODES[answer.outcome],
                                list(answer.blocking))
    return PlanPathResponse(True, answer.message, [path_step_msg(s) for s in answer.steps],
                            answer.arrival_step, PlanPathResponse.PLANNED, [])


def internal_error_response(error: Exception) -> Any:
    return PlanPathResponse(False, "internal error: %s" % error, [], -1, PlanPathResponse.SEARCH_LIMIT, [])


def park_response(answer: NavAnswer) -> Any:
    standing = path_step_msg(answer.steps[0]) if answer.steps else PathStep()
    return ParkRobotResponse(answer.success, answer.message, OUTCOME_CODES[answer.outcome],
                             list(answer.blocking), standing)


def reservations_response(reservations: Reservations, base_time: float) -> Any:
    res = GetReservationsResponse(base_time=base_time)
    for i, (robot, cells) in enumerate(sorted(reservations.items())):
        res.robots.append(robot)
        for x, y, step in cells:
            res.robot_index.append(i)
            res.x.append(x)
            res.y.append(y)
            res.step.append(step)
    return res


def reservation_markers(world: Any, reservations: Reservations, base: float, frame_id: str) -> Any:
    """One line strip per robot through the cells it holds, in its own colour, rising with the
    step so crossing paths show when they cross."""
    arr = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
    ordered: List[Tuple[str, Sequence[Tuple[int, int, int]]]] = sorted(reservations.items())
    for i, (robot, cells) in enumerate(ordered):
        r, g, b = colorsys.hsv_to_rgb(i / max(1, len(ordered)), 0.9, 0.9)
        m = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns=robot, id=i)
        m.header.frame_id = frame_id
        m.header.stamp = rospy.Time.now()
        m.pose.orientation.w = 1.0
        m.scale.x = 0.05
        m.color = ColorRGBA(r, g, b, 1.0)
        for x, y, step in cells:
            cx, cy = world.cell_center((x, y))
            m.points.append(Point(cx, cy, 0.05 * max(0, step - base)))
        if len(m.points) == 1:
            m.points.append(m.points[0])
        arr.markers.append(m)
    return arr
