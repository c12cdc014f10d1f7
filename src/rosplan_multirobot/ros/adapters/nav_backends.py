"""nav_multirobot's backends from its parameters: the grid's GridNavigator or, with ~backend
roadmap, the RoadmapNavigator (adapters/nav_roadmap.py), configured with the limits every
backend shares, and the robots of ~robot_starts parked on their start cells."""
from __future__ import annotations

from typing import Any, Callable, Dict, List, Optional, Protocol, Sequence, Tuple

import rospy

from rosplan_multirobot.nav.complete.params import CompleteParams
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import Cell, NavAnswer, Navigator, PlanRequest
from rosplan_multirobot.ros.adapters.nav_roadmap import navigator_from_params as roadmap_from_params
from rosplan_multirobot.world import World


def grid_from_params(world: World, robots: List[str]) -> GridNavigator:
    limit = float(rospy.get_param("~complete_time_limit", 2.0))
    return GridNavigator.from_world(
        world, motion_model=rospy.get_param("~motion_model", "heading"), robots=robots,
        step_duration=float(rospy.get_param("~step_duration", 2.0)),
        doors_passable=bool(rospy.get_param("~doors_passable", True)),
        complete=CompleteParams(enabled=limit > 0, time_limit=max(0.0, limit)))


class StartingNavigator(Navigator, Protocol):
    """A backend as the node uses it: the Navigator contract, a clock and speed limit for the
    progress reports, and parking a robot on its start cell."""

    clock: Optional[Callable[[], float]]
    max_speed: float
    prioritized_time_limit: float
    prioritized_time_per_request: float
    queueing: bool
    late_replans: int

    def park_on(self, robot: str, cell: Cell, heading: int = 0) -> NavAnswer: ...

    def plan_batch_current(self, requests: Sequence[PlanRequest],
                           late_reports: Callable[[], Sequence[Tuple[str, Cell, int]]],
                           attempts: int = 8) -> List[NavAnswer]: ...


BACKENDS: Dict[str, Callable[[World, List[str]], StartingNavigator]] = {
    "grid": grid_from_params, "roadmap": roadmap_from_params}


def known_robots(robots: Any, starts: Any) -> List[str]:
    names = [str(r) for r in (robots or [])]
    if isinstance(starts, dict):
        names += [str(r) for r in starts]
    return sorted(set(names))


def navigator_from_params(world: World, robots: List[str]) -> StartingNavigator:
    """The ~backend's navigator for `robots`, with ~max_speed, the prioritized planning limits
    and ~queue_at_busy_waypoints; ValueError for an unknown backend."""
    backend = rospy.get_param("~backend", "grid")
    if backend not in BACKENDS:
        raise ValueError("~backend %r: expected one of %s" % (backend, ", ".join(BACKENDS)))
    nav = BACKENDS[backend](world, robots)
    # progress reports faster than ~max_speed m/s since the path (or the last report) are
    # refused: a report from the future must not release reservations
    nav.clock = rospy.get_time
    nav.max_speed = float(rospy.get_param("~max_speed", 1.0))
    nav.prioritized_time_limit = max(0.0, float(rospy.get_param("~prioritized_time_limit", 10.0)))
    nav.prioritized_time_per_request = max(0.0, float(rospy.get_param("~prioritized_time_per_request", 0.1)))
    nav.queueing = bool(rospy.get_param("~queue_at_busy_waypoints", False))
    return nav


def start_cell(world: World, where: Any) -> Tuple[int, int]:
    """A ~robot_starts entry's cell: a waypoint name or an [x, y] cell."""
    if isinstance(where, str):
        if where not in world.waypoints:
            raise KeyError("unknown waypoint '%s' of world '%s'" % (where, world.name))
        x, y = world.waypoints[where]
        return (x, y)
    if isinstance(where, (list, tuple)) and len(where) == 2 and all(isinstance(v, int) for v in where):
        return int(where[0]), int(where[1])
    raise ValueError("expected a waypoint name or an [x, y] cell")


def park_robot_starts(nav: StartingNavigator, world: World, starts: Any) -> None:
    """Each robot of ~robot_starts stands on its start cell; a bad entry is logged and skipped."""
    if not isinstance(starts, dict):
        rospy.logerr("nav_multirobot: ~robot_starts must be a dict robot -> waypoint or "
                     "[x, y], got %r: nobody parked", starts)
        return
    for robot, where in sorted(starts.items()):
        try:
            cell = start_cell(world, where)
        except (KeyError, TypeError, ValueError) as e:
            rospy.logerr("nav_multirobot: ~robot_starts[%s] = %r: %s", robot, where, e)
            continue
        answer = nav.park_on(str(robot), cell)
        (rospy.loginfo if answer.success else rospy.logerr)("nav_multirobot: %s", answer.message)
