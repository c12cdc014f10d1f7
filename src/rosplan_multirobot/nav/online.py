"""OnlinePlanner: the request-by-request core behind the nav_multirobot service.

Priority is request order: each request is planned against everything reserved before it,
from the base time of the reservations (or a later requested step), and its path is then
reserved, replacing the robot's previous reservations. Sub-goal reports release the past.
Online recovery: when the reservations block every way now, the robot is planned to wait
at its start for a few steps and the search is retried from that later step.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from .grid import Cell, Grid
from .motion import WAIT, make_model
from .planner import SpaceTimeAStar
from .reservations import ReservationTable


@dataclass(frozen=True)
class PlannedStep:
    step: int
    x: int
    y: int
    heading: int
    move: int


@dataclass
class PlanOutcome:
    success: bool
    message: str
    steps: List[PlannedStep] = field(default_factory=list)
    arrival_step: int = -1
    waited: int = 0          # steps of online recovery wait at the start


class OnlinePlanner:
    def __init__(self, grid: Grid, motion_model: str = "heading",
                 robots: Optional[Iterable[str]] = None,
                 wait_retries: Sequence[int] = (2, 4, 8, 16, 32)):
        self.motion_model = motion_model
        self.robots = set(robots or [])
        self.wait_retries = tuple(wait_retries)
        self.table = ReservationTable(grid.num_cells)
        self.set_grid(grid)
        self.headings: Dict[str, int] = {}

    def set_grid(self, grid: Grid) -> None:
        """Swap the static map (e.g. a door opened); reservations are kept."""
        if grid.num_cells != self.table.num_cells:
            raise ValueError("new grid %dx%d does not match the reservation table" %
                             (grid.width, grid.height))
        self.grid = grid
        self.model = make_model(self.motion_model, grid)
        self.search = SpaceTimeAStar(self.model)

    @property
    def base_time(self) -> int:
        return self.table.base_time

    def plan(self, robot: str, start: Cell, heading: int, goal: Cell,
             earliest_start_step: int = -1) -> PlanOutcome:
        def fail(msg):
            return PlanOutcome(False, "robot %s: %s" % (robot, msg))

        if not robot:
            return fail("empty robot name")
        if self.robots and robot not in self.robots:
            return fail("unknown robot (known: %s)" % ", ".join(sorted(self.robots)))
        for what, cell in (("start", start), ("goal", goal)):
            if not self.grid.in_bounds(cell):
                return fail("%s cell %s is off the %dx%d map" % (what, list(cell), self.grid.width,
                                                                  self.grid.height))
            if not self.grid.is_free(cell):
                return fail("%s cell %s is a wall or a closed door" % (what, list(cell)))
        if heading not in (0, 1, 2, 3):
            return fail("start heading %d: expected 0 (east), 1 (north), 2 (west), 3 (south)"
                        % heading)
        base = self.table.base_time
        start_step = base if earliest_start_step < 0 else max(earliest_start_step, base)
        sid, gid = self.grid.cell_id(start), self.grid.cell_id(goal)
        holder = self.table.owner_at(sid, start_step)
        if holder is not None and holder != robot:
            return fail("start cell %s is reserved by %s at step %d" % (list(start), holder, start_step))

        previous = self.table.take(robot)
        start_state = self.model.state(start, heading)
        found = self.search.plan(self.table, start_state, gid, start_step)
        waited = 0
        if found.states is None and found.reason.startswith("no collision-free path"):
            for delay in self.wait_retries:
                if any(self.table.owner_at(sid, start_step + k) for k in range(delay + 1)):
                    break      # somebody comes through the start cell: waiting cannot work
                retry = self.search.plan(self.table, start_state, gid, start_step + delay)
                if retry.states is not None:
                    found = retry
                    found.states = [start_state] * delay + found.states
                    found.start_step = start_step
                    waited = delay
                    break
        if found.states is None:
            if previous is not None:
                self.table.restore(robot, previous)
            return fail("no path from %s to %s from step %d: %s"
                        % (list(start), list(goal), start_step, found.reason))
        self.table.reserve(robot, start_step, [self.model.cell_of[s] for s in found.states])
        steps = self._steps(found.states, start_step, heading)
        self.headings[robot] = steps[-1].heading
        msg = "planned %d steps, arrival at step %d" % (len(steps) - 1, steps[-1].step)
        if waited:
            msg += " (waits %d steps at the start: online recovery)" % waited
        return PlanOutcome(True, msg, steps, steps[-1].step, waited)

    def sub_goal_achieved(self, robot: str, cell: Cell, step: int) -> Tuple[bool, str]:
        res = self.table.reservation(robot)
        if res is None:
            return False, "robot %s holds no reservations" % robot
        i = step - res.start_step
        if not 0 <= i < len(res.cells) or self.grid.cell_of(res.cells[i]) != tuple(cell):
            return False, ("robot %s: cell %s at step %d is not on its reserved path"
                           % (robot, list(cell), step))
        self.table.release_before(robot, step)
        return True, "robot %s released steps before %d; base time %d" % (
            robot, step, self.table.base_time)

    def cancel(self, robot: str) -> bool:
        return self.table.cancel(robot)

    def reservations(self) -> Dict[str, List[Tuple[int, int, int]]]:
        """robot -> reserved (x, y, step) still held, the last one the parking cell."""
        out = {}
        for robot in self.table.robots:
            res = self.table.reservation(robot)
            out[robot] = [self.grid.cell_of(res.cells[i]) + (res.start_step + i,)
                          for i in range(res.first_kept, len(res.cells))]
        return out

    def _steps(self, states: List[int], start_step: int, start_heading: int) -> List[PlannedStep]:
        model, grid = self.model, self.grid
        steps = []
        heading = start_heading
        for i, s in enumerate(states):
            x, y = grid.cell_of(model.cell_of[s])
            h = model.heading_of(s)
            if h is None:   # four_connected: report the direction of travel
                if i:
                    px, py = steps[-1].x, steps[-1].y
                    if (x, y) != (px, py):
                        heading = {(1, 0): 0, (0, 1): 1, (-1, 0): 2, (0, -1): 3}[(x - px, y - py)]
                h = heading
            move = WAIT if i == 0 else model.move_kind(states[i - 1], s)
            steps.append(PlannedStep(start_step + i, x, y, h, move))
        return steps
