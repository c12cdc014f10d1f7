"""GridNavigator: the grid backend of nav_multirobot (a Navigator, nav/navigator.py).

Each request is planned with SpaceTimeAStar against everything reserved before it, from the base
time of the reservations (or a later requested step), and its path then replaces the robot's
previous reservation; the rules every backend shares (validation, batches, shared waypoints,
yields, a start a little later so that yielders get away) are NavigatorCore's (nav/core.py).
The search waits wherever waiting helps (a wait is one of its moves).

Progress reports release the past, and are refused when the robot cannot have got there: to
enter a cell of its path, every robot the plan puts there earlier must have reported leaving it
(the executor's rule, execution/sync.py), so a report is accepted only when no other robot still
holds a cell the robot entered since its last report at a step before its entry.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Set, Tuple, Union

from ..backend import Found
from ..cells import Cell, Grid
from ..complete.params import CompleteParams
from ..core import NavigatorCore
from ..navigator import (
    WAIT,
    Ack,
    NavAnswer,
    Outcome,
    PathKind,
    PathStep,
    PlanRequest,
    Pose,
    as_cell,
    yaw_of_heading,
)
from ..slots import goal_slots
from .astar import SpaceTimeAStar
from .complete_bridge import CompletePlan, Mover, plan_complete
from .motion import UNREACHABLE, make_model
from .reservations import ReservationTable


@dataclass(frozen=True)
class CellGeometry:
    """Where cells are in the world: square cells of `resolution` m from `origin`."""
    width: int
    height: int
    resolution: float = 1.0
    origin: Tuple[float, float] = (0.0, 0.0)

    def cell_center(self, cell: Cell) -> Tuple[float, float]:
        return (self.origin[0] + (cell[0] + 0.5) * self.resolution,
                self.origin[1] + (cell[1] + 0.5) * self.resolution)

    def cell_of(self, x: float, y: float) -> Cell:
        return (int((x - self.origin[0]) // self.resolution),
                int((y - self.origin[1]) // self.resolution))


class GridNavigator(NavigatorCore):
    path_kind = PathKind.CELLS

    def __init__(self, grid: Grid, motion_model: str = "heading",
                 robots: Optional[Iterable[str]] = None, world: Any = None,
                 step_duration: float = 1.0,
                 slots: Optional[Dict[Cell, Tuple[Cell, ...]]] = None, robot_radius: float = 0.18,
                 doors_passable: bool = True, open_doors: Optional[Iterable[str]] = None,
                 complete: Optional[CompleteParams] = None):
        """world: the World the grid was made from (cell geometry and doors); without it cells
        are 1 m squares from the origin and there are no doors. step_duration: planned seconds
        per step (PathStep.time). complete: the budget of the complete search a batch falls
        back to when prioritized planning leaves requests without a path (None: the defaults;
        enabled=False: no fallback)."""
        geometry = world if world is not None else CellGeometry(grid.width, grid.height)
        super().__init__(geometry, robots, slots, robot_radius)
        self.complete = complete if complete is not None else CompleteParams()
        self.last_complete: Optional[CompletePlan] = None     # the latest fallback, for logs
        self.motion_model = motion_model
        self.step_duration = float(step_duration)
        self._world = world
        self._init_doors(world.doors if world is not None else {}, open_doors, doors_passable)
        self.table: ReservationTable = ReservationTable(grid.num_cells)
        self.set_grid(grid)

    @classmethod
    def from_world(cls, world: Any, motion_model: str = "heading",
                   robots: Optional[Iterable[str]] = None,
                   step_duration: float = 1.0, doors_passable: bool = True,
                   open_doors: Optional[Iterable[str]] = None, **kwargs: Any) -> "GridNavigator":
        """The planner for a World: its walls and closed doors, its waypoints' slots."""
        if open_doors is None:
            open_doors = [d.name for d in world.doors.values() if d.initially_open]
        grid = Grid.from_world(world, list(open_doors), doors_passable=doors_passable)
        slots = kwargs.pop("slots", None)
        return cls(grid, motion_model, robots, world=world, step_duration=step_duration,
                   slots=goal_slots(world) if slots is None else slots,
                   doors_passable=doors_passable, open_doors=open_doors, **kwargs)

    def set_grid(self, grid: Grid) -> None:
        """Swap the static map (e.g. a door opened); reservations are kept."""
        if grid.num_cells != self.table.num_cells:
            raise ValueError("new grid %dx%d does not match the reservation table" %
                             (grid.width, grid.height))
        self.grid = grid
        self.model = make_model(self.motion_model, grid)
        self.search = SpaceTimeAStar(self.model)

    # --- Navigator -------------------------------------------------------------------------
    @property
    def base_time(self) -> int:
        return self.table.base_time

    @property
    def step_seconds(self) -> float:
        return self.step_duration

    def _door_users(self, door: str) -> Set[str]:
        cells = [self.grid.cell_id(c) for c in self._doors[door].cells]
        return set(self.table.users_of(cells, self.table.base_time))

    def _doors_changed(self) -> None:
        self.set_grid(Grid.from_world(self._world, sorted(self._open),
                                      doors_passable=self.doors_passable))

    def reservations(self) -> Dict[str, List[Tuple[int, int, int]]]:
        """robot -> reserved (x, y, step) still held, the last one the parking cell (a standing
        robot: each of its cells at the step it holds them from)."""
        with self._lock:
            out = {}
            for robot in self.table.robots:
                res = self.table.reservation(robot)
                assert res is not None      # one of the table's robots
                if res.standing:
                    out[robot] = [self.grid.cell_of(c) + (res.start_step,) for c in res.cells]
                else:
                    out[robot] = [self.grid.cell_of(res.cells[i]) + (res.start_step + i,)
                                  for i in range(res.first_kept, len(res.cells))]
            return out

    # --- the complete search (nav/grid/complete_bridge.py) ----------------------------------
    def _has_complete_search(self) -> bool:
        return self.complete.enabled

    def _complete_batch(self, requests: Dict[int, PlanRequest]) -> Union[Dict[int, NavAnswer], str]:
        """The requests and every robot standing on one cell planned by the complete search
        from the current state; its paths reserved, the moves of standing robots reported as
        yield moves (NavigatorCore._attach_yields)."""
        if not requests:
            return ""
        t = self.table
        asking = {r.robot for r in requests.values()}
        movers = []
        for r in requests.values():
            first = -1 if r.earliest_start_step < 0 else max(r.earliest_start_step, t.base_time)
            movers.append(Mover(r.robot, as_cell(r.start), r.heading,
                                tuple(self._complete_goals(r)), first, self.report_floor(r.robot)))
        for robot in t.standing_robots:
            cells = t.standing_cells(robot)
            # a robot stopped between cells holds them all: it stays, an obstacle
            if robot not in asking and len(cells) == 1:
                movers.append(Mover(robot, self.grid.cell_of(cells[0]),
                                    self._headings.get(robot, 0),
                                    not_before=self.report_floor(robot)))
        rest = t.copy()
        previous = {m.robot: rest.take(m.robot) for m in movers}
        plan = plan_complete(self.grid, self.model, rest, movers, self.slots, self.complete,
                             self.planning_clock)
        self.last_complete = plan
        if not plan.ok:
            return plan.reason
        for m in movers:
            if m.robot in plan.paths:
                continue
            held = previous[m.robot]      # it stays: it must stand where the search had it
            if held is None or not held.standing or held.cells[0] != self.grid.cell_id(m.start):
                return ("robot %s stays at %s in the complete search's plan but holds a path"
                        % (m.robot, list(m.start)))
        for m in movers:
            t.take(m.robot)
        for m in movers:
            if m.robot not in plan.paths:
                self._put_back(m.robot, previous[m.robot])
        steps: Dict[str, List[PathStep]] = {}
        waited: Dict[str, int] = {}
        for m in movers:
            if m.robot not in plan.paths:
                continue
            first, states = plan.paths[m.robot]
            t.reserve(m.robot, first, [self.model.cell_of[s] for s in states])
            found = Found(Outcome.PLANNED, path=(first, states))
            steps[m.robot] = self._steps(m.robot, found, first, m.heading)
            self._headings[m.robot] = steps[m.robot][-1].heading
            waited[m.robot] = next((i for i, s in enumerate(states) if s != states[0]),
                                   len(states) - 1)
        return self._complete_answers(
            requests, steps, waited, previous, plan.goals, plan.unplaced,
            (plan.agents, plan.explored, plan.seconds),
            lambda r: sorted({h for h in (t.holder_for_good(self.grid.cell_id(c))
                                          for c in self._complete_goals(r)) if h}),
            ("steps", "steps"))

    # --- hooks -----------------------------------------------------------------------------
    def _blocked_cell(self, cell: Cell) -> bool:
        return not self.grid.is_free(cell)

    def _take(self, robot: str) -> Any:
        return self.table.take(robot)

    def _put_back(self, robot: str, taken: Any) -> None:
        if taken is not None:
            self.table.take(robot)
            self.table.restore(robot, taken)

    def _put_back_conflicts(self, robot: str, taken: Any) -> Set[str]:
        return set() if taken is None else self.table.conflicts_of(robot, taken)

    def _start_holders(self, robot: str, start: Cell, start_step: int) -> Set[str]:
        return self.table.holders_between(self.grid.cell_id(start), self.table.base_time,
                                          start_step, robot)

    def _search(self, r: PlanRequest, goal: Cell, start_step: int, overruled: Set[str],
                delay: int = 0) -> Found:
        start_state = self.model.state(as_cell(r.start), r.heading)
        sid, gid = self.grid.cell_id(as_cell(r.start)), self.grid.cell_id(goal)
        # it waits at its start until the steps of its older paths are over (report_floor)
        delay = max(delay, self.report_floor(r.robot) - start_step)
        if delay:
            holders = self.table.holders_between(sid, start_step, start_step + delay, r.robot)
            if holders:
                return Found(Outcome.BLOCKED, "somebody passes the start while it waits", holders)
        found = self.search.plan(self.table, start_state, gid, start_step + delay, overruled)
        states = found.states
        if states is not None and delay:
            states = [start_state] * delay + states
        return Found(found.outcome, found.reason, set(found.blocking) - {r.robot},
                     found.expansions, (start_step, states), delay if states else 0)

    def _reserve(self, robot: str, found: Found, overruled: Set[str]) -> None:
        start_step, states = found.path
        self.table.reserve(robot, start_step, [self.model.cell_of[s] for s in states], overruled)

    def _steps(self, robot: str, found: Found, start_step: int, heading: int) -> List[PathStep]:
        _, states = found.path
        model, grid = self.model, self.grid
        steps: List[PathStep] = []
        h_travel = heading
        for i, s in enumerate(states):
            x, y = grid.cell_of(model.cell_of[s])
            h = model.heading_of(s)
            if h is None:   # four_connected: report the direction of travel
                if i:
                    px, py = steps[-1].x, steps[-1].y
                    if (x, y) != (px, py):
                        h_travel = {(1, 0): 0, (0, 1): 1, (-1, 0): 2, (0, -1): 3}[(x - px, y - py)]
                h = h_travel
            move = WAIT if i == 0 else model.move_kind(states[i - 1], s)
            cx, cy = self.world.cell_center((x, y))
            steps.append(PathStep(start_step + i, x, y, h, move, (cx, cy, yaw_of_heading(h)),
                                  i * self.step_duration))
        return steps

    def _standing_places(self, robot: str) -> Dict[str, Tuple[int, ...]]:
        t = self.table
        return {r: tuple(t.standing_cells(r)) for r in t.standing_robots if r != robot}

    def _place_cell(self, place: Any) -> Cell:
        return self.grid.cell_of(place[0])

    def _place_covers(self, place: Any, goal: Cell) -> bool:
        return self.grid.cell_id(goal) in place

    def _parked_cells(self, robot: str) -> Set[int]:
        t = self.table
        return {c for c, owner in t.park_owner.items() if owner != robot}

    def _reachable(self, r: PlanRequest, goal: Cell, still: List[Any]) -> bool:
        walls = set(self._parked_cells(r.robot))
        for place in still:
            walls.update(place)
        walls.discard(self.grid.cell_id(goal))
        start_state = self.model.state(as_cell(r.start), r.heading)
        dist, _ = self.model.backward_distances(self.grid.cell_id(goal), walls)
        return dist[start_state] < UNREACHABLE

    def _near_static_path(self, r: PlanRequest, goal: Cell, standing: Dict[str, Any]) -> Set[str]:
        """Standing robots on the shortest static path that keeps clear of the parked robots."""
        walls = self._parked_cells(r.robot)
        path = self._static_path(as_cell(r.start), goal, walls)
        on = set(path)
        return {robot for robot, place in standing.items() if on & set(place)}

    def _static_path(self, start: Cell, goal: Cell, walls: Set[int]) -> List[int]:
        g = self.grid
        sid, gid = g.cell_id(start), g.cell_id(goal)
        parent = {sid: -1}
        queue = deque([sid])
        while queue:
            c = queue.popleft()
            if c == gid:
                break
            x, y = g.cell_of(c)
            for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if not g.is_free(n):
                    continue
                nid = g.cell_id(n)
                if nid in parent or (nid in walls and nid != gid):
                    continue
                parent[nid] = c
                queue.append(nid)
        if gid not in parent:
            return []
        path, c = [], gid
        while c != -1:
            path.append(c)
            c = parent[c]
        return path

    def _crosses(self, found: Found, robot: str) -> bool:
        cells = set(self.table.standing_cells(robot))
        _, states = found.path
        return any(self.model.cell_of[s] in cells for s in states)

    def _held_by_other(self, cell: Cell, robot: str) -> bool:
        who = self.table.holder_for_good(self.grid.cell_id(cell))
        return who is not None and who != robot

    def _holder_of(self, cell: Cell, robot: str) -> Optional[str]:
        who = self.table.holder_for_good(self.grid.cell_id(cell))
        return who if who is not None and who != robot else None

    def _used_by_other(self, cell: Cell, robot: str) -> bool:
        return bool(self.table.users_of([self.grid.cell_id(cell)], self.table.base_time, robot))

    def _users_of_place(self, robot: str) -> Set[str]:
        return self.table.users_of(self.table.standing_cells(robot), self.table.base_time, robot)

    def _free_distance(self, r: PlanRequest) -> float:
        dist, _ = self.model.distances_to(as_cell(r.goal))
        d = dist[self.model.state(as_cell(r.start), r.heading)]
        return math.inf if d >= UNREACHABLE else float(d)

    def overlapped_cells(self, x: float, y: float) -> List[Cell]:
        """The free cells a disc of the robot's radius at (x, y) overlaps, its own first."""
        w = self.world
        own = w.cell_of(x, y)
        out = [own]
        r, res = self.robot_radius, w.resolution
        for cx in range(own[0] - 1, own[0] + 2):
            for cy in range(own[1] - 1, own[1] + 2):
                if (cx, cy) == own or not self.grid.is_free((cx, cy)):
                    continue
                x0, y0 = w.origin[0] + cx * res, w.origin[1] + cy * res
                dx = max(x0 - x, 0.0, x - (x0 + res))
                dy = max(y0 - y, 0.0, y - (y0 + res))
                if math.hypot(dx, dy) < r - 1e-9:
                    out.append((cx, cy))
        return out

    def _stand(self, robot: str, pose: Pose) -> Set[str]:
        cells = [self.grid.cell_id(c) for c in self.overlapped_cells(pose[0], pose[1])]
        return self.table.stand(robot, cells, self.table.base_time)

    def _standing_step(self, robot: str, cell: Cell) -> PathStep:
        h = self._headings.get(robot, 0)
        cx, cy = self.world.cell_center(cell)
        return PathStep(self.table.base_time, cell[0], cell[1], h, WAIT,
                        (cx, cy, yaw_of_heading(h)), 0.0)

    def _progress(self, robot: str, cell: Cell, step: int) -> Ack:
        t = self.table
        res = t.reservation(robot)
        if res is None:
            return Ack(False, "robot %s holds no reservations" % robot)
        if not self.grid.in_bounds(cell):
            return Ack(False, "robot %s: cell %s is off the map" % (robot, list(cell)))
        cid = self.grid.cell_id(cell)
        if res.standing:
            if res.arrived == step and cid in res.cells:
                return Ack(True, "robot %s stands on its goal since step %d" % (robot, step))
            return Ack(False, "robot %s has no path (it stands at %s)"
                       % (robot, [list(self.grid.cell_of(c)) for c in res.cells]))
        i = step - res.start_step
        if not 0 <= i < len(res.cells) or res.cells[i] != cid:
            return Ack(False, "robot %s: cell %s at step %d is not on its reserved path"
                       % (robot, list(cell), step))
        if step <= res.first_kept_step:
            if not res.started:
                t.release_before(robot, step)     # the robot is on its way: it holds more
            return Ack(True, "robot %s: step %d already reported" % (robot, step))
        base = t.base_time
        for j in range(res.first_kept + 1, i + 1):
            if res.cells[j] == res.cells[j - 1]:
                continue
            entry = res.start_step + j
            holders = t.holders_between(res.cells[j], base, entry - 1, robot)
            if holders:
                self._report_blockers = tuple(sorted(holders))
                return Ack(False, "robot %s cannot have reached step %d (the report is in the future): %s, planned in cell %s "
                           "before its step %d, has not reported leaving it"
                           % (robot, step, ", ".join(sorted(holders)),
                              list(self.grid.cell_of(res.cells[j])), entry))
        t.release_before(robot, step)
        return Ack(True, "robot %s released steps before %d; base time %d" % (
            robot, step, t.base_time))

    def _travel(self, robot: str, from_step: int, to_step: int) -> float:
        res = self.table.reservation(robot)
        if res is None or res.standing:
            return 0.0
        lo = max(0, from_step - res.start_step)
        hi = min(len(res.cells) - 1, to_step - res.start_step)
        moves = sum(1 for i in range(lo + 1, hi + 1) if res.cells[i] != res.cells[i - 1])
        return float(moves * self.world.resolution)

    def _cancel(self, robot: str) -> Ack:
        res = self.table.reservation(robot)
        if res is None:
            return Ack(False, "robot %s holds no reservations" % robot)
        if res.standing:
            return Ack(True, "robot %s has no path (it stands where it stood)" % robot)
        self.table.stand(robot, [res.current_cell], self.table.base_time)
        return Ack(True, "robot %s gave up its path and stands at %s"
                   % (robot, list(self.grid.cell_of(res.current_cell))))
