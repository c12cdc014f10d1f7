"""The graph the complete search runs on: vertices 0..size-1, undirected unit-cost edges.

One class serves both backends: `MapfGraph.from_grid` turns the grid backend's free cells into
vertices (4-connected, in the order of grid.NEIGHBOURS), `MapfGraph(neighbours)` takes any
adjacency (the roadmap backend's graph later). Vertex ids are dense so that the search can keep
per-vertex state in flat lists instead of dicts.
"""
from __future__ import annotations

from array import array
from typing import List, Optional, Sequence, Tuple

from ..cells import NEIGHBOURS, Cell, Grid


class GraphError(ValueError):
    """The adjacency or a vertex/cell handed to the graph is invalid; the message says which."""


class MapfGraph:
    """Undirected graph with integer vertices; `neighbours[v]` is a tuple of vertex ids."""

    __slots__ = ("neighbours", "size", "name", "_grid", "_cell_of", "_vertex_of")

    def __init__(self, neighbours: Sequence[Sequence[int]], name: str = "graph"):
        size = len(neighbours)
        if size == 0:
            raise GraphError("graph %s has no vertices" % name)
        adjacency: List[Tuple[int, ...]] = []
        for v, row in enumerate(neighbours):
            seen = set()
            for u in row:
                if not isinstance(u, int) or not 0 <= u < size:
                    raise GraphError("graph %s: vertex %d has neighbour %r outside 0..%d"
                                     % (name, v, u, size - 1))
                if u == v:
                    raise GraphError("graph %s: vertex %d lists itself as a neighbour (waiting is "
                                     "implicit)" % (name, v))
                if u in seen:
                    raise GraphError("graph %s: vertex %d lists neighbour %d twice" % (name, v, u))
                seen.add(u)
            adjacency.append(tuple(row))
        for v, row in enumerate(adjacency):
            for u in row:
                if v not in adjacency[u]:
                    raise GraphError("graph %s: edge %d -> %d has no reverse edge %d -> %d (edges "
                                     "must be undirected)" % (name, v, u, u, v))
        self.neighbours: List[Tuple[int, ...]] = adjacency
        self.size = size
        self.name = name
        self._grid: Optional[Grid] = None
        self._cell_of: Optional[array[int]] = None
        self._vertex_of: Optional[array[int]] = None

    @classmethod
    def from_grid(cls, grid: Grid) -> "MapfGraph":
        """Free cells of `grid` become vertices in cell-id order; moves are the 4 grid moves."""
        free = grid.free
        width, height = grid.width, grid.height
        vertex_of = array("i", [-1]) * (width * height)
        cell_of = array("i")
        for cid in range(width * height):
            if free[cid]:
                vertex_of[cid] = len(cell_of)
                cell_of.append(cid)
        if not cell_of:
            raise GraphError("grid %s has no free cell" % grid.name)
        neighbours: List[Tuple[int, ...]] = []
        for cid in cell_of:
            x, y = cid % width, cid // width
            row = []
            for dx, dy in NEIGHBOURS:
                nx, ny = x + dx, y + dy
                if 0 <= nx < width and 0 <= ny < height and free[ny * width + nx]:
                    row.append(vertex_of[ny * width + nx])
            neighbours.append(tuple(row))
        graph = cls.__new__(cls)
        graph.neighbours = neighbours       # symmetric by construction: skip the O(E) check
        graph.size = len(cell_of)
        graph.name = grid.name
        graph._grid = grid
        graph._cell_of = cell_of
        graph._vertex_of = vertex_of
        return graph

    @property
    def grid(self) -> Optional[Grid]:
        """The grid this graph was built from (None for a general adjacency)."""
        return self._grid

    def vertex(self, cell: Cell) -> int:
        """The vertex of a free grid cell (grid graphs only)."""
        if self._grid is None or self._vertex_of is None:
            raise GraphError("graph %s was not built from a grid: it has no cells" % self.name)
        if not self._grid.in_bounds(cell):
            raise GraphError("grid %s: cell %s is outside %dx%d"
                             % (self.name, cell, self._grid.width, self._grid.height))
        v = self._vertex_of[self._grid.cell_id(cell)]
        if v < 0:
            raise GraphError("grid %s: cell %s is blocked" % (self.name, cell))
        return v

    def cell(self, vertex: int) -> Cell:
        """The grid cell of a vertex (grid graphs only)."""
        if self._grid is None or self._cell_of is None:
            raise GraphError("graph %s was not built from a grid: it has no cells" % self.name)
        if not 0 <= vertex < self.size:
            raise GraphError("grid %s: vertex %d outside 0..%d" % (self.name, vertex, self.size - 1))
        return self._grid.cell_of(self._cell_of[vertex])

    def cells(self, path: Sequence[int]) -> List[Cell]:
        """A vertex path as grid cells."""
        return [self.cell(v) for v in path]
