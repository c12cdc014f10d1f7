"""Roadmap: an undirected graph over a world's free space for a disc-shaped robot, built with
OMPL's PRM (k nearest neighbours) and a seeded sampler, with every waypoint connected to it.

Reproducible: the sampler draws from numpy's generator seeded by RoadmapParams.seed and the
roadmap grows to an exact milestone count (single-threaded growRoadmap, no wall-clock limit),
so the same world and parameters give the same graph. Half the samples are uniform over the free
space, half come from a bridge test (the midpoint of two blocked points close to each other),
which lands in the narrow one-cell corridors that uniform sampling almost never hits.

Building takes seconds; RoadmapCache keeps roadmaps in memory and as JSON files under
build/cache/roadmap, keyed by a hash of the blocked cells, the waypoints and the parameters.
"""
from __future__ import annotations

import hashlib
import heapq
import json
import math
import os
from dataclasses import asdict, dataclass, replace
from typing import Any, Collection, Dict, FrozenSet, List, Optional, Sequence, Set, Tuple, Union

import numpy as np

from ...world import World
from .geometry import FreeSpace, Point, point_segment_distance

CACHE_FORMAT = 2   # bump when sampling or linking changes: old cache files then miss


@dataclass(frozen=True)
class RoadmapParams:
    robot_radius: float = 0.18     # TurtleBot 2
    margin: float = 0.03           # kept from walls on top of the radius
    milestones: int = 300          # sampled vertices (waypoints come on top)
    neighbours: int = 8            # PRM connects each milestone to its k nearest
    connect_radius: float = 1.0    # m; waypoints and attached points link to visible vertices within
    connect_max: int = 10          # ... at most this many, nearest first
    bridge_fraction: float = 0.5   # share of samples from the bridge test
    bridge_sigma: float = 0.3      # m; spread of the bridge test's second point
    seed: int = 1

    @property
    def clearance(self) -> float:
        return self.robot_radius + self.margin


class Roadmap:
    def __init__(self, points: List[Point], edges: Sequence[Tuple[int, int]],
                 waypoints: Dict[str, int], free: FreeSpace, params: RoadmapParams,
                 key: str = ""):
        self.points = [(float(x), float(y)) for x, y in points]
        self.adjacency: List[Dict[int, float]] = [dict() for _ in self.points]
        # (x, y, distance) -> the edges (a < b) passing closer than distance to (x, y): robots
        # standing still recur in every search of a batch (cleared when an edge is added)
        self._near_edges: Dict[Tuple[float, float, float], FrozenSet[Tuple[int, int]]] = {}
        for a, b in edges:
            self._link(a, b)
        self.waypoints = dict(waypoints)
        self.free = free
        self.params = params
        self.key = key

    NEAR_EDGES_CACHED = 4096      # points whose near edges are kept at most

    def edges_near(self, point: Point, distance: float) -> FrozenSet[Tuple[int, int]]:
        """The edges (a, b), a < b, that pass closer than `distance` to `point`."""
        key = (float(point[0]), float(point[1]), float(distance))
        found = self._near_edges.get(key)
        if found is None:
            px, py = key[0], key[1]
            points, near = self.points, []
            for a, nb in enumerate(self.adjacency):
                ax, ay = points[a]
                for b in nb:
                    if a < b:
                        bx, by = points[b]
                        # the segment's bounding box first: most edges are far away
                        if (min(ax, bx) - distance < px < max(ax, bx) + distance
                                and min(ay, by) - distance < py < max(ay, by) + distance
                                and point_segment_distance(px, py, ax, ay, bx, by) < distance):
                            near.append((a, b))
            if len(self._near_edges) >= self.NEAR_EDGES_CACHED:
                self._near_edges.clear()
            found = self._near_edges[key] = frozenset(near)
        return found

    def _link(self, a: int, b: int) -> None:
        if a == b:
            return
        if b not in self.adjacency[a]:
            self._near_edges.clear()
        d = math.dist(self.points[a], self.points[b])
        self.adjacency[a][b] = d
        self.adjacency[b][a] = d

    @property
    def num_vertices(self) -> int:
        return len(self.points)

    @property
    def num_edges(self) -> int:
        return sum(len(a) for a in self.adjacency) // 2

    def edges(self) -> List[Tuple[int, int]]:
        return [(a, b) for a, nb in enumerate(self.adjacency) for b in nb if a < b]

    def vertex_at(self, point: Point, tolerance: float = 1e-6) -> Optional[int]:
        for i, p in enumerate(self.points):
            if abs(p[0] - point[0]) <= tolerance and abs(p[1] - point[1]) <= tolerance:
                return i
        return None

    def attach(self, point: Point) -> int:
        """The vertex at `point`, adding it (linked to every vertex within connect_radius that it
        sees, or the nearest visible one) if needed. Raises ValueError if the point is not free
        or sees no vertex."""
        found = self.vertex_at(point)
        if found is not None:
            return found
        if not self.free.point_free(*point):
            raise ValueError("point (%.3f, %.3f) is not free for a robot of radius %.2f m + "
                             "%.2f m margin" % (point[0], point[1], self.params.robot_radius,
                                                self.params.margin))
        links = _visible_neighbours(self.points, point, self.free, self.params.connect_radius,
                                    self.params.connect_max)
        if not links:
            raise ValueError("point (%.3f, %.3f) sees no roadmap vertex" % point)
        self.points.append((float(point[0]), float(point[1])))
        self.adjacency.append({})
        v = len(self.points) - 1
        for u in links:
            self._link(u, v)
        return v

    def components(self) -> List[int]:
        """Connected-component label of every vertex."""
        label = [-1] * self.num_vertices
        for s in range(self.num_vertices):
            if label[s] >= 0:
                continue
            label[s] = s
            stack = [s]
            while stack:
                u = stack.pop()
                for w in self.adjacency[u]:
                    if label[w] < 0:
                        label[w] = s
                        stack.append(w)
        return label

    def distances_to(self, goal: int, obstacles: Sequence[Point] = (),
                     clearance: Union[float, Sequence[float]] = 0.0,
                     disabled: Collection[Tuple[int, int]] = ()) -> List[float]:
        """Shortest roadmap length (m) from every vertex to `goal` (Dijkstra; inf if cut off),
        never along an edge that passes closer than `clearance` (one for all, or one per
        obstacle) to one of the `obstacles` (robots standing still) nor along a `disabled`
        edge (closed doors; (a, b) forbids driving from a to b)."""
        clearances = ([float(clearance)] * len(obstacles) if isinstance(clearance, (int, float))
                      else [float(c) for c in clearance])
        if len(clearances) != len(obstacles):
            raise ValueError("%d clearances for %d obstacles" % (len(clearances), len(obstacles)))
        blocked: Set[Tuple[int, int]] = set()
        for point, c in zip(obstacles, clearances, strict=True):
            blocked |= self.edges_near(point, c)
        dist = [math.inf] * self.num_vertices
        dist[goal] = 0.0
        heap = [(0.0, goal)]
        while heap:
            d, u = heapq.heappop(heap)
            if d > dist[u]:
                continue
            for w, length in self.adjacency[u].items():
                if disabled and (w, u) in disabled:   # the robot drives from w to u
                    continue
                if blocked and ((u, w) if u < w else (w, u)) in blocked:
                    continue
                nd = d + length
                if nd < dist[w]:
                    dist[w] = nd
                    heapq.heappush(heap, (nd, w))
        return dist

    def to_json(self) -> Dict[str, Any]:
        return {"format": CACHE_FORMAT, "key": self.key, "params": asdict(self.params),
                "points": self.points, "edges": self.edges(), "waypoints": self.waypoints}


def _visible_neighbours(points: Sequence[Point], p: Point, free: FreeSpace, radius: float,
                        limit: int) -> List[int]:
    order = sorted(range(len(points)), key=lambda i: math.dist(points[i], p))
    within: List[int] = []
    for i in order:
        if math.dist(points[i], p) > radius or len(within) >= limit:
            break
        if free.segment_free(p, points[i]):
            within.append(i)
    if within:
        return within
    for i in order:   # nothing close: the nearest vertex it sees at all
        if free.segment_free(p, points[i]):
            return [i]
    return []


def world_key(world: World, params: RoadmapParams, open_doors: Optional[Sequence[str]] = None) -> str:
    """Hash of what the roadmap depends on: blocked cells, size, resolution, origin, waypoints,
    parameters (not the world's file name, so renaming a file keeps its cache)."""
    content = {
        "format": CACHE_FORMAT,
        "size": [world.width, world.height], "resolution": world.resolution,
        "origin": list(world.origin), "blocked": sorted(map(list, world.blocked(open_doors))),
        "waypoints": sorted([n, list(c)] for n, c in world.waypoints.items()),
        "params": asdict(params),
    }
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()[:20]


GROWTHS = 4      # times a roadmap that leaves waypoints apart is grown again (x 1.5 milestones)


def build_roadmap(world: World, params: RoadmapParams = RoadmapParams(),
                  open_doors: Optional[Sequence[str]] = None) -> Roadmap:
    """A PRM over the world's free space that joins every two waypoints the grid joins: with
    params.milestones, else grown again with half as many more, up to GROWTHS times (sampling
    may miss a narrow aisle). Deterministic: the same world and parameters give the same
    roadmap."""
    milestones = params.milestones
    for _ in range(GROWTHS + 1):
        roadmap = _build_roadmap(world, replace(params, milestones=milestones), open_doors)
        if _joins_the_waypoints(roadmap, world, open_doors):
            break
        milestones = int(milestones * 1.5)
    roadmap.params = params
    roadmap.key = world_key(world, params, open_doors)
    return roadmap


def _joins_the_waypoints(roadmap: "Roadmap", world: World, open_doors: Optional[Sequence[str]]) -> bool:
    label = roadmap.components()
    for region in world.regions(open_doors):
        found = {label[roadmap.waypoints[w]] for w in region if w in roadmap.waypoints}
        if len(found) > 1:
            return False
    return True


def _build_roadmap(world: World, params: RoadmapParams,
                   open_doors: Optional[Sequence[str]] = None) -> Roadmap:
    """Grow a PRM over the world's free space with OMPL, then link the waypoints to it."""
    from ompl import base as ob  # heavy import, only when building
    from ompl import geometric as og
    from ompl import util as ou
    ou.setLogLevel(ou.LOG_WARN)
    free = FreeSpace.from_world(world, params.clearance, open_doors)
    si = _space_information(ob, free)
    sampler_class = _seeded_sampler_class(ob, free, params)
    samplers: List[Any] = []

    def allocate(space_information: Any) -> Any:
        sampler = sampler_class(space_information)
        samplers.append(sampler)   # keep the Python object alive while OMPL holds it
        return sampler

    si.setValidStateSamplerAllocator(allocate)
    si.setup()
    prm = og.PRM(si)
    prm.setMaxNearestNeighbors(params.neighbours)
    prm.setProblemDefinition(ob.ProblemDefinition(si))
    prm.setup()
    prm.growRoadmapPtc(ob.PlannerTerminationCondition(
        lambda: prm.milestoneCount() >= params.milestones))
    data = ob.PlannerData(si)
    prm.getPlannerData(data)
    points, found = _planner_graph(data)
    # Break the Python <-> C++ reference cycle (OMPL holds the allocator, which holds the
    # sampler, which holds OMPL's space information) so everything is freed now, not leaked.
    data.clear()
    prm.clear()
    si.clearValidStateSamplerAllocator()
    samplers.clear()
    # Our exact segment test has the last word over OMPL's sampled motion check.
    edges = sorted(e for e in found if free.segment_free(points[e[0]], points[e[1]]))
    waypoint_vertex = _link_waypoints(world, params, free, points, edges)
    return Roadmap(points, edges, waypoint_vertex, free, params, world_key(world, params, open_doors))


def _space_information(ob: Any, free: FreeSpace) -> Any:
    """OMPL's plane over the free space's bounds, its states valid where the free space is."""
    xmin, ymin, xmax, ymax = free.bounds
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, xmin)
    bounds.setLow(1, ymin)
    bounds.setHigh(0, xmax)
    bounds.setHigh(1, ymax)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: free.point_free(s[0], s[1]))
    # OMPL's motion check samples at this fraction of the map's extent: about 1 cm, finer than
    # the few centimetres of slack a robot has in a one-cell corridor.
    si.setStateValidityCheckingResolution(0.01 / max(xmax - xmin, ymax - ymin))
    return si


def _seeded_sampler_class(ob: Any, free: FreeSpace, params: RoadmapParams) -> Any:
    """An OMPL valid-state sampler drawing from one RNG seeded with params.seed: uniform free
    points, and a params.bridge_fraction of bridge points (the middle of two nearby points in
    walls, which finds narrow passages)."""
    xmin, ymin, xmax, ymax = free.bounds
    rng = np.random.default_rng(params.seed)

    def uniform() -> Point:
        while True:
            x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
            if free.point_free(x, y):
                return x, y

    def bridge(attempts: int = 200) -> Optional[Point]:
        for _ in range(attempts):
            x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
            if free.point_free(x, y):
                continue
            x2, y2 = x + rng.normal(0, params.bridge_sigma), y + rng.normal(0, params.bridge_sigma)
            if free.point_free(x2, y2):
                continue
            mx, my = (x + x2) / 2, (y + y2) / 2
            if free.point_free(mx, my):
                return mx, my
        return None

    class SeededSampler(ob.ValidStateSampler):  # type: ignore[misc]  # OMPL has no type information
        def sample(self, state: Any) -> bool:
            p = bridge() if rng.random() < params.bridge_fraction else None
            if p is None:
                p = uniform()
            state[0], state[1] = p
            return True

        def sampleNear(self, state: Any, near: Any, distance: float) -> bool:  # noqa: N802  OMPL's name
            return False   # used only by PRM's expansion phase, which we do not run

    return SeededSampler


def _planner_graph(data: Any) -> Tuple[List[Point], Set[Tuple[int, int]]]:
    """OMPL's planner data as points and edges (a, b), a < b, without self-loops."""
    points: List[Point] = []
    for i in range(data.numVertices()):
        s = data.getVertex(i).getState()
        points.append((s[0], s[1]))
    found: Set[Tuple[int, int]] = set()
    for i in range(data.numVertices()):
        for j in data.getEdges(i):
            if i != j:
                found.add((min(i, j), max(i, j)))
    return points, found


def _link_waypoints(world: World, params: RoadmapParams, free: FreeSpace, points: List[Point],
                    edges: List[Tuple[int, int]]) -> Dict[str, int]:
    """Add each waypoint as a vertex linked to the vertices it sees (to `points` and `edges`);
    waypoint -> its vertex. Raises ValueError for a waypoint too near a wall."""
    waypoint_vertex: Dict[str, int] = {}
    for name in sorted(world.waypoints):
        p = world.cell_center(world.waypoints[name])
        if not free.point_free(*p):
            raise ValueError("%s: waypoint %s at (%.2f, %.2f) is closer than %.2f m to a wall"
                             % (world.path, name, p[0], p[1], params.clearance))
        links = _visible_neighbours(points, p, free, params.connect_radius, params.connect_max)
        points.append(p)
        v = len(points) - 1
        edges.extend((u, v) for u in links)
        waypoint_vertex[name] = v
    return waypoint_vertex


class RoadmapCache:
    """Roadmaps per (world content, parameters): in memory, and as JSON under `directory`."""

    def __init__(self, directory: Optional[str] = None) -> None:
        self.directory = directory
        self._memory: Dict[str, Roadmap] = {}
        self.hits = {"memory": 0, "file": 0, "built": 0}

    def get(self, world: World, params: RoadmapParams = RoadmapParams(),
            open_doors: Optional[Sequence[str]] = None) -> Roadmap:
        key = world_key(world, params, open_doors)
        if key in self._memory:
            self.hits["memory"] += 1
            return self._memory[key]
        roadmap = self._load(key, world, params, open_doors)
        if roadmap is not None:
            self.hits["file"] += 1
        else:
            roadmap = build_roadmap(world, params, open_doors)
            self.hits["built"] += 1
            self._save(roadmap)
        self._memory[key] = roadmap
        return roadmap

    def _path(self, key: str) -> Optional[str]:
        return None if self.directory is None else os.path.join(self.directory, key + ".json")

    def _load(self, key: str, world: World, params: RoadmapParams,
              open_doors: Optional[Sequence[str]]) -> Optional[Roadmap]:
        path = self._path(key)
        if path is None or not os.path.exists(path):
            return None
        try:
            with open(path) as f:
                data = json.load(f)
            if data.get("format") != CACHE_FORMAT or data.get("key") != key:
                return None
            free = FreeSpace.from_world(world, params.clearance, open_doors)
            return Roadmap([tuple(p) for p in data["points"]], [tuple(e) for e in data["edges"]],
                           data["waypoints"], free, params, key)
        except (OSError, ValueError, KeyError, TypeError):
            return None   # a corrupt cache file is rebuilt, never trusted

    def _save(self, roadmap: Roadmap) -> None:
        path = self._path(roadmap.key)
        if path is None or self.directory is None:
            return
        os.makedirs(self.directory, exist_ok=True)
        tmp = path + ".tmp%d" % os.getpid()
        with open(tmp, "w") as f:
            json.dump(roadmap.to_json(), f)
        os.replace(tmp, path)


def default_cache_dir() -> str:
    """build/cache/roadmap of the source tree (this file is src/rosplan_multirobot/nav/roadmap/)."""
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.abspath(os.path.join(here, "..", "..", "..", ".."))
    return os.path.join(root, "build", "cache", "roadmap")
