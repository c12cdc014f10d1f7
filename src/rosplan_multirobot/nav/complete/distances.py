"""Per-goal distance tables, computed lazily by a resumable breadth-first search from the goal.

A table only grows as far as the search asks: PIBT needs the distances of an agent's current
vertex and its neighbours, so the BFS from the goal stops at the level just past them and
resumes when an agent is pushed further away. Tables are kept per goal vertex in
`DistanceTables` and shared by every agent and every search on the same graph.
"""
from __future__ import annotations

from array import array
from typing import Dict, List

from .graph import MapfGraph


class DistanceTable:
    """Exact hop distances to `goal`.

    `dist[v]` is exact for every v with dist[v] < radius (all BFS levels up to `radius` are
    complete); every other entry is `unknown` (== graph size, larger than any distance) until
    the BFS reaches it. Once the BFS has covered the goal's component, radius exceeds any
    entry and an `unknown` left over means unreachable.
    """

    __slots__ = ("goal", "dist", "radius", "unknown", "_frontier", "_neighbours")

    def __init__(self, graph: MapfGraph, goal: int):
        if not 0 <= goal < graph.size:
            raise ValueError("graph %s: goal vertex %d outside 0..%d" % (graph.name, goal, graph.size - 1))
        self.goal = goal
        self.unknown = graph.size
        self.dist = array("i", [graph.size]) * graph.size
        self.dist[goal] = 0
        self.radius = 1                  # level 0 (the goal) is complete: exact below 1
        self._frontier: List[int] = [goal]
        self._neighbours = graph.neighbours

    @property
    def complete(self) -> bool:
        return not self._frontier

    def _grow(self) -> None:
        """Complete one more BFS level."""
        dist, unknown, neighbours = self.dist, self.unknown, self._neighbours
        level = self.radius
        nxt: List[int] = []
        push = nxt.append
        for v in self._frontier:
            for u in neighbours[v]:
                if dist[u] == unknown:
                    dist[u] = level
                    push(u)
        self._frontier = nxt
        # past the last level nothing can be learned: make every entry count as exact
        self.radius = level + 1 if nxt else 2 * unknown + 2

    def get(self, v: int) -> int:
        """The distance of v to the goal (`unknown` if unreachable)."""
        dist = self.dist
        while dist[v] >= self.radius:
            self._grow()
        return dist[v]

    def ensure_around(self, v: int) -> None:
        """Make the distances of v and all its neighbours exact (they are at most dist[v] + 1)."""
        d = self.get(v)
        while d + 1 >= self.radius:
            self._grow()


class DistanceTables:
    """Distance tables of one graph, one per goal vertex, made on first use and kept."""

    def __init__(self, graph: MapfGraph):
        self.graph = graph
        self._tables: Dict[int, DistanceTable] = {}

    def table(self, goal: int) -> DistanceTable:
        t = self._tables.get(goal)
        if t is None:
            t = self._tables[goal] = DistanceTable(self.graph, goal)
        return t

    def distance(self, source: int, goal: int) -> int:
        """Hop distance from source to goal (graph size if unreachable)."""
        return self.table(goal).get(source)

    def __len__(self) -> int:
        return len(self._tables)
