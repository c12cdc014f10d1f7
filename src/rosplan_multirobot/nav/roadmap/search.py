"""RoadmapPlanner: one robot's fastest space-time path over a Roadmap against a TrajectoryTable.

A differential-drive robot turns in place at a vertex, then drives the straight edge at its
planned speed; it may also wait at a vertex. Time is counted in ticks of `tick` seconds so that
waiting has a finite set of choices: an edge takes ceil(length / speed / tick) ticks, a turn
ceil(angle / turn_speed / tick) ticks, a wait one tick. The robot's heading depends on the edge it
came along, so a search state is (vertex, heading, tick); the closed set tells headings apart
by sector (heading_bins; 1 by default, which plans 3-4x faster than 4 sectors on
worlds/corridors.yaml for arrival times within one tick).

A* with the static roadmap distance as heuristic (admissible: turns and rounding only add time).
By default the states are safe intervals (_by_intervals): a vertex and a span of ticks in which
a robot may stand there, reached at its earliest tick, so a wait of many ticks is one move and
not one state per tick; safe_intervals=False keeps the tick-by-tick search (the baseline of
bench/roadmap_search.py).
Conflicts are checked lazily, when a state is taken off the open list: most generated states are
never expanded, and the closed form against every other robot's trajectory is the costly part.
The robot may stop at the goal only when no other robot passes within the safety distance of it
afterwards (it parks there for good), exactly like the grid backend's parking rule.

After the table's last time nothing moves any more: the other robots stand where they park (or
stand without a path). A state reached at or after that time is not expanded: it is completed
along the roadmap distance that keeps clear of those standing robots, or dropped when they cut
the goal off. So the search is bounded by the reserved time window, and a request without a
collision-free path fails after exploring that window only (like the grid backend's search),
and within it only the states from which the goal can still be reached before the places where
the others park for good cut it off (_latest_ticks).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from heapq import heappop, heappush
from itertools import pairwise
from typing import Callable, Collection, Dict, List, Optional, Sequence, Set, Tuple, Union

from ..navigator import Outcome
from .geometry import Point, allowed_distance, point_segment_distance
from .reservations import TrajectoryTable
from .roadmap import Roadmap
from .trajectory import MotionIndex, TimedPose, Trajectory, wrap_angle

EPS = 1e-9


@dataclass(frozen=True)
class MotionLimits:
    speed: float = 0.5          # m/s planned along edges (the simulated TurtleBot does 0.7)
    turn_speed: float = 1.5     # rad/s planned for turns in place (the simulated one does 3.14)
    tick: float = 0.2           # s; time resolution of waits and of edge durations


# a search node: (vertex, previous vertex or -1, tick, yaw, parent node index or -1)
_Node = Tuple[int, int, int, float, int]
# a move out of a vertex: (next vertex, ticks of turn + drive, yaw after, its heading sector)
_Move = Tuple[int, int, float, int]


@dataclass
class RoadmapPlan:
    trajectory: Optional[Trajectory]
    reason: str = ""
    expansions: int = 0
    vertices: List[int] = field(default_factory=list)
    outcome: Outcome = Outcome.PLANNED
    blocking: Set[str] = field(default_factory=set)

    @property
    def success(self) -> bool:
        return self.trajectory is not None


class RoadmapPlanner:
    def __init__(self, roadmap: Roadmap, limits: MotionLimits = MotionLimits(),
                 max_expansions: int = 200_000, heading_bins: int = 1,
                 safe_intervals: bool = True):
        """heading_bins: the closed set tells states at the same vertex and tick apart by heading
        in this many sectors (1 = by vertex and tick only: fewer states, slightly longer turns;
        a large number approaches the exact (vertex, previous vertex) state). safe_intervals:
        search by safe intervals (module doc) rather than tick by tick; heading_bins > 1 uses
        the tick search."""
        for name in ("speed", "turn_speed", "tick"):
            if not getattr(limits, name) > 0:
                raise ValueError("motion limit %s must be positive" % name)
        self.roadmap = roadmap
        self.limits = limits
        self.max_expansions = max_expansions
        if heading_bins < 1:
            raise ValueError("heading_bins must be at least 1")
        self.heading_bins = heading_bins
        self.safe_intervals = safe_intervals and heading_bins == 1

    def _ticks(self, seconds: float) -> int:
        return int(math.ceil(seconds / self.limits.tick - 1e-6))

    def plan(self, table: TrajectoryTable, robot: str, start: Point, start_yaw: float,
             goal: Point, start_time: float, overruled: Collection[str] = (),
             disabled: Collection[Tuple[int, int]] = ()) -> RoadmapPlan:
        """overruled: robots standing without a path that this plan may ignore (they are given
        yield moves). disabled: roadmap edges (both directions) that may not be used (through
        closed doors)."""
        request = self._admit(table, robot, start, goal, start_time, overruled, disabled)
        if isinstance(request, RoadmapPlan):
            return request
        rm, t0 = self.roadmap, start_time
        s, g, names, others, keep = request.s, request.g, request.names, request.others, request.keep
        h = self._in_ticks(request.dist)
        # from static_tick on, everybody stands still: the distance around where they stand
        static_tick = self._ticks(max(max((o.end_time for o in others), default=t0) - t0, 0.0))
        still_dist = rm.distances_to(g, [o.goal for o in others], [k - EPS for k in keep],
                                     disabled)
        h_still = self._in_ticks(still_dist)
        latest = self._latest_ticks(g, others, keep, t0, disabled)
        if latest[s] < 0 and not (static_tick == 0 and math.isinf(h_still[s])):
            return RoadmapPlan(None, "no collision-free path: where %s park cut the goal off "
                               "before the robot can get there" % ", ".join(names),
                               outcome=Outcome.BLOCKED, blocking=set(names))
        if static_tick == 0 and math.isinf(h_still[s]):
            return RoadmapPlan(None, "no collision-free path: robots standing still (%s) cut "
                               "the goal off" % ", ".join(names), outcome=Outcome.BLOCKED,
                               blocking=set(names))
        # Robots already standing still at t0 for good (standing without a path, or parked)
        # are static obstacles: the edges too close to them are left out when met, instead of
        # being pushed and refused at every tick.
        still_points = [(o.goal, k) for o, k in zip(others, keep, strict=True) if o.end_time <= t0]
        moving = [(n, o) for n, o in zip(names, others, strict=True) if o.end_time > t0]
        in_the_way: Set[str] = set()
        free_motion, parks_safely = _motion_checks([o for _, o in moving], [n for n, _ in moving],
                                                   table.safety_distance, goal, in_the_way)
        # (v, w) -> ticks to drive the edge, filled as edges are met
        drive_ticks: Dict[Tuple[int, int], int] = {}
        moves_from = self._moves(h, disabled, _still_checker(rm.points, still_points), drive_ticks)
        # node: (vertex, previous vertex or -1, tick, yaw); parent links index into `nodes`
        space = _Space(
            [(s, -1, 0, wrap_angle(start_yaw), -1)],
            [(h[s] if static_tick else h_still[s], 0, 0)],   # (f, -tick, node index)
            g, t0, static_tick, h, h_still, latest, drive_ticks, moves_from, free_motion,
            parks_safely, still_dist, disabled, in_the_way, names, others)
        return self._by_intervals(space) if self.safe_intervals else self._by_ticks(space)

    def _admit(self, table: TrajectoryTable, robot: str, start: Point, goal: Point,
               t0: float, overruled: Collection[str],
               disabled: Collection[Tuple[int, int]]) -> Union[RoadmapPlan, _Request]:
        """The request's vertices and the other robots, or the refusal known before any search
        (an end off the roadmap or cut off on it, a goal beside a parking, a start too near)."""
        rm, safety = self.roadmap, table.safety_distance
        try:
            s = rm.attach(start)
        except ValueError as e:
            return RoadmapPlan(None, "start: %s" % e, outcome=Outcome.BAD_REQUEST)
        try:
            g = rm.attach(goal)
        except ValueError as e:
            return RoadmapPlan(None, "goal: %s" % e, outcome=Outcome.BAD_REQUEST)
        dist = rm.distances_to(g, disabled=disabled)
        if math.isinf(dist[s]):
            return RoadmapPlan(None, "the goal cannot be reached from the start on the roadmap "
                               "(walls, closed doors, or too narrow for the robot)",
                               outcome=Outcome.DISCONNECTED)
        others = [t for _, t in table.others(robot, overruled)]
        names = [r for r, _ in table.others(robot, overruled)]
        for name, other in zip(names, others, strict=True):
            d = math.dist(other.goal, goal)
            if d < safety:
                return RoadmapPlan(None, "the goal is within %.2f m of where %s parks for good"
                                   % (d, name), outcome=Outcome.BLOCKED, blocking={name})
        # A robot standing still from t0 on and already nearer than the safety distance (both
        # stopped too close) only has to be kept from coming nearer than it is now.
        keep = [allowed_distance(safety, math.dist(o.goal, start)) if o.end_time <= t0
                else safety for o in others]
        for name, other, limit in zip(names, others, keep, strict=True):
            d = other.min_distance_to_motion(t0, t0, start, start)
            if d < limit:
                return RoadmapPlan(None, "the start is within %.2f m of %s at t=%.2f s"
                                   % (d, name, t0), outcome=Outcome.BLOCKED, blocking={name})
        return _Request(s, g, dist, names, others, keep)

    def _in_ticks(self, lengths: Sequence[float]) -> List[float]:
        """Roadmap lengths as whole ticks of driving at full speed (rounded down: admissible)."""
        speed, tick = self.limits.speed, self.limits.tick
        return [math.inf if math.isinf(d) else int(math.floor(d / speed / tick + 1e-9))
                for d in lengths]

    def _moves(self, h: List[float], disabled: Collection[Tuple[int, int]],
               clear_of_still: Callable[[int, int], bool],
               drive_ticks: Dict[Tuple[int, int], int]) -> Callable[[int, int, float], List[_Move]]:
        """moves_from(v, prev, yaw): the moves out of v for a robot that came along (prev, v)."""
        lim = self.limits
        points, adjacency = self.roadmap.points, self.roadmap.adjacency
        turn_rate = lim.turn_speed * lim.tick
        sector = _sectors(self.heading_bins)
        # The moves out of a vertex depend only on the edge the robot came along (its yaw):
        # (previous vertex, vertex) -> [(next vertex, ticks of turn + drive, yaw after, its
        # sector)], filtered once per search (disabled edges, edges too near robots standing
        # still, vertices the goal cannot be reached from).
        successors: Dict[Tuple[int, int], List[_Move]] = {}

        def moves_from(v: int, prev: int, yaw: float) -> List[_Move]:
            found = successors.get((prev, v))
            if found is None:
                found = successors[prev, v] = []
                px, py = points[v]
                for w, length in adjacency[v].items():
                    if math.isinf(h[w]) or (v, w) in disabled or not clear_of_still(v, w):
                        continue
                    qx, qy = points[w]
                    new_yaw = math.atan2(qy - py, qx - px)
                    turn = abs(wrap_angle(new_yaw - yaw))
                    d = drive_ticks.get((v, w))
                    if d is None:
                        d = drive_ticks[v, w] = self._ticks(length / lim.speed)
                    found.append((w, int(math.ceil(turn / turn_rate - 1e-6)) + d, new_yaw,
                                  sector(new_yaw)))
            return found

        return moves_from

    def _by_ticks(self, sp: _Space) -> RoadmapPlan:
        """The search tick by tick (safe_intervals=False): a state per vertex, heading sector
        and tick, a wait of one tick a move."""
        nodes, heap, g, t0, static_tick = sp.nodes, sp.heap, sp.g, sp.t0, sp.static_tick
        h, h_still, latest, drive_ticks = sp.h, sp.h_still, sp.latest, sp.drive_ticks
        moves_from, free_motion, parks_safely = sp.moves_from, sp.free_motion, sp.parks_safely
        points, tick, bins = self.roadmap.points, self.limits.tick, self.heading_bins
        sector = _sectors(bins)
        closed = set()
        expansions = 0
        while heap:
            _, _, idx = heappop(heap)
            v, prev, k, yaw, parent = nodes[idx]
            key = (v, 0 if bins == 1 else sector(yaw), k)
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
            if k >= static_tick:   # nobody moves any more: the rest is a static path
                return self._result(nodes, self._still_tail(nodes, idx, sp.still_dist, sp.disabled),
                                    t0, expansions)
            # wait one tick
            hv = h[v] if k + 1 < static_tick else h_still[v]
            if not math.isinf(hv) and k + 1 <= latest[v]:
                nodes.append((v, prev, k + 1, yaw, idx))
                heappush(heap, (k + 1 + hv, -(k + 1), len(nodes) - 1))
            for w, dk, new_yaw, new_sector in moves_from(v, prev, yaw):
                nk = k + dk
                hw = h[w] if nk < static_tick else h_still[w]
                if math.isinf(hw) or nk > latest[w] or (w, new_sector, nk) in closed:
                    continue
                nodes.append((w, v, nk, new_yaw, idx))
                heappush(heap, (nk + hw, -nk, len(nodes) - 1))
        if expansions > self.max_expansions:
            return RoadmapPlan(None, "search limit of %d expansions reached" % self.max_expansions,
                               expansions, outcome=Outcome.SEARCH_LIMIT)
        return self._no_path(sp.in_the_way, sp.names, sp.others_all, math.isinf(h_still[nodes[0][0]]),
                             t0, t0 + static_tick * tick, expansions)

    def _by_intervals(self, sp: _Space) -> RoadmapPlan:
        """The search by safe intervals (SIPP, Phillips and Likhachev 2011, on ticks): a state is
        a vertex and one of its safe intervals -- the ticks it may stand there with nobody
        within the safety distance -- reached at its earliest tick. Its moves leave at the
        earliest tick from which the turn and the drive are free, and again after each arrival
        interval of the next vertex, instead of one state per tick of waiting. The moves,
        checks and bounds are the tick search's (_by_ticks), so it finds the same paths'
        arrivals, with far fewer states and no heap entry per wait."""
        nodes, heap, g, t0, static_tick = sp.nodes, sp.heap, sp.g, sp.t0, sp.static_tick
        h, h_still, latest, drive_ticks = sp.h, sp.h_still, sp.latest, sp.drive_ticks
        moves_from, free_motion, parks_safely = sp.moves_from, sp.free_motion, sp.parks_safely
        points, tick = self.roadmap.points, self.limits.tick
        closed: Set[Tuple[int, int]] = set()
        expansions = 0
        interval_end = _interval_ends(points, free_motion, t0, tick)

        def bound(v: int) -> int:
            # the last tick a wait at v may end: its latest tick, and the still time
            lv = latest[v]
            return static_tick if lv >= static_tick else int(math.floor(lv + EPS))

        while heap:
            _, _, idx = heappop(heap)
            v, prev, k, yaw, _ = nodes[idx]
            end = interval_end(v, k, bound(v))
            if (v, end) in closed:
                continue
            closed.add((v, end))
            expansions += 1
            if expansions > self.max_expansions:
                return RoadmapPlan(None, "search limit of %d expansions reached"
                                   % self.max_expansions, expansions,
                                   outcome=Outcome.SEARCH_LIMIT)
            if v == g and parks_safely(t0 + k * tick):
                return self._result(nodes, idx, t0, expansions)
            if k >= static_tick:   # nobody moves any more: the rest is a static path
                return self._result(nodes, self._still_tail(nodes, idx, sp.still_dist, sp.disabled),
                                    t0, expansions)
            if end >= static_tick and not math.isinf(h_still[v]):
                # wait here until everybody stands still, then the static path
                nodes.append((v, prev, static_tick, yaw, idx))
                heappush(heap, (static_tick + h_still[v], -static_tick, len(nodes) - 1))
            for w, dk, new_yaw, _sector in moves_from(v, prev, yaw):
                turn = dk - drive_ticks[v, w]
                depart = k
                while depart + turn <= end:
                    nk = depart + dk
                    hw = h[w] if nk < static_tick else h_still[w]
                    if math.isinf(hw) or nk > latest[w]:
                        break              # leaving later only arrives later
                    if not free_motion(t0 + (depart + turn) * tick, t0 + nk * tick,
                                       points[v], points[w]):
                        depart += 1
                        continue
                    parent = idx
                    if depart > k:         # the wait before the move
                        nodes.append((v, prev, depart, yaw, idx))
                        parent = len(nodes) - 1
                    arrived = interval_end(w, nk, bound(w))
                    if (w, arrived) not in closed:
                        nodes.append((w, v, nk, new_yaw, parent))
                        heappush(heap, (nk + hw, -nk, len(nodes) - 1))
                    # arrivals within that interval of w are no better: leave after it ends
                    depart = max(depart + 1, arrived + 1 - dk)
        return self._no_path(sp.in_the_way, sp.names, sp.others_all, math.isinf(h_still[nodes[0][0]]),
                             t0, t0 + static_tick * tick, expansions)

    @staticmethod
    def _no_path(in_the_way: Set[str], names: Sequence[str], others_all: Sequence[Trajectory],
                 cut_off: bool, t0: float, still_from: float, expansions: int) -> RoadmapPlan:
        """BLOCKED, naming the robots whose trajectories were in the way (all of them when none
        was met), and the ones standing still when where they stand cuts the start off."""
        blocking = in_the_way or set(names)
        if cut_off:
            blocking = blocking | {n for n, o in zip(names, others_all, strict=True)
                                   if o.end_time <= t0}
        return RoadmapPlan(None, "no collision-free path: the trajectories of %s block every way "
                           "to the goal until t=%.1f s, and then where they stand cuts it off"
                           % (", ".join(sorted(blocking)), still_from), expansions,
                           outcome=Outcome.BLOCKED, blocking=blocking)

    def _latest_ticks(self, goal: int, others: Sequence[Trajectory], keep: Sequence[float],
                      t0: float, disabled: Collection[Tuple[int, int]]) -> List[float]:
        """For every vertex, the latest tick (from t0) at which the robot may be there and still
        reach the goal, counting only where the others park for good, each from its last pose's
        time (inf: any time; negative: never). A relaxation of the search -- the others' motion
        is left out, a drive takes its length at full speed without turns, and an edge need only
        be entered before a robot parks beside it -- so a state later than this cannot lead to
        the goal: the search drops it. Without it, a goal that the others' parkings cut off
        later (a corridor's end behind a robot that parks in it) costs a search of every vertex
        at every tick up to the others' last arrival before the request is refused."""
        rm, lim = self.roadmap, self.limits
        tick = lim.tick
        n = rm.num_vertices
        vertex_from = [math.inf] * n             # the tick from which a vertex is parked beside
        edge_from: Dict[Tuple[int, int], float] = {}   # (a < b) -> the tick from which it is
        for other, limit in zip(others, keep, strict=True):
            since = (other.end_time - t0) / tick
            px, py = other.goal
            for a, b in rm.edges_near(other.goal, limit - EPS):
                if since < edge_from.get((a, b), math.inf):
                    edge_from[a, b] = since
            for v, (x, y) in enumerate(rm.points):
                if since < vertex_from[v] and math.hypot(x - px, y - py) < limit - EPS:
                    vertex_from[v] = since
        latest = [-math.inf] * n
        latest[goal] = vertex_from[goal]
        heap = [(-latest[goal], goal)]
        while heap:
            negative, w = heappop(heap)
            lw = -negative
            if lw < latest[w]:
                continue
            for v, length in rm.adjacency[w].items():
                if (v, w) in disabled:              # no driving from v to w
                    continue
                drive = int(math.floor(length / lim.speed / tick + 1e-9))
                candidate = min(lw - drive, edge_from.get((v, w) if v < w else (w, v), math.inf),
                                vertex_from[v])
                if candidate > latest[v] + EPS:
                    latest[v] = candidate
                    heappush(heap, (-candidate, v))
        return latest

    def _still_tail(self, nodes: List[_Node], idx: int, still_dist: List[float],
                    disabled: Collection[Tuple[int, int]] = ()) -> int:
        """Extend the node chain ending at `idx` along the shortest roadmap path of `still_dist`
        (turn, then drive each edge) to the goal; the index of the last node."""
        rm, lim = self.roadmap, self.limits
        turn_rate = lim.turn_speed * lim.tick
        v, _, k, yaw, _ = nodes[idx]
        while still_dist[v] > 0:
            w, length = min(((w, length) for w, length in rm.adjacency[v].items()
                             if (v, w) not in disabled
                             and abs(still_dist[w] + length - still_dist[v]) < 1e-9),
                            key=lambda e: still_dist[e[0]])
            (px, py), (qx, qy) = rm.points[v], rm.points[w]
            new_yaw = math.atan2(qy - py, qx - px)
            turn = abs(wrap_angle(new_yaw - yaw))
            k += int(math.ceil(turn / turn_rate - 1e-6)) + self._ticks(length / lim.speed)
            nodes.append((w, v, k, new_yaw, idx))
            idx, v, yaw = len(nodes) - 1, w, new_yaw
        return idx

    def _result(self, nodes: Sequence[_Node], idx: int, t0: float, expansions: int) -> RoadmapPlan:
        chain: List[_Node] = []
        while idx >= 0:
            chain.append(nodes[idx])
            idx = nodes[idx][4]
        chain.reverse()
        rm, tick, lim = self.roadmap, self.limits.tick, self.limits
        v0, _, k0, yaw0, _ = chain[0]
        x, y = rm.points[v0]
        poses = [TimedPose(t0 + k0 * tick, x, y, yaw0)]
        vertices = [v0]
        for (pv, _, _, pyaw, _), (v, _, k, yaw, _) in pairwise(chain):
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


@dataclass
class _Request:
    """A request past the checks before the search: its vertices and the other robots."""
    s: int
    g: int
    dist: List[float]               # roadmap distance to g, per vertex
    names: List[str]                # the other robots ...
    others: List[Trajectory]        # ... their trajectories ...
    keep: List[float]               # ... and the distance to keep from each


@dataclass
class _Space:
    """What both searches share, built once per request by plan: the open list, the bounds and
    heuristics, and the closures over the other robots' trajectories."""
    nodes: List[_Node]
    heap: List[Tuple[float, int, int]]
    g: int
    t0: float
    static_tick: int
    h: List[float]
    h_still: List[float]
    latest: List[float]
    drive_ticks: Dict[Tuple[int, int], int]
    moves_from: Callable[[int, int, float], List[_Move]]
    free_motion: Callable[[float, float, Point, Point], bool]
    parks_safely: Callable[[float], bool]
    still_dist: List[float]
    disabled: Collection[Tuple[int, int]]
    in_the_way: Set[str]            # filled by the checks: the robots met in the way
    names: Sequence[str]
    others_all: Sequence[Trajectory]


def _sectors(bins: int) -> Callable[[float], int]:
    """sector(yaw): which of `bins` heading sectors a yaw falls in."""
    width = 2 * math.pi / bins

    def sector(yaw: float) -> int:
        return 0 if bins == 1 else int((yaw + math.pi) / width) % bins

    return sector


def _still_checker(points: Sequence[Point],
                   still_points: Sequence[Tuple[Point, float]]) -> Callable[[int, int], bool]:
    """clear_of_still(v, w): does edge (v, w) keep the distance from every robot standing still?"""
    # (v, w) -> keeps the safety distance from the still robots
    edge_clear: Dict[Tuple[int, int], bool] = {}

    def clear_of_still(v: int, w: int) -> bool:
        ok = edge_clear.get((v, w))
        if ok is None:
            (ax, ay), (bx, by) = points[v], points[w]
            ok = edge_clear[v, w] = edge_clear[w, v] = all(
                point_segment_distance(px, py, ax, ay, bx, by) >= limit - EPS
                for (px, py), limit in still_points)
        return ok

    return clear_of_still


def _motion_checks(others: List[Trajectory], names: Sequence[str], safety: float, goal: Point,
                   in_the_way: Set[str]) -> Tuple[Callable[[float, float, Point, Point], bool],
                                                  Callable[[float], bool]]:
    """(free_motion, parks_safely) against the moving robots; each adds the robot that refused
    a motion to `in_the_way`."""
    motion_index = MotionIndex(others)

    def free_motion(ta: float, tb: float, a: Point, b: Point) -> bool:
        xmin, xmax = (a[0], b[0]) if a[0] <= b[0] else (b[0], a[0])
        ymin, ymax = (a[1], b[1]) if a[1] <= b[1] else (b[1], a[1])
        for k in motion_index.near(ta, tb, xmin, ymin, xmax, ymax, safety):
            if others[k].min_distance_to_motion(ta, tb, a, b) < safety - EPS:
                in_the_way.add(names[k])
                return False
        return True

    def parks_safely(t: float) -> bool:
        for k, other in enumerate(others):
            if other.min_distance_after(t, goal) < safety - EPS:
                in_the_way.add(names[k])
                return False
        return True

    return free_motion, parks_safely


def _interval_ends(points: Sequence[Point], free_motion: Callable[[float, float, Point, Point], bool],
                   t0: float, tick: float) -> Callable[[int, int, int], int]:
    """interval_end(v, k, limit): the last tick K <= limit with standing at v free over [k, K]
    (k when it is not), memoized per (v, k)."""
    ends: Dict[Tuple[int, int], int] = {}

    def interval_end(v: int, k: int, limit: int) -> int:
        if limit <= k:
            return k
        known = ends.get((v, k))
        if known is None:
            known = ends[v, k] = scan_end(v, k, limit)
        return known

    def scan_end(v: int, k: int, limit: int) -> int:
        p = points[v]
        lo, step = k, 1
        while True:
            nxt = min(lo + step, limit)
            if not free_motion(t0 + lo * tick, t0 + nxt * tick, p, p):
                hi = nxt
                break
            lo = nxt
            if lo >= limit:
                return lo
            step *= 2
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if free_motion(t0 + lo * tick, t0 + mid * tick, p, p):
                lo = mid
            else:
                hi = mid
        return lo

    return interval_end
