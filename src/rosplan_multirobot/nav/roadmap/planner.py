"""RoadmapPlanner: one robot's fastest space-time path over a Roadmap against a TrajectoryTable.

A differential-drive robot turns in place at a vertex, then drives the straight edge at its
planned speed; it may also wait at a vertex. Time is counted in ticks of `tick` seconds so that
waiting has a finite set of choices: an edge takes ceil(length / speed / tick) ticks, a turn
ceil(angle / turn_speed / tick) ticks, a wait one tick. The robot's heading depends on the edge it
came along, so a search state is (vertex, heading, tick); the closed set tells headings apart
by sector (heading_bins; 1 by default, which plans 3-4x faster than 4 sectors on the seed's
corridors for arrival times within one tick).

A* with the static roadmap distance as heuristic (admissible: turns and rounding only add time).
Conflicts are checked lazily, when a state is taken off the open list: most generated states are
never expanded, and the closed form against every other robot's trajectory is the costly part.
The robot may stop at the goal only when no other robot passes within the safety distance of it
afterwards (it parks there for good), exactly like the grid backend's parking rule.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from heapq import heappop, heappush
from typing import List, Optional, Tuple

from .geometry import Point
from .reservations import TrajectoryTable
from .roadmap import Roadmap
from .trajectory import TimedPose, Trajectory, wrap_angle

EPS = 1e-9


@dataclass(frozen=True)
class MotionLimits:
    speed: float = 0.5          # m/s planned along edges (the simulated TurtleBot does 0.7)
    turn_speed: float = 1.5     # rad/s planned for turns in place (the simulated one does 3.14)
    tick: float = 0.2           # s; time resolution of waits and of edge durations


@dataclass
class RoadmapPlan:
    trajectory: Optional[Trajectory]
    reason: str = ""
    expansions: int = 0
    vertices: List[int] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.trajectory is not None


class RoadmapPlanner:
    def __init__(self, roadmap: Roadmap, limits: MotionLimits = MotionLimits(),
                 max_expansions: int = 200_000, heading_bins: int = 1):
        """heading_bins: the closed set tells states at the same vertex and tick apart by heading
        in this many sectors (1 = by vertex and tick only: fewer states, slightly longer turns;
        a large number approaches the exact (vertex, previous vertex) state)."""
        for name in ("speed", "turn_speed", "tick"):
            if not getattr(limits, name) > 0:
                raise ValueError("motion limit %s must be positive" % name)
        self.roadmap = roadmap
        self.limits = limits
        self.max_expansions = max_expansions
        if heading_bins < 1:
            raise ValueError("heading_bins must be at least 1")
        self.heading_bins = heading_bins

    def _ticks(self, seconds: float) -> int:
        return int(math.ceil(seconds / self.limits.tick - 1e-6))

    def plan(self, table: TrajectoryTable, robot: str, start: Point, start_yaw: float,
             goal: Point, start_time: float) -> RoadmapPlan:
        rm, lim = self.roadmap, self.limits
        safety = table.safety_distance
        try:
            s = rm.attach(start)
        except ValueError as e:
            return RoadmapPlan(None, "start: %s" % e)
        try:
            g = rm.attach(goal)
        except ValueError as e:
            return RoadmapPlan(None, "goal: %s" % e)
        dist = rm.distances_to(g)
        if math.isinf(dist[s]):
            return RoadmapPlan(None, "the goal cannot be reached from the start on the roadmap "
                               "(walls, closed doors, or too narrow for the robot)")
        others = [t for _, t in table.others(robot)]
        names = [r for r, _ in table.others(robot)]
        for name, other in zip(names, others):
            d = math.dist(other.goal, goal)
            if d < safety:
                return RoadmapPlan(None, "the goal is within %.2f m of where %s parks for good"
                                   % (d, name))
        t0 = start_time
        for name, other in zip(names, others):
            d = other.min_distance_to_motion(t0, t0, start, start)
            if d < safety:
                return RoadmapPlan(None, "the start is within %.2f m of %s at t=%.2f s"
                                   % (d, name, t0))

        tick = lim.tick
        h = [math.inf if math.isinf(d) else int(math.floor(d / lim.speed / tick + 1e-9))
             for d in dist]
        longest = max(x for x in h if not math.isinf(x))
        max_tick = self._ticks(max(table.last_time - t0, 0.0)) + 3 * longest + 20
        points, adjacency = rm.points, rm.adjacency
        drive_ticks = {}     # (v, w) -> ticks to drive the edge, filled as edges are met
        turn_rate = lim.turn_speed * tick

        def free_motion(ta: float, tb: float, a: Point, b: Point) -> bool:
            xmin, xmax = (a[0], b[0]) if a[0] <= b[0] else (b[0], a[0])
            ymin, ymax = (a[1], b[1]) if a[1] <= b[1] else (b[1], a[1])
            for other in others:
                if other.far_from(ta, tb, xmin, ymin, xmax, ymax, safety):
                    continue
                if other.min_distance_to_motion(ta, tb, a, b) < safety - EPS:
                    return False
            return True

        def parks_safely(t: float) -> bool:
            for other in others:
                if other.min_distance_after(t, goal) < safety - EPS:
                    return False
            return True

        bins = self.heading_bins
        width = 2 * math.pi / bins

        def sector(yaw: float) -> int:
            return int((yaw + math.pi) / width) % bins

        # node: (vertex, previous vertex or -1, tick, yaw); parent links index into `nodes`
        nodes: List[Tuple[int, int, int, float, int]] = [(s, -1, 0, start_yaw, -1)]
        heap = [(h[s], 0, 0)]   # (f, -tick for deeper-first ties, node index)
        closed = set()
        expansions = 0
        while heap:
            _, _, idx = heappop(heap)
            v, prev, k, yaw, parent = nodes[idx]
            key = (v, sector(yaw), k)
            if key in closed:
                continue
            if parent >= 0:
                pv, _, pk, pyaw, _ = nodes[parent]
                # the move from the parent: stand (and turn) at pv, then drive to v (if pv != v)
                if pv == v:
                    ok = free_motion(t0 + pk * tick, t0 + k * tick, points[v], points[v])
                else:
                    turn_end = t0 + (k - drive_ticks[pv, v]) * tick
                    ok = (free_motion(t0 + pk * tick, turn_end, points[pv], points[pv])
                          and free_motion(turn_end, t0 + k * tick, points[pv], points[v]))
                if not ok:
                    continue
            closed.add(key)
            expansions += 1
            if expansions > self.max_expansions:
                break
            if v == g and parks_safely(t0 + k * tick):
                return self._result(nodes, idx, t0, expansions)
            if k >= max_tick:
                continue
            # wait one tick
            nodes.append((v, prev, k + 1, yaw, idx))
            heappush(heap, (k + 1 + h[v], -(k + 1), len(nodes) - 1))
            px, py = points[v]
            for w, length in adjacency[v].items():
                if math.isinf(h[w]):
                    continue
                qx, qy = points[w]
                new_yaw = math.atan2(qy - py, qx - px)
                turn = abs(new_yaw - yaw)
                if turn > math.pi:
                    turn = 2 * math.pi - turn
                d = drive_ticks.get((v, w))
                if d is None:
                    d = drive_ticks[v, w] = self._ticks(length / lim.speed)
                nk = k + int(math.ceil(turn / turn_rate - 1e-6)) + d
                if (w, sector(new_yaw), nk) in closed:
                    continue
                nodes.append((w, v, nk, new_yaw, idx))
                heappush(heap, (nk + h[w], -nk, len(nodes) - 1))
        why = ("search limit of %d expansions reached" % self.max_expansions
               if expansions > self.max_expansions else
               "no collision-free path within t=%.1f s (trajectories of %d robots)"
               % (t0 + max_tick * tick, len(others)))
        return RoadmapPlan(None, why, expansions)

    def _result(self, nodes, idx, t0: float, expansions: int) -> RoadmapPlan:
        chain = []
        while idx >= 0:
            chain.append(nodes[idx])
            idx = nodes[idx][4]
        chain.reverse()
        rm, tick, lim = self.roadmap, self.limits.tick, self.limits
        v0, _, k0, yaw0, _ = chain[0]
        x, y = rm.points[v0]
        poses = [TimedPose(t0 + k0 * tick, x, y, yaw0)]
        vertices = [v0]
        for (pv, _, pk, pyaw, _), (v, _, k, yaw, _) in zip(chain, chain[1:]):
            if pv == v:
                # merge consecutive waits into one pose pair
                last = poses[-1]
                if len(poses) >= 2 and poses[-2].x == last.x and poses[-2].y == last.y \
                        and poses[-2].yaw == last.yaw:
                    poses[-1] = TimedPose(t0 + k * tick, last.x, last.y, last.yaw)
                else:
                    poses.append(TimedPose(t0 + k * tick, last.x, last.y, last.yaw))
                continue
            drive = self._ticks(rm.adjacency[pv][v] / lim.speed)
            turn_end = t0 + (k - drive) * tick
            px, py = rm.points[pv]
            if abs(wrap_angle(yaw - pyaw)) > 1e-9:
                poses.append(TimedPose(turn_end, px, py, yaw))
            qx, qy = rm.points[v]
            poses.append(TimedPose(t0 + k * tick, qx, qy, yaw))
            vertices.append(v)
        return RoadmapPlan(Trajectory(poses), "", expansions, vertices)
