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

Robots known to the planner are obstacles where they stand (the grid backend's rule):
park(robot, cell, heading) puts a robot without a path at its start from the base time on,
until its own first plan replaces that standing. Standing robots that cut a request's goal off
(on it, or in the only way to it) yield at once, the others only when no path avoids them: a
robot that asked later has to get out of the way.
"""
from __future__ import annotations

import copy
import math
import random
import threading
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

from ..priorities import next_order
from .geometry import point_segment_distance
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


@dataclass(frozen=True)
class PlanRequest:
    """One plan_path request, as RoadmapNavigator.plan's arguments."""
    robot: str
    start_cell: Tuple[int, int]
    start_heading: int
    goal_cell: Tuple[int, int]
    earliest_start_step: int = -1


NO_PATH = "no collision-free path"   # the planner's reason when others are in the way


def heading_of(yaw: float) -> int:
    return int(round(yaw / (math.pi / 2))) % 4


def steps_of(trajectory: Trajectory, world, tick: float,
             every_tick: bool = True) -> List[PathStepData]:
    """The trajectory's timed poses as path steps. every_tick: a drive longer than a tick also
    gets a pose at every tick on the way. Robots report each pose they reach and wait for each
    other pose by pose (execution/timed_sync.py); one pose per roadmap edge made that
    coarse enough for three robots to wait on each other in a ring, each for a time the others
    reach only at the end of their long edges."""
    out = []
    origin = trajectory.start_time

    def add(move, x, y, yaw, time):
        cx, cy = world.cell_of(x, y)
        out.append(PathStepData(move, int(round(time / tick)), cx, cy, heading_of(yaw),
                                (x, y, yaw), time - origin))

    prev = None
    for p in trajectory.poses:
        if prev is None:
            move = WAIT
        elif (p.x, p.y) != (prev.x, prev.y):
            move = FORWARD
            if every_tick:
                first = int(round(prev.time / tick)) + 1
                last = int(round(p.time / tick)) - 1
                span = p.time - prev.time
                for k in range(first, last + 1):
                    f = (k * tick - prev.time) / span
                    add(FORWARD, prev.x + f * (p.x - prev.x), prev.y + f * (p.y - prev.y),
                        p.yaw, k * tick)
        elif abs(wrap_angle(p.yaw - prev.yaw)) > 1e-9:
            move = TURN_LEFT if wrap_angle(p.yaw - prev.yaw) > 0 else TURN_RIGHT
        else:
            move = WAIT
        add(move, p.x, p.y, p.yaw, p.time)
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
            return self._plan(robot, start_cell, start_heading, goal_cell, earliest_start_step)

    def plan_batch(self, requests: List[PlanRequest], attempts: int = 8,
                   seed: int = 1) -> List[NavAnswer]:
        """Requests that arrived together, before any of them moves: planned as one batch.
        Prioritized planning fails for the last robots of some orders (those planned before
        fill every way out); in a batch nobody has moved yet and the priorities can change.
        The first order is by shortest roadmap distance to the goal (ties by name), so the
        same requests plan the same whatever order they arrived in: robots that are done
        soon stand aside soon. When a robot finds no path, the batch is planned again from
        the same reservations with that robot first (nav/priorities.py), up to `attempts`
        orders. Answers come in request order; the reservations of the order with the most
        paths are kept."""
        with self._lock:
            if len(requests) <= 1:
                return [self._plan(*self._args(r)) for r in requests]
            before = copy.deepcopy(self.table)
            order = sorted(range(len(requests)),
                           key=lambda i: (self._free_distance(requests[i]), requests[i].robot))
            best = None
            rng = random.Random(seed)
            for attempt in range(max(1, attempts)):
                self.table = copy.deepcopy(before)
                answers = {i: self._plan(*self._args(requests[i])) for i in order}
                solved = sum(a.success for a in answers.values())
                if best is None or solved > best[0]:
                    best = (solved, answers, self.table)
                stuck = [i for i in order if NO_PATH in answers[i].message]
                if not stuck:
                    break
                order = next_order(order, stuck[0], attempt, rng)
            _, answers, self.table = best
            return [answers[i] for i in range(len(requests))]

    def _free_distance(self, r: PlanRequest) -> float:
        """Roadmap distance from the request's start to its goal, nobody else around (inf when
        either is off the roadmap: the request fails anyway)."""
        try:
            start = self.roadmap.attach(self.world.cell_center(r.start_cell))
            goal = self.roadmap.attach(self.world.cell_center(r.goal_cell))
        except ValueError:
            return math.inf
        return self.roadmap.distances_to(goal, [], 0.0)[start]

    @staticmethod
    def _args(r: PlanRequest):
        return r.robot, r.start_cell, r.start_heading, r.goal_cell, r.earliest_start_step

    def _plan(self, robot: str, start_cell: Tuple[int, int], start_heading: int,
              goal_cell: Tuple[int, int], earliest_start_step: int = -1) -> NavAnswer:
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
        # A robot that asks again gives up its previous path or standing (as on the grid):
        # plan against the others only.
        yaw = start_heading * math.pi / 2
        # standing robots yield step by step: the one on the goal at once; then, if no
        # path avoids them, the one whose place alone cuts the goal off once everybody
        # stands still; then those in the way of the shortest path around the parked
        # robots; then all of them
        overruled = {r for r, p in self._standing_points(robot).items()
                     if math.dist(p, goal) < self.safety_distance}
        result = self.planner.plan(self.table, robot, start, yaw, goal, t0, overruled)
        expansions = result.expansions
        for more in (self._cutting_standing, self._standing_in_the_way, self._all_standing):
            if result.success or not result.reason.startswith("no collision-free path"):
                break
            extra = more(robot, start, goal, overruled)
            if not extra:
                continue
            overruled |= extra
            result = self.planner.plan(self.table, robot, start, yaw, goal, t0, overruled)
            expansions += result.expansions
        if not result.success:
            return NavAnswer(False, "robot %s: %s" % (robot, result.reason),
                             planning_expansions=expansions)
        try:
            self.table.reserve(robot, result.trajectory, overruled)
        except ReservationConflict as e:   # the planner and the table disagree: a bug
            return NavAnswer(False, str(e), planning_expansions=expansions)
        steps = steps_of(result.trajectory, w, self.tick)
        msg = "planned %d timed poses, arrival at t=%.2f s (step %d)" % (
            len(steps), result.trajectory.end_time, steps[-1].step)
        crossed = [r for r in sorted(overruled) if self._passes_near(result.trajectory, r)]
        if crossed:
            msg += " (through where %s stand%s without a path: they must leave first)" % (
                ", ".join(crossed), "" if len(crossed) > 1 else "s")
        return NavAnswer(True, msg, steps, steps[-1].step, expansions, result.trajectory)

    def park(self, robot: str, cell: Tuple[int, int], heading: int = 0) -> Tuple[bool, str]:
        """`robot`, which has no path yet, stands on `cell` (facing `heading`): hold its place
        from the base time on until its first plan. A robot that holds a path is left as is."""
        with self._lock:
            if not robot:
                return False, "empty robot name"
            if self.robots and robot not in self.robots:
                return False, "robot %s: unknown robot (known: %s)" % (
                    robot, ", ".join(sorted(self.robots)))
            if not self.world.in_bounds(cell) or cell in self._blocked:
                return False, "robot %s: start cell %s is off the map, a wall or a closed door" % (
                    robot, list(cell))
            if self.table.trajectory(robot) is not None and not self.table.is_standing(robot):
                return False, "robot %s already holds a path: not parked at %s" % (robot, list(cell))
            x, y = self.world.cell_center(cell)
            try:
                self.table.stand(robot, x, y, heading * math.pi / 2, self.table.base_time)
            except ReservationConflict as e:
                return False, str(e)
            return True, "robot %s stands at %s from t=%.2f s until it plans" % (
                robot, list(cell), self.table.base_time)

    def _standing_points(self, robot: str) -> Dict[str, Tuple[float, float]]:
        return {r: self.table.trajectory(r).goal for r in self.table.standing_robots if r != robot}

    def _cutting_standing(self, robot: str, start, goal, overruled) -> set:
        """The one robot standing without a path whose place alone cuts the goal off from the
        start once every other robot stands still (parked or standing); empty if none."""
        standing = {r: p for r, p in self._standing_points(robot).items() if r not in overruled}
        parked = [t.goal for r, t in self.table.others(robot, overruled) if r not in standing]
        try:
            s, g = self.roadmap.attach(start), self.roadmap.attach(goal)
        except ValueError:
            return set()
        clearance = self.safety_distance - 1e-9

        def reachable(still) -> bool:
            return not math.isinf(self.roadmap.distances_to(g, parked + still, clearance)[s])

        if reachable(list(standing.values())):
            return set()
        for r in sorted(standing):
            if reachable([p for q, p in standing.items() if q != r]):
                return {r}
        return set()

    def _standing_in_the_way(self, robot: str, start, goal, overruled) -> set:
        """Robots standing without a path near the shortest roadmap path that keeps clear of
        the parked robots (where a robot that cannot avoid them all would naturally go)."""
        standing = {r: p for r, p in self._standing_points(robot).items() if r not in overruled}
        parked = [t.goal for r, t in self.table.others(robot, overruled) if r not in standing]
        try:
            v, g = self.roadmap.attach(start), self.roadmap.attach(goal)
        except ValueError:
            return set()
        dist = self.roadmap.distances_to(g, parked, self.safety_distance - 1e-9)
        if math.isinf(dist[v]):
            return set()
        points, near = self.roadmap.points, set()
        while dist[v] > 0:
            w = next(w for w, length in self.roadmap.adjacency[v].items()
                     if abs(dist[w] + length - dist[v]) < 1e-9)
            (ax, ay), (bx, by) = points[v], points[w]
            near |= {r for r, (px, py) in standing.items()
                     if point_segment_distance(px, py, ax, ay, bx, by) < self.safety_distance}
            v = w
        return near

    def _all_standing(self, robot: str, start, goal, overruled) -> set:
        return set(self.table.standing_robots) - overruled - {robot}

    def _passes_near(self, trajectory: Trajectory, robot: str) -> bool:
        p = self.table.trajectory(robot).goal
        return trajectory.min_distance_to_motion(trajectory.start_time, trajectory.end_time,
                                                 p, p) < self.safety_distance

    def sub_goal_achieved(self, robot: str, cell: Optional[Tuple[int, int]],
                          step: int) -> Tuple[bool, str]:
        """`robot` reached `cell` at `step` (ticks) of its current path: release the time before.
        With a cell, it must be where the trajectory is at that step."""
        with self._lock:
            traj = self.table.trajectory(robot)
            if traj is None:
                return False, "robot %s holds no reservations" % robot
            if self.table.is_standing(robot):
                return False, "robot %s has no path yet (it stands at its start)" % robot
            t = step * self.tick
            # a step is a pose's time rounded to ticks: allow half a tick either way
            slack = self.tick / 2 + 1e-6
            if not traj.start_time - slack <= t <= traj.end_time + slack:
                return False, ("robot %s: step %d (t=%.2f s) is outside its reserved path "
                               "(t=%.2f..%.2f s)" % (robot, step, t, traj.start_time, traj.end_time))
            if cell is not None and not self._on_path_at(traj, tuple(cell), step):
                return False, ("robot %s: cell %s at step %d is not on its reserved path"
                               % (robot, list(cell), step))
            t = min(max(t, traj.start_time), traj.end_time)
            self.table.release_before(robot, t)
            return True, "robot %s released the time before step %d; base time %d" % (
                robot, step, self.base_time)

    def _on_path_at(self, traj: Trajectory, cell: Tuple[int, int], step: int) -> bool:
        """`cell` is where the trajectory is at `step`, or the cell of a planned pose whose
        step (its time rounded to ticks, as steps_of reports it) is `step`: near a cell border
        the position at exactly step * tick may lie in the neighbouring cell."""
        if self.world.cell_of(*traj.position(step * self.tick)) == cell:
            return True
        return any(int(round(p.time / self.tick)) == step and self.world.cell_of(p.x, p.y) == cell
                   for p in traj.poses)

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
