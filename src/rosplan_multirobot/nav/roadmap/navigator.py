"""RoadmapNavigator: the roadmap backend of nav_multirobot (a Navigator, nav/navigator.py; no
rospy). The rules every backend shares (validation, batches, shared waypoints, yields) are
NavigatorCore's (nav/core.py); this module gives them the continuous geometry.

Requests speak the grid's language (cells, a heading 0..3) because PlanPath does; the answer is
timed poses. A `step` is a time in planner ticks (MotionLimits.tick, 0.2 s) on the reservations'
time axis: each pose's step is its time in ticks, earliest_start_step is in ticks (-1: the base
time of the reservations), and a progress report releases everything before that time. A pose's
`time` counts seconds from the path's first pose, as the grid's PathStep.time does.

Doors: the roadmap is built with every door open; the edges (and attached links) that pass
within the robot's clearance of a closed door's cells are left out of every search, so opening
or closing a door (set_door) changes which edges are valid without rebuilding the roadmap.

Progress reports are refused when the robot cannot have got there: a robot the plan puts near a
place of this robot's path earlier, and that has not passed that time yet, would have held it
back (the executor's rule, execution/timed_sync.py).
"""
from __future__ import annotations

import math
from typing import Any, Dict, FrozenSet, List, Optional, Set, Tuple, Union

from ...world import World
from ..backend import Found
from ..cells import Grid
from ..complete.params import CompleteParams
from ..core import NavigatorCore
from ..navigator import (
    FORWARD,
    TURN_LEFT,
    TURN_RIGHT,
    WAIT,
    Ack,
    Cell,
    Move,
    NavAnswer,
    Outcome,
    PathKind,
    PathStep,
    PlanRequest,
    Pose,
    as_cell,
    heading_of_yaw,
)
from ..slots import goal_slots
from .complete_bridge import PoseMover, RoadmapCompletePlan, plan_complete_roadmap
from .geometry import (
    Point,
    allowed_distance,
    point_rect_distance,
    point_segment_distance,
    segment_rect_distance,
)
from .reservations import TrajectoryTable
from .roadmap import Roadmap, RoadmapCache, RoadmapParams
from .search import MotionLimits, RoadmapPlanner
from .trajectory import TimedPose, Trajectory, wrap_angle

# the progress check keeps this much below the safety distance: the executor's own rule keeps
# robots the sync distance apart, which is a little below it
REPORT_SLACK = 0.05


def steps_of(trajectory: Trajectory, world: World, tick: float,
             every_tick: bool = True) -> List[PathStep]:
    """The trajectory's timed poses as path steps. every_tick: a drive longer than a tick also
    gets a pose at every tick on the way. Robots report each pose they reach and wait for each
    other pose by pose (execution/timed_sync.py); one pose per roadmap edge made that
    coarse enough for three robots to wait on each other in a ring, each for a time the others
    reach only at the end of their long edges."""
    out: List[PathStep] = []
    origin = trajectory.start_time

    def add(move: Move, x: float, y: float, yaw: float, time: float) -> None:
        cx, cy = world.cell_of(x, y)
        out.append(PathStep(int(round(time / tick)), cx, cy, heading_of_yaw(yaw), move,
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


class RoadmapNavigator(NavigatorCore):
    path_kind = PathKind.TIMED_POSES
    world: World
    table: TrajectoryTable

    def __init__(self, world: World, params: RoadmapParams = RoadmapParams(),
                 limits: MotionLimits = MotionLimits(), safety_distance: Optional[float] = None,
                 cache: Optional[RoadmapCache] = None, roadmap: Optional[Roadmap] = None,
                 heading_bins: int = 1, robots: Optional[List[str]] = None,
                 open_doors: Optional[List[str]] = None,
                 slots: Optional[Dict[Cell, Tuple[Cell, ...]]] = None,
                 doors_passable: bool = False, complete: Optional[CompleteParams] = None):
        """open_doors: the doors open now (None = the doors' initial states); doors_passable:
        doors never block, whatever set_door says. slots: goal cell -> cells a robot asking for
        it may end on (default: the world's waypoints' slots). complete: the budget of the
        complete search a batch falls back to (nav/roadmap/complete_bridge.py)."""
        super().__init__(world, robots, goal_slots(world) if slots is None else slots,
                         params.robot_radius)
        self._init_doors(world.doors, open_doors, doors_passable)
        self.params = params
        # Two discs plus a margin each side for tracking error.
        self.safety_distance = (2 * params.robot_radius + 0.1 if safety_distance is None
                                else safety_distance)
        self.roadmap = (roadmap if roadmap is not None else
                        (cache or RoadmapCache()).get(world, params, list(world.doors)))
        self.planner = RoadmapPlanner(self.roadmap, limits, heading_bins=heading_bins)
        self.tick = limits.tick
        self.table = TrajectoryTable(self.safety_distance)
        self._disabled: Set[Tuple[int, int]] = set()
        # (vertices, edges, closed doors) the disabled edges were made for
        self._disabled_for: Tuple[int, int, FrozenSet[str]] = (-1, -1, frozenset())
        # first pose of what a robot last gave up, and whether it was a standing
        self._held_from: Dict[str, Tuple[TimedPose, bool]] = {}
        self.complete = complete if complete is not None else CompleteParams()
        self.last_complete: Optional[RoadmapCompletePlan] = None   # the latest fallback

    def _trajectory(self, robot: str) -> Trajectory:
        """The trajectory `robot` holds (every robot of the table holds one)."""
        traj = self.table.trajectory(robot)
        assert traj is not None, "robot %s holds no trajectory" % robot
        return traj

    # --- Navigator -------------------------------------------------------------------------
    @property
    def base_time(self) -> int:
        """The base time of the reservations in ticks (rounded down)."""
        return int(math.floor(self.table.base_time / self.tick + 1e-9))

    @property
    def step_seconds(self) -> float:
        return self.tick

    def _door_users(self, door: str) -> Set[str]:
        users: Set[str] = set()
        for cell in self._doors[door].cells:
            users |= self.table.users_near(self.world.cell_center(cell), "",
                                           self.world.resolution / 2 + self.params.clearance)
        return users

    def reservations(self) -> Dict[str, List[Tuple[int, int, int]]]:
        """robot -> (x, y, step) of every timed pose still held, the last one its parking cell
        (the grid backend's inspection format, for the ~reservations service and markers)."""
        with self._lock:
            out = {}
            for robot in self.table.robots:
                traj = self._trajectory(robot)
                out[robot] = [self.world.cell_of(p.x, p.y) + (int(round(p.time / self.tick)),)
                              for p in traj.poses]
            return out

    def trajectories(self) -> Dict[str, Trajectory]:
        with self._lock:
            return {r: self._trajectory(r) for r in self.table.robots}

    # --- doors -----------------------------------------------------------------------------
    def disabled_edges(self) -> Set[Tuple[int, int]]:
        """Roadmap edges (a, b: no driving from a to b; both ways here) that pass within the
        clearance of a closed door's cells."""
        closed = frozenset(d for d in self.world.doors
                           if d not in self._open and not self.doors_passable)
        rm = self.roadmap
        key = (rm.num_vertices, rm.num_edges, closed)
        if key == self._disabled_for:
            return self._disabled
        res, (ox, oy) = self.world.resolution, self.world.origin
        rects = [(ox + cx * res, oy + cy * res, ox + (cx + 1) * res, oy + (cy + 1) * res)
                 for d in closed for cx, cy in self.world.doors[d].cells]
        clearance = self.params.clearance
        disabled = set()
        if rects:
            for a, b in rm.edges():
                pa, pb = rm.points[a], rm.points[b]
                if any(segment_rect_distance(pa, pb, *r) < clearance for r in rects):
                    disabled.add((a, b))
                    disabled.add((b, a))
        self._disabled, self._disabled_for = disabled, key
        return disabled

    # --- the complete search (nav/roadmap/complete_bridge.py) -------------------------------
    def _has_complete_search(self) -> bool:
        return self.complete.enabled

    def _complete_batch(self, requests: Dict[int, PlanRequest]) -> Union[Dict[int, NavAnswer], str]:
        """The requests and every robot standing without a path planned by the complete search
        from the current state; its trajectories reserved, the moves of standing robots
        reported as yield moves (NavigatorCore._attach_yields)."""
        if not requests:
            return ""
        t = self.table
        asking = {r.robot for r in requests.values()}
        movers = []
        for r in requests.values():
            (x, y), yaw = self._start_pose(r.robot, as_cell(r.start), r.heading)
            first = (-1.0 if r.earliest_start_step < 0
                     else max(r.earliest_start_step * self.tick, t.base_time))
            movers.append(PoseMover(r.robot, as_cell(r.start), (x, y, yaw),
                                    tuple(self._complete_goals(r)), first))
        starts = {m.start for m in movers}
        for robot in t.standing_robots:
            p = self._trajectory(robot).poses[0]
            cell = self.world.cell_of(p.x, p.y)
            # one in a blocked cell or in a requester's start cell stays: an obstacle
            if robot not in asking and not self._blocked_cell(cell) and cell not in starts:
                movers.append(PoseMover(robot, cell, (p.x, p.y, p.yaw)))
                starts.add(cell)
        rest = t.copy()
        previous = {m.robot: rest.take(m.robot) for m in movers}
        blocked = [c for c in ((x, y) for y in range(self.world.height)
                               for x in range(self.world.width)) if self._blocked_cell(c)]
        grid = Grid(self.world.width, self.world.height, blocked, name=self.world.name)
        plan = plan_complete_roadmap(grid, self.world.cell_center, self.world.resolution, rest,
                                     movers, self.slots, self.planner.limits, self.complete,
                                     self.planning_clock)
        self.last_complete = plan
        if not plan.ok:
            return plan.reason
        for m in movers:
            self._take(m.robot)
        for m in movers:
            if m.robot not in plan.trajectories:
                self._put_back(m.robot, previous[m.robot])
        steps: Dict[str, List[PathStep]] = {}
        waited: Dict[str, int] = {}
        for m in movers:
            traj = plan.trajectories.get(m.robot)
            if traj is None:
                continue
            t.reserve(m.robot, traj)     # checked beside all of them (check_roadmap_plan)
            steps[m.robot] = steps_of(traj, self.world, self.tick)
            self._headings[m.robot] = steps[m.robot][-1].heading
            origin = traj.poses[0]
            moved = next((p.time for p in traj.poses
                          if (p.x, p.y, p.yaw) != (origin.x, origin.y, origin.yaw)), traj.end_time)
            waited[m.robot] = int(round((moved - origin.time) / self.tick))
        return self._complete_answers(
            requests, steps, waited, previous, plan.goals, plan.unplaced,
            (plan.agents, plan.explored, plan.seconds),
            lambda r: sorted({o for c in self._complete_goals(r) for o, traj in t.others(r.robot)
                              if math.dist(traj.goal, self.world.cell_center(c))
                              < self.safety_distance}),
            ("poses", "ticks"))

    # --- hooks -----------------------------------------------------------------------------
    def _blocked_cell(self, cell: Cell) -> bool:
        if cell in self.world.walls:
            return True
        return not self.doors_passable and any(
            cell in d.cells for name, d in self.world.doors.items() if name not in self._open)

    def _take(self, robot: str) -> Any:
        taken = self.table.take(robot)
        if taken is not None:
            self._held_from[robot] = (taken[0].poses[0], taken[1])
        return taken

    def _start_pose(self, robot: str, start: Cell, heading: int) -> Tuple[Point, float]:
        """Where a path of `robot` from `start` begins: where the table has it (where it
        stands, or its pose at its last report) when that is in `start`, else the cell's
        centre. A robot parked off-centre (after a stopped drive) starts from where it is:
        planned from the centre, the others would be let up to the safety distance from a
        point the robot is not at. A standing just over the start cell's edge (the robot
        stopped on the line between two cells, and its odometry puts it on the other side) is
        where it stands too: from the centre, a warehouse path started 0.2 m from the robot and
        another robot planned past that point touched it."""
        traj = self.table.trajectory(robot)
        p: Optional[TimedPose] = None
        standing = False
        if traj is not None:
            p, standing = traj.poses[0], self.table.is_standing(robot)
        elif robot in self._held_from:
            p, standing = self._held_from[robot]
        yaw = wrap_angle(heading * math.pi / 2)
        if p is None or not (self.world.cell_of(p.x, p.y) == tuple(start) or standing and
                             self._off_cell(p.x, p.y, as_cell(start)) <= self.EDGE_SLACK):
            return self.world.cell_center(as_cell(start)), yaw
        if abs(wrap_angle(p.yaw - yaw)) <= math.pi / 4:
            yaw = p.yaw
        centre = self.world.cell_center(as_cell(start))
        for k in range(11):
            # closer to a wall than the roadmap's margin: the nearest free point towards the
            # centre (a few centimetres away; the roadmap cannot start from the pose itself)
            f = k / 10.0
            x, y = p.x + f * (centre[0] - p.x), p.y + f * (centre[1] - p.y)
            if self.roadmap.free.point_free(x, y):
                return (x, y), yaw
        return centre, yaw

    EDGE_SLACK = 0.1             # m: a standing this far outside the start cell is in it

    def _off_cell(self, x: float, y: float, cell: Cell) -> float:
        """How far (m) the point is outside the cell's square (0 inside)."""
        cx, cy = self.world.cell_center(cell)
        half = self.world.resolution / 2
        return point_rect_distance(x, y, cx - half, cy - half, cx + half, cy + half)

    def _put_back(self, robot: str, taken: Any) -> None:
        if taken is not None:
            self.table.take(robot)
            self.table.restore(robot, taken)

    def _put_back_conflicts(self, robot: str, taken: Any) -> Set[str]:
        if taken is None or taken[1]:       # nothing, or a standing: overruled, not a conflict
            return set()
        return self.table.conflicting(robot, taken[0])

    def _start_holders(self, robot: str, start: Cell, start_step: int) -> Set[str]:
        p, _ = self._start_pose(robot, start, 0)
        t0 = self.table.base_time
        return self._holders_at(robot, p, t0, max(t0, start_step * self.tick))

    def _holders_at(self, robot: str, p: Tuple[float, float], t0: float, t1: float) -> Set[str]:
        """The others that come nearer than allowed to `p` between t0 and t1."""
        holders = set()
        for r, t in self.table.others(robot):
            # one standing still holds the start only by coming nearer than it is now: two
            # robots stopped too close to each other may still leave
            limit = (allowed_distance(self.safety_distance, math.dist(t.goal, p))
                     if t.end_time <= t0 else self.safety_distance)
            if t.min_distance_to_motion(t0, t1, p, p) < limit - 1e-9:
                holders.add(r)
        return holders

    def _search(self, r: PlanRequest, goal: Cell, start_step: int, overruled: Set[str],
                delay: int = 0) -> Found:
        t0 = max(start_step * self.tick, self.table.base_time)
        start, yaw = self._start_pose(r.robot, as_cell(r.start), r.heading)
        end = self.world.cell_center(goal)
        # it waits at its start until the ticks of its older paths are over (report_floor): a
        # heartbeat's old report must not read as progress on the new path
        floor = math.ceil(round((self.report_floor(r.robot) * self.tick - t0) / self.tick, 6))
        if floor > delay:
            delay = floor
            holders = self._holders_at(r.robot, start, t0, t0 + delay * self.tick)
            if holders:
                return Found(Outcome.BLOCKED, "somebody passes the start while it waits", holders)
        for point in (start, end):
            # attached before the closed doors' edges are listed: the links of a start or goal
            # new to the roadmap may pass by (or through) a closed door too
            try:
                self.roadmap.attach(point)
            except ValueError:
                pass           # the planner says why
        result = self.planner.plan(self.table, r.robot, start, yaw, end,
                                   t0 + delay * self.tick, overruled, self.disabled_edges())
        trajectory = result.trajectory
        if trajectory is not None and delay:
            trajectory = Trajectory([TimedPose(t0, start[0], start[1], yaw)] + trajectory.poses)
        return Found(result.outcome, result.reason, set(result.blocking) - {r.robot},
                     result.expansions, trajectory, delay if trajectory is not None else 0)

    def _reserve(self, robot: str, found: Found, overruled: Set[str]) -> None:
        self.table.reserve(robot, found.path, overruled)

    def _steps(self, robot: str, found: Found, start_step: int, heading: int) -> List[PathStep]:
        return steps_of(found.path, self.world, self.tick)

    def _standing_places(self, robot: str) -> Dict[str, Tuple[float, float]]:
        return {r: self._trajectory(r).goal for r in self.table.standing_robots if r != robot}

    def _place_cell(self, place: Any) -> Cell:
        return self.world.cell_of(*place)

    def _place_covers(self, place: Any, goal: Cell) -> bool:
        return math.dist(place, self.world.cell_center(goal)) < self.safety_distance

    def _parked_points(self, robot: str, skip: Set[str]) -> List[Tuple[float, float]]:
        return [t.goal for r, t in self.table.others(robot) if r not in skip]

    def _reachable(self, r: PlanRequest, goal: Cell, still: List[Any]) -> bool:
        standing = set(self.table.standing_robots)
        try:
            s = self.roadmap.attach(self.world.cell_center(as_cell(r.start)))
            g = self.roadmap.attach(self.world.cell_center(goal))
        except ValueError:
            return False
        obstacles = self._parked_points(r.robot, standing) + list(still)
        dist = self.roadmap.distances_to(g, obstacles, self.safety_distance - 1e-9,
                                         self.disabled_edges())
        return not math.isinf(dist[s])

    def _near_static_path(self, r: PlanRequest, goal: Cell, standing: Dict[str, Any]) -> Set[str]:
        """Standing robots near the shortest roadmap path that keeps clear of the parked robots
        (where a robot that cannot avoid them all would naturally go)."""
        try:
            v = self.roadmap.attach(self.world.cell_center(as_cell(r.start)))
            g = self.roadmap.attach(self.world.cell_center(goal))
        except ValueError:
            return set()
        disabled = self.disabled_edges()
        parked = self._parked_points(r.robot, set(self.table.standing_robots))
        dist = self.roadmap.distances_to(g, parked, self.safety_distance - 1e-9, disabled)
        if math.isinf(dist[v]):
            return set()
        points, near = self.roadmap.points, set()
        while dist[v] > 0:
            w = next(w for w, length in self.roadmap.adjacency[v].items()
                     if (v, w) not in disabled and abs(dist[w] + length - dist[v]) < 1e-9)
            (ax, ay), (bx, by) = points[v], points[w]
            near |= {robot for robot, (px, py) in standing.items()
                     if point_segment_distance(px, py, ax, ay, bx, by) < self.safety_distance}
            v = w
        return near

    def _crosses(self, found: Found, robot: str) -> bool:
        p = self._trajectory(robot).goal
        traj: Trajectory = found.path
        return traj.min_distance_to_motion(traj.start_time, traj.end_time + 1.0,
                                           p, p) < self.safety_distance

    def _held_by_other(self, cell: Cell, robot: str) -> bool:
        p = self.world.cell_center(cell)
        return any(math.dist(t.goal, p) < self.safety_distance for r, t in self.table.others(robot))

    def _holder_of(self, cell: Cell, robot: str) -> Optional[str]:
        p = self.world.cell_center(cell)
        return next((r for r, t in sorted(self.table.others(robot), key=lambda rt: rt[0])
                     if math.dist(t.goal, p) < self.safety_distance), None)

    def _used_by_other(self, cell: Cell, robot: str) -> bool:
        return bool(self.table.users_near(self.world.cell_center(cell), robot))

    def _users_of_place(self, robot: str) -> Set[str]:
        """The others whose reservations come within the safety distance of where `robot`
        stands, but for paths that start nearer and only move off (robots stopped too close
        to each other): those do not need it to move aside."""
        place = self._trajectory(robot).goal
        users = set()
        for other in self.table.users_near(place, robot):
            traj = self._trajectory(other)
            first = traj.poses[0]
            gap = math.dist((first.x, first.y), place)
            if gap < self.safety_distance and traj.min_distance_after(
                    self.table.base_time, place) >= allowed_distance(self.safety_distance,
                                                                    gap) - 1e-9:
                continue
            users.add(other)
        return users

    def _free_distance(self, r: PlanRequest) -> float:
        try:
            start = self.roadmap.attach(self.world.cell_center(as_cell(r.start)))
            goal = self.roadmap.attach(self.world.cell_center(as_cell(r.goal)))
        except ValueError:
            return math.inf
        return self.roadmap.distances_to(goal, [], 0.0, self.disabled_edges())[start]

    def _stand(self, robot: str, pose: Pose) -> Set[str]:
        x, y, yaw = pose
        return self.table.stand(robot, x, y, yaw, self.table.base_time)

    def _standing_step(self, robot: str, cell: Cell) -> PathStep:
        p = self._trajectory(robot).poses[0]
        return PathStep(self.base_time, cell[0], cell[1], heading_of_yaw(p.yaw), WAIT,
                        (p.x, p.y, p.yaw), 0.0)

    def _progress(self, robot: str, cell: Cell, step: int) -> Ack:
        traj = self.table.trajectory(robot)
        if traj is None:
            return Ack(False, "robot %s holds no reservations" % robot)
        t = step * self.tick
        if self.table.is_standing(robot):
            arrived = self.table.arrived_at(robot)
            if arrived is not None and abs(arrived - t) <= self.tick / 2 + 1e-6 \
                    and self.world.cell_of(*traj.goal) == tuple(cell):
                return Ack(True, "robot %s stands on its goal since step %d" % (robot, step))
            return Ack(False, "robot %s has no path (it stands at (%.2f, %.2f))"
                       % ((robot,) + traj.goal))
        # a step is a pose's time rounded to ticks: allow half a tick either way
        slack = self.tick / 2 + 1e-6
        if not traj.start_time - slack <= t <= traj.end_time + slack:
            return Ack(False, "robot %s: step %d (t=%.2f s) is outside its reserved path "
                       "(t=%.2f..%.2f s)" % (robot, step, t, traj.start_time, traj.end_time))
        if not self._on_path_at(traj, as_cell(cell), step):
            return Ack(False, "robot %s: cell %s at step %d is not on its reserved path"
                       % (robot, list(cell), step))
        t = min(max(t, traj.start_time), traj.end_time)
        held = self._held_back_by(robot, traj, t)
        if held:
            self._report_blockers = tuple(held)
            return Ack(False, "robot %s cannot have reached step %d (the report is in the future): %s, planned near its way "
                       "earlier, has not passed there yet" % (robot, step, ", ".join(held)))
        self.table.release_before(robot, t)
        return Ack(True, "robot %s released the time before step %d; base time %d" % (
            robot, step, self.base_time))

    def _held_back_by(self, robot: str, traj: Trajectory, t: float) -> List[str]:
        """Other robots the plan puts near a place this robot passes between its last report
        and `t`, at a time before this robot does, that have not been there yet."""
        first = traj.start_time
        if t <= first + 1e-9:
            return []
        n = max(1, int(math.ceil((t - first) / self.tick)))
        samples = [first + (t - first) * k / n for k in range(1, n + 1)]
        limit = self.safety_distance - REPORT_SLACK
        base = self.table.base_time
        held = set()
        for other, theirs in self.table.others(robot):
            if self.table.is_standing(other):
                continue
            for tau in samples:
                p = traj.position(tau)
                if theirs.min_distance_to_motion(base, tau - 1e-6, p, p) < limit:
                    held.add(other)
                    break
        return sorted(held)

    def _on_path_at(self, traj: Trajectory, cell: Tuple[int, int], step: int) -> bool:
        """`cell` is where the trajectory is at `step`, or the cell of a planned pose whose
        step (its time rounded to ticks, as steps_of reports it) is `step`: near a cell border
        the position at exactly step * tick may lie in the neighbouring cell."""
        if self.world.cell_of(*traj.position(step * self.tick)) == cell:
            return True
        return any(int(round(p.time / self.tick)) == step and self.world.cell_of(p.x, p.y) == cell
                   for p in traj.poses)

    def _travel(self, robot: str, from_step: int, to_step: int) -> float:
        traj = self.table.trajectory(robot)
        if traj is None or self.table.is_standing(robot):
            return 0.0
        return traj.length_between(from_step * self.tick, to_step * self.tick)

    def _cancel(self, robot: str) -> Ack:
        traj = self.table.trajectory(robot)
        if traj is None:
            return Ack(False, "robot %s holds no reservations" % robot)
        if self.table.is_standing(robot):
            return Ack(True, "robot %s has no path (it stands where it stood)" % robot)
        p = traj.poses[0]
        self.table.stand(robot, p.x, p.y, p.yaw, self.table.base_time)
        return Ack(True, "robot %s gave up its path and stands at (%.2f, %.2f)" % (robot, p.x, p.y))

