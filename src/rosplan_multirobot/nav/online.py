"""OnlinePlanner: the request-by-request core behind the nav_multirobot service.

Priority is request order: each request is planned against everything reserved before it,
from the base time of the reservations (or a later requested step), and its path is then
reserved, replacing the robot's previous reservations. Sub-goal reports release the past.
Online recovery: when the reservations block every way now, the robot is planned to wait
at its start for a few steps and the search is retried from that later step.

Robots known to the planner are obstacles where they stand: park() puts a robot that has no
path yet on its start cell from the base time on, for good, until its own first plan replaces
that standing (from wherever the request starts). Nobody is planned through it; a robot whose
goal is that cell may still be planned there (the standing robot asked later: it has to get
out of the way before the arrival, which its own search then enforces).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Collection, Dict, Iterable, List, Optional, Sequence, Set, Tuple

from .grid import Cell, Grid
from .motion import UNREACHABLE, WAIT, make_model
from .planner import SearchResult, SpaceTimeAStar
from .reservations import ReservationConflict, ReservationTable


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

    def park(self, robot: str, cell: Cell, heading: int = 0) -> Tuple[bool, str]:
        """`robot`, which has no path yet, stands on `cell` (facing `heading`): hold the cell
        from the base time on until its first plan. A robot that holds a path is left as is."""
        if not robot:
            return False, "empty robot name"
        if self.robots and robot not in self.robots:
            return False, "robot %s: unknown robot (known: %s)" % (robot, ", ".join(sorted(self.robots)))
        if not self.grid.in_bounds(cell) or not self.grid.is_free(cell):
            return False, "robot %s: start cell %s is off the map, a wall or a closed door" % (
                robot, list(cell))
        held = self.table.reservation(robot)
        if held is not None and not held.standing:
            return False, "robot %s already holds a path: not parked at %s" % (robot, list(cell))
        try:
            self.table.stand(robot, self.grid.cell_id(cell), self.table.base_time)
        except ReservationConflict as e:
            return False, str(e)
        self.headings[robot] = heading
        return True, "robot %s stands at %s from step %d until it plans" % (
            robot, list(cell), self.table.base_time)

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

        previous = self.table.take(robot)      # its path or its standing
        start_state = self.model.state(start, heading)
        # Robots standing without a path that cut the goal off (on it, or in the only way to
        # it) yield at once: they asked later. The others yield only when the search finds no
        # way around them.
        overruled = self._cutting_standings(start_state, gid)
        found, waited = self._search_with_waits(start_state, sid, gid, start_step, overruled)
        blocked_by_standing = set(self.table.standing_robots) - overruled
        if found.states is None and blocked_by_standing and \
                found.reason.startswith("no collision-free path"):
            overruled |= blocked_by_standing
            found, waited = self._search_with_waits(start_state, sid, gid, start_step, overruled)
        if found.states is None:
            if previous is not None:
                self.table.restore(robot, previous)
            return fail("no path from %s to %s from step %d: %s"
                        % (list(start), list(goal), start_step, found.reason))
        cells = [self.model.cell_of[s] for s in found.states]
        self.table.reserve(robot, start_step, cells, overruled)
        crossed = sorted(r for r in overruled
                         if self.grid.cell_id(self._standing_cell(r)) in cells)
        steps = self._steps(found.states, start_step, heading)
        self.headings[robot] = steps[-1].heading
        msg = "planned %d steps, arrival at step %d" % (len(steps) - 1, steps[-1].step)
        if waited:
            msg += " (waits %d steps at the start: online recovery)" % waited
        if crossed:
            msg += " (through where %s stand%s without a path: they must leave first)" % (
                ", ".join(crossed), "" if len(crossed) > 1 else "s")
        return PlanOutcome(True, msg, steps, steps[-1].step, waited)

    def _search_with_waits(self, start_state: int, sid: int, gid: int, start_step: int,
                           overruled: Collection[str]) -> Tuple[SearchResult, int]:
        """The search from start_step; when the reservations block every way now, online
        recovery: wait at the start for a few steps and search again from that later step."""
        found = self.search.plan(self.table, start_state, gid, start_step, overruled)
        if found.states is None and found.reason.startswith("no collision-free path"):
            for delay in self.wait_retries:
                if any(self.table.owner_at(sid, start_step + k) for k in range(delay + 1)):
                    break      # somebody comes through the start cell: waiting cannot work
                retry = self.search.plan(self.table, start_state, gid, start_step + delay,
                                         overruled)
                if retry.states is not None:
                    retry.states = [start_state] * delay + retry.states
                    retry.start_step = start_step
                    return retry, delay
        return found, 0

    def _cutting_standings(self, start_state: int, gid: int) -> Set[str]:
        """Standing robots without which the goal cannot be reached from the start on the
        static map: one that alone cuts it off, else all of them."""
        standing = dict(self.table.standing_owner)      # cell -> robot
        on_goal = standing.pop(gid, None)
        overruled = {on_goal} if on_goal else set()

        def reachable(walls) -> bool:
            return self.model.backward_distances(gid, walls)[0][start_state] < UNREACHABLE

        if not standing or reachable(standing):
            return overruled
        for cell, robot in standing.items():
            if reachable({c for c in standing if c != cell}):
                return overruled | {robot}
        return overruled | set(standing.values())

    def _standing_cell(self, robot: str) -> Cell:
        return self.grid.cell_of(self.table.reservation(robot).cells[0])

    def sub_goal_achieved(self, robot: str, cell: Cell, step: int) -> Tuple[bool, str]:
        res = self.table.reservation(robot)
        if res is None:
            return False, "robot %s holds no reservations" % robot
        if res.standing:
            return False, "robot %s has no path yet (it stands at its start)" % robot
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
