"""Motion models: search states, their one-step successors, and exact per-goal heuristics.

Every move takes one time step. A state is an int: the cell id (four_connected) or
cell id * 4 + heading (heading; 0 = +x east, 1 = +y north, 2 = -x west, 3 = -y south).
Successor lists are precomputed once per grid so the search loop only indexes lists.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import Collection, List, Optional, Tuple

from ..cells import NEIGHBOURS, Cell, Grid
from ..navigator import FORWARD, TURN_LEFT, TURN_RIGHT, WAIT, Move

UNREACHABLE = 1 << 30


class MotionModel:
    name = "abstract"

    def __init__(self, grid: Grid, heuristic_cache_states: int = 8_000_000) -> None:
        self.grid = grid
        self.num_states = 0
        self.cell_of: List[int] = []          # state -> cell id
        self.succ: List[Tuple[int, ...]] = []  # state -> successor states (wait included)
        self._build()
        self._pred: Optional[List[List[int]]] = None
        # Bounded so den520d-sized maps do not keep a distance table for every goal.
        self._cache: "OrderedDict[int, Tuple[List[int], int]]" = OrderedDict()
        self._cache_cap = max(16, heuristic_cache_states // max(1, self.num_states))

    def _build(self) -> None:
        raise NotImplementedError

    def state(self, cell: Cell, heading: Optional[int] = 0) -> int:
        raise NotImplementedError

    def heading_of(self, state: int) -> Optional[int]:
        return None

    def goal_states(self, goal_cell_id: int) -> Tuple[int, ...]:
        raise NotImplementedError

    def move_kind(self, a: int, b: int) -> Move:
        if self.cell_of[a] != self.cell_of[b]:
            return FORWARD
        if a == b:
            return WAIT
        ha, hb = self.heading_of(a), self.heading_of(b)
        assert ha is not None      # two states of one cell: a model with headings
        return TURN_LEFT if (ha + 1) % 4 == hb else TURN_RIGHT

    def predecessors(self) -> List[List[int]]:
        """state -> states with a move (not a wait) into it; built once, on first use."""
        if self._pred is None:
            pred: List[List[int]] = [[] for _ in range(self.num_states)]
            for s, nexts in enumerate(self.succ):
                for n in nexts:
                    if n != s:
                        pred[n].append(s)
            self._pred = pred
        return self._pred

    def backward_distances(self, goal_cell: int,
                           blocked_cells: Collection[int] = ()) -> Tuple[List[int], int]:
        """Breadth-first cost-to-go of every state to any state at cell id `goal_cell`, never
        stepping through a cell id in `blocked_cells`; and the largest finite value."""
        pred = self.predecessors()
        cell_of = self.cell_of
        dist = [UNREACHABLE] * self.num_states
        frontier = list(self.goal_states(goal_cell))
        for s in frontier:
            dist[s] = 0
        d = 0
        while frontier:
            d += 1
            nxt = []
            for s in frontier:
                for p in pred[s]:
                    if dist[p] == UNREACHABLE and cell_of[p] not in blocked_cells:
                        dist[p] = d
                        nxt.append(p)
            frontier = nxt
        return dist, (d - 1 if d > 0 else 0)

    def distances_to(self, goal: Cell) -> Tuple[List[int], int]:
        """Exact static cost-to-go of every state to any state at `goal` (walls only), and the
        largest finite value; UNREACHABLE where the goal cannot be reached."""
        gid = self.grid.cell_id(goal)
        hit = self._cache.get(gid)
        if hit is not None:
            self._cache.move_to_end(gid)
            return hit
        dist, deepest = self.backward_distances(gid)
        result = (dist, deepest)
        self._cache[gid] = result
        if len(self._cache) > self._cache_cap:
            self._cache.popitem(last=False)
        return result


class FourConnected(MotionModel):
    """Move to one of the four neighbour cells, or wait (the MAPF literature's model)."""
    name = "four_connected"

    def _build(self) -> None:
        g = self.grid
        w, h, free = g.width, g.height, g.free
        self.num_states = w * h
        self.cell_of = list(range(w * h))
        succ: List[Tuple[int, ...]] = []
        for c in range(w * h):
            if not free[c]:
                succ.append(())
                continue
            x, y = c % w, c // w
            nexts: List[int] = [c]
            for dx, dy in NEIGHBOURS:
                nx, ny = x + dx, y + dy
                if 0 <= nx < w and 0 <= ny < h and free[ny * w + nx]:
                    nexts.append(ny * w + nx)
            succ.append(tuple(nexts))
        self.succ = succ

    def state(self, cell: Cell, heading: Optional[int] = 0) -> int:
        return self.grid.cell_id(cell)

    def goal_states(self, goal_cell_id: int) -> Tuple[int, ...]:
        return (goal_cell_id,)


class HeadingModel(MotionModel):
    """The grid robot with a heading: forward one cell, turn left 90 deg, turn right 90 deg, or wait."""
    name = "heading"

    def _build(self) -> None:
        g = self.grid
        w, h, free = g.width, g.height, g.free
        self.num_states = 4 * w * h
        self.cell_of = [s >> 2 for s in range(self.num_states)]
        succ: List[Tuple[int, ...]] = []
        for s in range(self.num_states):
            c, hd = s >> 2, s & 3
            if not free[c]:
                succ.append(())
                continue
            x, y = c % w, c // w
            dx, dy = NEIGHBOURS[hd]
            nexts = [s, (c << 2) | ((hd + 1) & 3), (c << 2) | ((hd - 1) & 3)]
            nx, ny = x + dx, y + dy
            if 0 <= nx < w and 0 <= ny < h and free[ny * w + nx]:
                nexts.insert(0, ((ny * w + nx) << 2) | hd)
            succ.append(tuple(nexts))
        self.succ = succ

    def state(self, cell: Cell, heading: Optional[int] = 0) -> int:
        if heading not in (0, 1, 2, 3):
            raise ValueError("heading %r: expected 0 (east), 1 (north), 2 (west) or 3 (south)"
                             % (heading,))
        return (self.grid.cell_id(cell) << 2) | heading

    def heading_of(self, state: int) -> Optional[int]:
        return state & 3

    def goal_states(self, goal_cell_id: int) -> Tuple[int, ...]:
        return tuple((goal_cell_id << 2) | hd for hd in range(4))


MODELS = {FourConnected.name: FourConnected, HeadingModel.name: HeadingModel}


def make_model(name: str, grid: Grid) -> MotionModel:
    if name not in MODELS:
        raise ValueError("unknown motion model '%s' (known: %s)" % (name, ", ".join(sorted(MODELS))))
    return MODELS[name](grid)
