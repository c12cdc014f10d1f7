"""What both backends' bridges to the complete search share: where each robot of an instance
ends (assign_goals: a requester on its goal or a free slot of the goal's waypoint, a standing
robot on its own cell unless a requester needs that one, then on the nearest free cell, its
waypoint's slots first, cells of no waypoint next: it keeps other robots' goals free), and the
search itself on the instance's cells (solve_cells)."""
from __future__ import annotations

from collections import deque
from typing import Callable, Dict, List, Optional, Protocol, Sequence, Set, Tuple

from ..cells import NEIGHBOURS, Cell, Grid
from .graph import MapfGraph
from .lacam import SearchParams, SearchResult, solve
from .params import CompleteParams


class InstanceRobot(Protocol):
    """What goal assignment needs of a robot of the instance."""

    @property
    def robot(self) -> str: ...

    @property
    def start(self) -> Cell: ...

    @property
    def goals(self) -> Tuple[Cell, ...]: ...


def nearest_free(grid: Grid, start: Cell, taken: Set[Cell], prefer: Sequence[Cell],
                 avoid: Set[Cell]) -> Optional[Cell]:
    """Where a standing robot that must leave its cell goes: a cell of `prefer` it can reach,
    else the nearest reachable cell not in `avoid`, else the nearest; never one of `taken`."""
    seen = {start}
    queue = deque([start])
    order: List[Cell] = []
    while queue:
        cell = queue.popleft()
        order.append(cell)
        for dx, dy in NEIGHBOURS:
            n = (cell[0] + dx, cell[1] + dy)
            if n not in seen and grid.is_free(n):
                seen.add(n)
                queue.append(n)
    free = [c for c in order if c not in taken]
    for group in ([c for c in prefer if c in seen], [c for c in free if c not in avoid], free):
        for c in group:
            if c not in taken:
                return c
    return None


def assign_goals(grid: Grid, movers: Sequence[InstanceRobot],
                 slots: Dict[Cell, Tuple[Cell, ...]],
                 holder: Callable[[Cell], str]) -> Tuple[Dict[str, Cell], Dict[str, str], str]:
    """(goal per robot, requester -> why it has no goal, '' or why the instance has none).
    `grid` is the search's (obstacles blocked); `holder(cell)` names who holds a cell for good
    ('' when nobody: another request has it). A requester without a goal stays an agent on its
    own cell (it may be moved aside)."""
    standing_at = {m.start for m in movers if not m.goals}
    goals: Dict[str, Cell] = {}
    unplaced: Dict[str, str] = {}
    taken: Set[Cell] = set()
    for m in movers:
        if not m.goals:
            continue
        usable = [c for c in m.goals if grid.is_free(c)]
        pick = next((c for c in usable if c not in taken and c not in standing_at), None)
        if pick is None:
            pick = next((c for c in usable if c not in taken), None)
        if pick is None:
            holders = sorted({holder(c) or "another request" for c in m.goals
                              if grid.in_bounds(c)})
            unplaced[m.robot] = "every cell it may end on is held for good by %s" % ", ".join(holders)
            continue
        goals[m.robot] = pick
        taken.add(pick)
    if not any(m.goals and m.robot in goals for m in movers):
        return goals, unplaced, "; ".join("robot %s: %s" % kv for kv in sorted(unplaced.items()))
    for m in movers:
        if m.robot not in goals and m.start not in taken:
            goals[m.robot] = m.start
            taken.add(m.start)
    slot_cells = {c for cells in slots.values() for c in cells}
    for m in movers:
        if m.robot in goals:
            continue
        own = [c for cells in slots.values() if m.start in cells for c in cells]
        cell = nearest_free(grid, m.start, taken, own, slot_cells)
        if cell is None:
            return goals, unplaced, ("robot %s must leave %s and has no free cell to go to"
                                     % (m.robot, list(m.start)))
        goals[m.robot] = cell
        taken.add(cell)
    return goals, unplaced, ""


def solve_cells(grid: Grid, movers: Sequence[InstanceRobot], goals: Dict[str, Cell],
                params: CompleteParams, began: float, clock: Callable[[], float],
                rotations: bool = True) -> Tuple[SearchResult, Optional[List[List[Cell]]], str]:
    """LaCAM on `grid`'s free cells from the movers' starts to their goals, within what is left
    of params.time_limit since `began`: (result, each mover's cells per configuration or None,
    '' or why there is no solution)."""
    graph = MapfGraph.from_grid(grid)
    left = max(0.0, params.time_limit - (clock() - began))
    result = solve(graph, [graph.vertex(m.start) for m in movers],
                   [graph.vertex(goals[m.robot]) for m in movers],
                   SearchParams(seed=params.seed, time_limit=left, max_nodes=params.max_nodes,
                                rotations=rotations),
                   clock=clock)
    if not result.success or result.paths is None:
        return result, None, "complete search over %d robots: %s" % (
            len(movers), result.reason or result.status.value)
    return result, [graph.cells(p) for p in result.paths], ""
