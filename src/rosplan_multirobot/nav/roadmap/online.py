"""RoadmapNavigator: the request core behind nav_multirobot's plan_path service when the backend is
`roadmap` (no rospy; the ROS glue only translates messages).

Requests speak the grid's language (start and goal cells, a heading 0..3) because PlanPath does;
the answer is timed poses. Step i of an answer is the i-th timed pose, and `step` numbers in
sub_goal_achieved refer to those indices. earliest_start is in seconds on the same time axis
(-1: the base time of the reservations, as for the grid backend). Priority is request order.
All public methods are serialised by one lock, so concurrent service calls are safe.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

from .planner import MotionLimits, RoadmapPlanner
from .reservations import ReservationConflict, TrajectoryTable
from .roadmap import Roadmap, RoadmapCache, RoadmapParams
from .trajectory import Trajectory, wrap_angle

# Move kinds and headings as in msg/PathStep.msg.
FORWARD, TURN_LEFT, TURN_RIGHT, WAIT = 0, 1, 2, 3


@dataclass(frozen=True)
class PathStepData:
    move: int
    step: int
    x: int            # cell of the pose
    y: int
    heading: int      # nearest grid heading, 0 east .. 3 south
    pose: Tuple[float, float, float]
    time: float


@dataclass
class NavAnswer:
    success: bool
    message: str
    steps: List[PathStepData] = field(default_factory=list)
    arrival_step: int = -1
    planning_expansions: int = 0


def heading_of(yaw: float) -> int:
    return int(round(yaw / (math.pi / 2))) % 4


def steps_of(trajectory: Trajectory, world) -> List[PathStepData]:
    out = []
    prev = None
    for i, p in enumerate(trajectory.poses):
        if prev is None:
            move = WAIT
        elif (p.x, p.y) != (prev.x, prev.y):
            move = FORWARD
        elif abs(wrap_angle(p.yaw - prev.yaw)) > 1e-9:
            move = TURN_LEFT if wrap_angle(p.yaw - prev.yaw) > 0 else TURN_RIGHT
        else:
            move = WAIT
        cx, cy = world.cell_of(p.x, p.y)
        out.append(PathStepData(move, i, cx, cy, heading_of(p.yaw), (p.x, p.y, p.yaw), p.time))
        prev = p
    return out


class RoadmapNavigator:
    def __init__(self, world, params: RoadmapParams = RoadmapParams(),
                 limits: MotionLimits = MotionLimits(), safety_distance: Optional[float] = None,
                 cache: Optional[RoadmapCache] = None, roadmap: Optional[Roadmap] = None,
                 heading_bins: int = 1):
        self.world = world
        self.params = params
        # Two discs plus a margin each side for tracking error.
        self.safety_distance = (2 * params.robot_radius + 0.1 if safety_distance is None
                                else safety_distance)
        self.roadmap = roadmap if roadmap is not None else (cache or RoadmapCache()).get(world, params)
        self.planner = RoadmapPlanner(self.roadmap, limits, heading_bins=heading_bins)
        self.table = TrajectoryTable(self.safety_distance)
        # pose times of each robot's last answer: sub_goal_achieved's step indexes these, while
        # the table's trajectory loses its released prefix
        self._answer_times: Dict[str, List[float]] = {}
        self._lock = threading.Lock()

    def plan_path(self, robot: str, start_cell: Tuple[int, int], start_heading: int,
                  goal_cell: Tuple[int, int], earliest_start: float = -1) -> NavAnswer:
        with self._lock:
            w = self.world
            if not robot:
                return NavAnswer(False, "empty robot_name")
            if start_heading not in (0, 1, 2, 3):
                return NavAnswer(False, "start_heading %r: expected 0 (east), 1 (north), 2 (west) "
                                 "or 3 (south)" % (start_heading,))
            for what, cell in (("start", start_cell), ("goal", goal_cell)):
                if not w.in_bounds(cell):
                    return NavAnswer(False, "%s cell %s is off the %dx%d map"
                                     % (what, list(cell), w.width, w.height))
                if cell in w.blocked():
                    return NavAnswer(False, "%s cell %s is a wall or a closed door"
                                     % (what, list(cell)))
            start = w.cell_center(start_cell)
            goal = w.cell_center(goal_cell)
            t0 = self.table.base_time if earliest_start < 0 else max(float(earliest_start),
                                                                      self.table.base_time)
            # A robot that asks again gives up its previous path (as on the grid): plan
            # against the others only.
            result = self.planner.plan(self.table, robot, start, start_heading * math.pi / 2,
                                       goal, t0)
            if not result.success:
                return NavAnswer(False, "robot %s: %s" % (robot, result.reason),
                                 planning_expansions=result.expansions)
            try:
                self.table.reserve(robot, result.trajectory)
            except ReservationConflict as e:   # the planner and the table disagree: a bug
                return NavAnswer(False, str(e), planning_expansions=result.expansions)
            steps = steps_of(result.trajectory, w)
            self._answer_times[robot] = [s.time for s in steps]
            return NavAnswer(True, "planned %d timed poses, arrival at t=%.2f s"
                             % (len(steps), result.trajectory.end_time), steps, len(steps) - 1,
                             result.expansions)

    def sub_goal_achieved(self, robot: str, step: int) -> bool:
        """`robot` reached pose `step` of its current path: release what lies before it."""
        with self._lock:
            times = self._answer_times.get(robot)
            if times is None or self.table.trajectory(robot) is None or step < 0:
                return False
            return self.table.release_before(robot, times[min(step, len(times) - 1)])

    def cancel(self, robot: str) -> bool:
        with self._lock:
            self._answer_times.pop(robot, None)
            return self.table.cancel(robot)

    def trajectories(self) -> Dict[str, Trajectory]:
        with self._lock:
            return {r: self.table.trajectory(r) for r in self.table.robots}
