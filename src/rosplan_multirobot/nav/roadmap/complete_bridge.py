"""The roadmap backend's fallback to the complete search (issue 26): when prioritized planning
leaves requests of a batch without a trajectory (or spends its time budget, nav/core.py), the
batch is planned again by LaCAM on the world's cells, and its unit-step configurations become
timed poses between cell centres.

The instance (`plan_complete_roadmap`) is the grid bridge's (nav/grid/complete_bridge.py):
agents are the requesters and every robot standing without a path; obstacles are walls, closed
doors and the cells within the safety distance of where the robots outside the instance park or
stand for good; everybody starts at one time T0, the earliest (of the base time and each arrival
of the robots outside still on their way) at which the trajectories pass the table's own check.

Timing (`timed_poses`): each configuration change is one phase. Every robot that moves first
turns in place towards its next cell; when all have turned they drive one cell at the planned
speed, together. Two robots in different cells of a configuration are at least one cell apart,
and two unit grid segments that share no endpoint are at least one cell apart too, so robots
that drive at once keep a cell's width between them whatever their timing, but for a robot
entering the cell another is leaving (it follows it). Straight behind, at the same speed and
start, the gap stays one cell; round a corner it shrinks to 0.71 cells midway, so such a
follower starts once its leader has driven the fraction follow_lag() of the cell (with cell
width c and safety distance s the gap is (1 + f) c / sqrt(2) for a lag f: f = sqrt(2) s / c - 1
plus a margin). Followers of followers add up their lags; robots rotating in a cycle cannot lag
each other, so the search is told to make no rotations (SearchParams.rotations). A world whose
cells are narrower than the safety distance cannot hold robots in neighbouring cells: the
fallback is not tried there.

Durations are whole ticks (MotionLimits.tick), rounded up. Every result is checked by
TrajectoryTable's exact check (reserve, on a copy) beside everything the table holds, before it
is returned. Pure: no ROS, the clock is injected.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from ...angles import wrap_angle
from ..cells import Cell, Grid
from ..complete.goals import assign_goals, solve_cells
from ..complete.params import CompleteParams
from .reservations import ReservationConflict, TrajectoryTable
from .search import MotionLimits
from .trajectory import TimedPose, Trajectory

Pose3 = Tuple[float, float, float]     # x, y (m), yaw (rad)
Centre = Callable[[Cell], Tuple[float, float]]


@dataclass(frozen=True)
class PoseMover:
    """A robot of the instance: the cell it is in and where exactly it is (a robot stopped
    half-way stands off the centre). goals: where a requester may end, best first; empty for a
    standing robot. start_time: the earliest start of its path (s; negative: the base time)."""
    robot: str
    start: Cell
    pose: Pose3
    goals: Tuple[Cell, ...] = ()
    start_time: float = -1.0

    @property
    def asking(self) -> bool:
        return bool(self.goals)


@dataclass
class RoadmapCompletePlan:
    """The fallback's answer: on success the trajectory of each robot that moves (a standing
    robot that stays gets none and keeps its standing)."""
    ok: bool
    reason: str = ""
    trajectories: Dict[str, Trajectory] = field(default_factory=dict)
    goals: Dict[str, Cell] = field(default_factory=dict)
    unplaced: Dict[str, str] = field(default_factory=dict)
    start_time: float = 0.0
    agents: int = 0
    explored: int = 0
    seconds: float = 0.0


def follow_lag(cell: float, safety: float) -> float:
    """The fraction of a cell a leader drives before a robot following it round a corner
    starts (module doc), with a margin of a tenth of a cell; at most 1 (the leader has left)."""
    return min(1.0, max(0.0, math.sqrt(2.0) * safety / cell - 1.0) + 0.1)


def _ticks(seconds: float, tick: float) -> int:
    return max(0, int(math.ceil(seconds / tick - 1e-9)))


def _follow_delays(leader: Dict[int, Optional[int]], heading: Dict[int, float],
                   drive: Dict[int, int], lag: float) -> Dict[int, int]:
    """Ticks each robot of a phase waits after the turns: its leader's (the robot leaving the
    cell it enters), plus the lag of a cell when it follows round a corner; a robot in a
    rotation (its chain of leaders comes back to it) cannot wait for anybody: 0."""
    delay: Dict[int, int] = {}
    for a in leader:
        chain = [a]
        while True:
            b = leader[chain[-1]]
            if b is None or b in delay:
                break
            if b in chain:
                for c in chain[chain.index(b):]:
                    delay[c] = 0
                break
            chain.append(b)
        for c in reversed(chain):
            if c in delay:
                continue
            b = leader[c]
            lead = 0 if b is None else delay[b]
            corner = b is not None and abs(wrap_angle(heading[c] - heading[b])) > 1e-6
            delay[c] = lead + (int(math.ceil(lag * drive[b] - 1e-9)) if corner and b is not None
                               else 0)
    return delay


def timed_poses(centre: Centre, cell_paths: Sequence[Sequence[Cell]], poses: Sequence[Pose3],
                t0: float, limits: MotionLimits, lag: float) -> List[List[TimedPose]]:
    """The search's cell paths (one cell per configuration) as timed poses from t0 (module
    doc); each path's first pose is the robot's pose at t0."""
    tick = limits.tick
    length = max(len(p) for p in cell_paths)
    where = [(p[0], p[1]) for p in poses]
    yaw = [wrap_angle(p[2]) for p in poses]
    out = [[TimedPose(t0, x, y, h)] for (x, y), h in zip(where, yaw, strict=True)]
    now = t0
    for k in range(length - 1):
        moving = [a for a, p in enumerate(cell_paths) if k + 1 < len(p) and p[k] != p[k + 1]]
        if not moving:
            continue
        heading: Dict[int, float] = {}
        turn: Dict[int, int] = {}
        drive: Dict[int, int] = {}
        for a in moving:
            tx, ty = centre(cell_paths[a][k + 1])
            x, y = where[a]
            heading[a] = math.atan2(ty - y, tx - x)
            turn[a] = _ticks(abs(wrap_angle(heading[a] - yaw[a])) / limits.turn_speed, tick)
            drive[a] = max(1, _ticks(math.dist((x, y), (tx, ty)) / limits.speed, tick))
        leaving = {cell_paths[a][k]: a for a in moving}
        leader = {a: leaving.get(cell_paths[a][k + 1]) for a in moving}
        delay = _follow_delays(leader, heading, drive, lag)
        turned = max(turn.values())
        end = 0
        for a in moving:
            seq = out[a]
            x, y = where[a]
            if turn[a]:
                seq.append(TimedPose(now + turn[a] * tick, x, y, heading[a]))
            go = turned + delay[a]
            if go > turn[a]:
                seq.append(TimedPose(now + go * tick, x, y, heading[a]))
            tx, ty = centre(cell_paths[a][k + 1])
            seq.append(TimedPose(now + (go + drive[a]) * tick, tx, ty, heading[a]))
            where[a], yaw[a] = (tx, ty), heading[a]
            end = max(end, go + drive[a])
        now += end * tick
    return out


def _search_grid(grid: Grid, centre: Centre, table: TrajectoryTable) -> Tuple[Grid, Dict[Cell, str]]:
    """The grid with, as obstacles, the cells within the safety distance of where the table's
    robots stay for good; cell -> the robot that holds it."""
    safety = table.safety_distance
    search = Grid(grid.width, grid.height, [], name=grid.name)
    search.free = bytearray(grid.free)
    holder_of: Dict[Cell, str] = {}
    for robot in table.robots:
        traj = table.trajectory(robot)
        assert traj is not None        # one of the table's robots
        gx, gy = traj.goal
        for cid in range(grid.num_cells):
            cell = grid.cell_of(cid)
            if search.free[cid] and math.dist(centre(cell), (gx, gy)) < safety - 1e-9:
                search.free[cid] = 0
                holder_of[cell] = robot
    return search, holder_of


def plan_complete_roadmap(grid: Grid, centre: Centre, cell_size: float, table: TrajectoryTable,
                          movers: Sequence[PoseMover], slots: Dict[Cell, Tuple[Cell, ...]],
                          limits: MotionLimits, params: CompleteParams,
                          clock: Callable[[], float]) -> RoadmapCompletePlan:
    """Plan `movers` together (module doc). `grid`: the world's cells with walls and closed
    doors blocked; `table` holds everything else and none of the movers; it is not changed."""
    began = clock()
    safety = table.safety_distance
    names = [m.robot for m in movers]
    if not movers or len(set(names)) != len(names):
        return RoadmapCompletePlan(False, "the instance needs distinct robots, got %s" % names)
    if cell_size + 1e-9 < safety:
        return RoadmapCompletePlan(False, "cells of %.2f m are narrower than the safety distance "
                                   "%.2f m: robots in neighbouring cells would touch"
                                   % (cell_size, safety))
    search, holder_of = _search_grid(grid, centre, table)
    for m in movers:
        if not search.is_free(m.start):
            why = ("held for good by %s" % holder_of[m.start] if m.start in holder_of
                   else "a wall or a closed door")
            return RoadmapCompletePlan(False, "robot %s starts in %s, %s" % (
                m.robot, list(m.start), why), agents=len(movers))
    if len({m.start for m in movers}) != len(movers):
        return RoadmapCompletePlan(False, "two robots of the instance are in one cell",
                                   agents=len(movers))
    goals, unplaced, why = assign_goals(search, movers, slots, lambda c: holder_of.get(c, ""))
    if why:
        return RoadmapCompletePlan(False, why, unplaced=unplaced, agents=len(movers))
    # robots of a size cannot rotate round a 2x2 block (module doc)
    result, cell_paths, why = solve_cells(search, movers, goals, params, began, clock,
                                          rotations=False)
    spent = clock() - began
    if cell_paths is None:
        return RoadmapCompletePlan(False, why, goals=goals, unplaced=unplaced, agents=len(movers),
                                   explored=result.explored, seconds=spent)
    lag = follow_lag(cell_size, safety)
    base = table.base_time
    early = max([base] + [m.start_time for m in movers])
    arrivals = sorted({t.end_time for _, t in table.others("")
                       if t.end_time > early and len(t.poses) > 1})
    why = ""
    for t0 in [early] + arrivals:
        timed = timed_poses(centre, cell_paths, [m.pose for m in movers], t0, limits, lag)
        plan = RoadmapCompletePlan(True, goals=goals, unplaced=unplaced, start_time=t0,
                                   agents=len(movers), explored=result.explored, seconds=spent)
        for m, cells, poses in zip(movers, cell_paths, timed, strict=True):
            if (not m.asking or m.robot in unplaced) and len(cells) == 1:
                continue          # a standing robot that stays keeps its standing
            first = base if m.start_time < 0 else m.start_time
            if first < t0:
                poses = [TimedPose(first, m.pose[0], m.pose[1], poses[0].yaw)] + poses
            plan.trajectories[m.robot] = Trajectory(poses)
        why = check_roadmap_plan(table, movers, plan)
        if not why:
            return plan
    return RoadmapCompletePlan(False, "the complete search's trajectories fail the check: %s"
                               % why, goals=goals, unplaced=unplaced, agents=len(movers),
                               explored=result.explored, seconds=spent)


def check_roadmap_plan(table: TrajectoryTable, movers: Sequence[PoseMover],
                       plan: RoadmapCompletePlan) -> str:
    """Why the plan's trajectories may not all be reserved beside `table` ('' when they may):
    the movers that stay stand where they are, the others are reserved in turn on a copy."""
    trial = table.copy()
    for m in movers:
        if m.robot not in plan.trajectories:
            trial.stand(m.robot, m.pose[0], m.pose[1], m.pose[2], table.base_time)
    for m in movers:
        traj = plan.trajectories.get(m.robot)
        if traj is None:
            continue
        try:
            trial.reserve(m.robot, traj)
        except ReservationConflict as e:
            return str(e)
    return ""

