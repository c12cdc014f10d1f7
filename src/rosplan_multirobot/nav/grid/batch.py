"""Prioritized batch planning with recovery: plan agents one by one in priority order against
one ReservationTable; when an agent finds no path, retry the whole batch with the failed
agent moved to the front, then with random orders from a seeded generator (random restarts)."""
from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Tuple

from ..cells import Cell
from ..priorities import next_order
from .astar import SpaceTimeAStar
from .motion import MotionModel
from .reservations import ReservationTable


@dataclass(frozen=True)
class BatchAgent:
    start: Cell
    goal: Cell
    heading: int = 0          # start heading; ignored by four_connected


@dataclass
class BatchResult:
    success: bool
    paths: List[Optional[List[Tuple[int, int, Optional[int]]]]]  # (x, y, heading) per step
    order: List[int]
    attempts: int
    first_attempt_success: bool
    failed_agent: Optional[int] = None
    reason: str = ""
    timed_out: bool = False
    planning_time: float = 0.0
    expansions: int = 0
    history: List[str] = field(default_factory=list)

    @property
    def sum_of_costs(self) -> int:
        return sum(len(p) - 1 for p in self.paths if p)

    @property
    def makespan(self) -> int:
        return max((len(p) - 1 for p in self.paths if p), default=0)


def plan_batch(model: MotionModel, agents: Sequence[BatchAgent], order: Optional[List[int]] = None,
               restarts: int = 0, seed: int = 0, clock: Optional[Callable[[], float]] = None,
               budget: Optional[float] = None) -> BatchResult:
    """Plan every agent from step 0. `restarts` extra attempts are allowed after a failure;
    `clock` (seconds, injected) and `budget` bound the total time, checked between agents."""
    grid = model.grid
    for i, a in enumerate(agents):
        for what, cell in (("start", a.start), ("goal", a.goal)):
            if not grid.is_free(cell):
                raise ValueError("agent %d: %s %s is off the map or blocked" % (i, what, cell))
    rng = random.Random(seed)
    search = SpaceTimeAStar(model)
    began = clock() if clock else 0.0
    current = list(order) if order is not None else list(range(len(agents)))
    history: List[str] = []
    total_expansions = 0
    result = None
    for attempt in range(1 + max(0, restarts)):
        table = ReservationTable(grid.num_cells)
        paths: List[Optional[List[Tuple[int, int, Optional[int]]]]] = [None] * len(agents)
        failed, reason, timed_out = None, "", False
        for i in current:
            if clock and budget is not None and clock() - began > budget:
                failed, reason, timed_out = i, "time budget of %.1f s exceeded" % budget, True
                break
            a = agents[i]
            goal = grid.cell_id(a.goal)
            found = search.plan(table, model.state(a.start, a.heading), goal, 0)
            total_expansions += found.expansions
            if found.states is None:
                failed, reason = i, "agent %d: %s" % (i, found.reason)
                break
            table.reserve(str(i), 0, [model.cell_of[s] for s in found.states])
            paths[i] = [grid.cell_of(model.cell_of[s]) + (model.heading_of(s),)
                        for s in found.states]
        history.append(reason or "solved")
        result = BatchResult(failed is None, paths, list(current), attempt + 1,
                             attempt == 0 and failed is None, failed, reason, timed_out,
                             expansions=total_expansions, history=history)
        if failed is None or timed_out:
            break
        current = next_order(current, failed, attempt, rng)
    assert result is not None      # the loop runs at least once
    result.planning_time = (clock() - began) if clock else 0.0
    return result
