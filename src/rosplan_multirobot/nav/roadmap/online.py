"""RoadmapNavigator: the request core behind nav_multirobot's plan_path service when the backend is
`roadmap` (no rospy; the ROS glue only translates messages).

Its interface mirrors the grid backend's OnlinePlanner (nav/online.py) so the node can hold
either: plan(robot, start cell, heading, goal cell, earliest_start_step), sub_goal_achieved(robot,
cell, step), cancel(robot), reservations(), base_time. Requests speak the grid's language (cells,
a heading 0..3) because PlanPath does; the answer is timed poses. A `step` is a time in planner
ticks (MotionLimits.tick, 0.2 s) on the reservations' time axis: each pose's step is its time in
ticks, earliest_start_step is in ticks (-1: the base time of the reservations), and a
sub_goal_achieved step releases everything before that time. A pose's `time` counts seconds from
the path's first pose, as the grid node's PathStep.time does. Priority is request order.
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
    trajectory: Optional[Trajectory] = None


def heading_of(yaw: float) -> int:
    return int(round(yaw / (math.pi / 2))) % 4


def steps_of(trajectory: Trajectory, world, tick: float) -> List[PathStepData]:
    out = []
    origin = trajectory.start_time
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
        out.append(PathStepData(move, int(round(p.time / tick)), cx, cy, heading_of(p.yaw),
                                (p.x, p.y, p.yaw), p.time - origin))
        prev = p
    return out


class RoadmapNavigator:
    def __init__(self, world, params: RoadmapParams = RoadmapParams(),
                 limits: MotionLimits = MotionLimits(), safety_distance: Optional[float] = None,
                 cache: Optional[RoadmapCache] = None, roadmap: Optional[Roadmap] = None,
                 heading_bins: int = 1, robots: Optional[List[str]] = None,
                 open_doors: Optional[List[str]] = None):
        """open_doors: doors the roadmap may pass (None = the doors' initial states)."""
        self.world = world
        self.robots = set(robots or [])
        self.open_doors = None if open_doors is None else list(open_doors)
        self._blocked = world.blocked(self.open_doors)
        self.params = params
        # Two discs plus a margin each side for tracking error.
        self.safety_distance = (2 * params.robot_radius + 0.1 if safety_distance is None
                                else safety_distance)
        self.roadmap = (roadmap if roadmap is not None else
                        (cache or RoadmapCache()).get(world, params, self.open_doors))
        self.planner = RoadmapPlanner(self.roadmap, limits, heading_bins=heading_bins)
        self.tick = limits.tick
        self.table = TrajectoryTable(self.safety_distance)
        self._lock = threading.Lock()

    @property
    def base_time(self) -> int:
        """The base time of the reservations in ticks (rounded down)."""
        return int(math.floor(self.table.base_time / self.tick + 1e-9))

    def plan(self, robot: str, start_cell: Tuple[int, int], start_heading: int,
             goal_cell: Tuple[int, int], earliest_start_step: int = -1) -> NavAnswer:
        with self._lock:
            w = self.world
            if not robot:
                return NavAnswer(False, "empty robot_name")
            if self.robots and robot not in self.robots:
                return NavAnswer(False, "robot %s: unknown robot (known: %s)"
                                 % (robot, ", ".join(sorted(self.robots))))
            def fail(why: str) -> NavAnswer:
                return NavAnswer(False, "robot %s: %s" % (robot, why))

            if start_heading not in (0, 1, 2, 3):
                return fail("start_heading %r: expected 0 (east), 1 (north), 2 (west) or 3 "
                            "(south)" % (start_heading,))
            for what, cell in (("start", start_cell), ("goal", goal_cell)):
                if not w.in_bounds(cell):
                    return fail("%s cell %s is off the %dx%d map"
                                % (what, list(cell), w.width, w.height))
                if cell in self._blocked:
                    return fail("%s cell %s is a wall or a closed door" % (what, list(cell)))
            start = w.cell_center(start_cell)
            goal = w.cell_center(goal_cell)
            base = self.table.base_time
            t0 = base if earliest_start_step < 0 else max(earliest_start_step * self.tick, base)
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
            steps = steps_of(result.trajectory, w, self.tick)
            return NavAnswer(True, "planned %d timed poses, arrival at t=%.2f s (step %d)"
                             % (len(steps), result.trajectory.end_time, steps[-1].step), steps,
                             steps[-1].step, result.expansions, result.trajectory)

    def sub_goal_achieved(self, robot: str, cell: Optional[Tuple[int, int]],
                          step: int) -> Tuple[bool, str]:
        """`robot` reached `cell` at `step` (ticks) of its current path: release the time before.
        With a cell, it must be where the trajectory is at that step."""
        with self._lock:
            traj = self.table.trajectory(robot)
            if traj is None:
                return False, "robot %s holds no reservations" % robot
            t = step * self.tick
            if not traj.start_time - 1e-6 <= t <= traj.end_time + 1e-6:
                return False, ("robot %s: step %d (t=%.2f s) is outside its reserved path "
                               "(t=%.2f..%.2f s)" % (robot, step, t, traj.start_time, traj.end_time))
            if cell is not None and self.world.cell_of(*traj.position(t)) != tuple(cell):
                return False, ("robot %s: cell %s at step %d is not on its reserved path"
                               % (robot, list(cell), step))
            self.table.release_before(robot, t)
            return True, "robot %s released the time before step %d; base time %d" % (
                robot, step, self.base_time)

    def cancel(self, robot: str) -> bool:
        with self._lock:
            return self.table.cancel(robot)

    def reservations(self) -> Dict[str, List[Tuple[int, int, int]]]:
        """robot -> (x, y, step) of every timed pose still held, the last one its parking cell
        (the grid backend's inspection format, for the ~reservations service and markers)."""
        with self._lock:
            out = {}
            for robot in self.table.robots:
                traj = self.table.trajectory(robot)
                out[robot] = [self.world.cell_of(p.x, p.y) + (int(round(p.time / self.tick)),)
                              for p in traj.poses]
            return out

    def trajectories(self) -> Dict[str, Trajectory]:
        with self._lock:
            return {r: self.table.trajectory(r) for r in self.table.robots}
