"""Per-goal distance tables, computed lazily by a resumable breadth-first search from the goal.

A table only grows as far as it is asked: the BFS from the goal stops at the level just past
the vertex queried and resumes when a farther one is asked. Tables are kept per goal vertex in
`DistanceTables` and shared by every agent and every search on the same graph.

The search itself reads distances from `DistanceTables.matrix`: full BFS rows, one per goal,
computed on a goal's first use by a numpy BFS over a batch of goals at once and kept. In pure
Python the lazy BFS was 70% of the time of 1,000 agents on den520d (one Python-level visit per
vertex and goal, 28 million); the batched one does the same visits in a few hundred array
operations per batch, and the rows let PIBT rank every agent's candidates in one gather.
"""
from __future__ import annotations

from array import array
from typing import Dict, List, Sequence

import numpy as np
import numpy.typing as npt

from ..cells import NEIGHBOURS
from .graph import MapfGraph

# Elements per BFS batch (goals x vertices): bounds the claim array to 16 MB on any graph
BATCH_ELEMENTS = 1 << 22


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


def padded_neighbours(graph: MapfGraph) -> npt.NDArray[np.int64]:
    """(size + 1) x max-degree neighbour table; missing entries and the extra last row hold the
    sentinel vertex `graph.size` (a column of the distance rows that is never a real vertex).

    On a grid graph column d is the neighbour in direction d (grid.NEIGHBOURS), so that no
    vertex appears twice in a column: `bfs_rows` then needs no de-duplication."""
    size = graph.size
    grid = graph.grid
    if grid is not None:
        table = np.full((size + 1, len(NEIGHBOURS)), size, dtype=np.int64)
        for v in range(size):
            x, y = graph.cell(v)
            for d, (dx, dy) in enumerate(NEIGHBOURS):
                c = (x + dx, y + dy)
                if grid.in_bounds(c) and grid.is_free(c):
                    table[v, d] = graph.vertex(c)
        return table
    width = max(1, max(len(row) for row in graph.neighbours))
    table = np.full((size + 1, width), size, dtype=np.int64)
    for v, row in enumerate(graph.neighbours):
        table[v, :len(row)] = row
    return table


def columns_injective(neighbours: npt.NDArray[np.int64], sentinel: int) -> bool:
    """True if no real vertex appears twice in any column of the padded table."""
    for d in range(neighbours.shape[1]):
        col = neighbours[:, d]
        col = col[col != sentinel]
        if np.unique(col).size != col.size:
            return False
    return True


def distance_dtype(graph: MapfGraph) -> type:
    """int16 when every distance, `unknown` (size) and the sentinel (size + 1) fit, else int32."""
    return np.int16 if graph.size + 1 <= np.iinfo(np.int16).max else np.int32


def bfs_rows(graph: MapfGraph, goals: Sequence[int], neighbours: npt.NDArray[np.int64],
             dtype: type) -> npt.NDArray[np.signedinteger]:
    """Exact hop distances to each goal: row k, column v = distance of v to goals[k]; `size`
    where unreachable; the extra column `size` (the sentinel vertex) holds size + 1.

    All goals of the batch advance one BFS level per loop over a flat (goal, vertex) index,
    so the Python-level cost is per level, not per vertex."""
    size = graph.size
    width = size + 1
    unknown = size
    rows: npt.NDArray[np.signedinteger] = np.full((len(goals), width), unknown, dtype=dtype)
    rows[:, size] = size + 1             # the sentinel is never unknown: never expanded
    flat = rows.reshape(-1)
    # int32 indices (a batch has at most BATCH_ELEMENTS entries): half the memory traffic
    nbrs = neighbours.astype(np.int32)
    injective = columns_injective(neighbours, size)
    claim = np.zeros(0 if injective else len(goals) * width, dtype=np.int32)
    ids = np.arange(0, dtype=np.int32)
    vertex = np.asarray(goals, dtype=np.int32)
    base = np.arange(len(goals), dtype=np.int32) * np.int32(width)   # row offset per entry
    flat[base + vertex] = 0
    level = 0
    while vertex.size:
        level += 1
        next_v, next_b = [], []
        # one column at a time, marking as we go: a vertex reached through an earlier column
        # is no longer unknown for the later ones, and within an injective column every
        # candidate is distinct, so the next frontier holds each vertex once
        for d in range(nbrs.shape[1]):
            cand_v = nbrs[vertex, d]
            cand = cand_v + base
            fresh = flat[cand] == unknown
            cand = cand[fresh]
            if not cand.size:
                continue
            cand_v = cand_v[fresh]
            cand_b = base[fresh]
            if not injective:
                # keep the one entry per vertex whose write to `claim` survived
                n = cand.size
                if n > ids.size:
                    ids = np.arange(max(n, 2 * ids.size), dtype=np.int32)
                claim[cand] = ids[:n]
                keep = claim[cand] == ids[:n]
                cand, cand_v, cand_b = cand[keep], cand_v[keep], cand_b[keep]
            flat[cand] = level
            next_v.append(cand_v)
            next_b.append(cand_b)
        if not next_v:
            break
        vertex = np.concatenate(next_v)
        base = np.concatenate(next_b)
    return rows


class DistanceTables:
    """Distance tables of one graph, one per goal vertex, made on first use and kept."""

    def __init__(self, graph: MapfGraph):
        self.graph = graph
        self._tables: Dict[int, DistanceTable] = {}
        self._rows: Dict[int, npt.NDArray[np.signedinteger]] = {}
        self._neighbours: npt.NDArray[np.int64] | None = None
        self.dtype = distance_dtype(graph)

    @property
    def neighbours(self) -> npt.NDArray[np.int64]:
        """The graph's padded neighbour table (see `padded_neighbours`), made once."""
        if self._neighbours is None:
            self._neighbours = padded_neighbours(self.graph)
        return self._neighbours

    def matrix(self, goals: Sequence[int]) -> npt.NDArray[np.signedinteger]:
        """len(goals) x (size + 1) exact distances, row k to goals[k] (see `bfs_rows`); rows of
        goals not seen before are computed now, in batches, and kept for later calls."""
        size = self.graph.size
        for g in goals:
            if not 0 <= g < size:
                raise ValueError("graph %s: goal vertex %d outside 0..%d" % (self.graph.name, g, size - 1))
        missing = list(dict.fromkeys(g for g in goals if g not in self._rows))
        per_batch = max(1, BATCH_ELEMENTS // (size + 1))
        for i in range(0, len(missing), per_batch):
            batch = missing[i:i + per_batch]
            rows = bfs_rows(self.graph, batch, self.neighbours, self.dtype)
            for k, g in enumerate(batch):
                self._rows[g] = rows[k]
        if not goals:
            return np.zeros((0, size + 1), dtype=self.dtype)
        return np.stack([self._rows[g] for g in goals])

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
