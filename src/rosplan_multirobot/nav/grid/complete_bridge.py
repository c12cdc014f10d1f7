"""The grid backend's fallback to the complete search (issue 26): when prioritized planning
leaves requests of a batch without a path, the batch is planned again as one MAPF instance by
LaCAM (nav/complete/lacam.py), and its unit-step configurations become the backend's timed
motion-model paths.

The instance (`plan_complete`):
- agents are the requesting robots (to their goal, or a free slot of the goal's waypoint) and
  every robot standing without a path (to its own cell; to the nearest free cell when a
  requester's goal is where it stands): standing robots are agents, nobody is "held for good"
  by a robot that could move;
- obstacles are walls and closed doors (the grid) and what the robots outside the instance hold
  for good: the goals their paths park on, and the cells of their standings;
- everybody starts at one step T0: the base time (or the latest start a request asks for) when
  the paths pass the checker beside the robots outside the instance still on their way, else
  the first of their arrival steps from which they do (at the latest once all have arrived:
  only obstacles remain). Until T0 each agent waits on its start cell.

Timing (`timed_states`): the search moves every agent by at most one cell per configuration;
the heading model also needs a turn (one step per 90 degrees) before a move that changes
direction. Each configuration change is expanded to as many steps as the slowest agent of that
change needs (1 + its turns, so 1 to 3); every agent turns in its cell first and all agents
that move enter their next cell at the last step of the expansion, together. The steps between
two expansions' ends are therefore turns and waits in a cell of one configuration, and the
cells at the ends are exactly the search's configurations: no two robots share a cell or swap,
as in the search, and the executor's rule (a robot enters a cell once the robots planned there
before it have left, execution/sync.py) keeps them apart in continuous time. The same rule
cannot run a rotation (robots moving round a cycle of cells together, each into the cell the
next leaves): each waits for the next to have left, for good. The search is told to make none
(SearchParams.rotations), and the check refuses one. Letting a robot
that needs no turn move first would put it into a cell whose robot is still turning to leave.

Every result is checked before it is returned: each path's moves are moves of the motion model,
each starts and ends where its agent does, and all of them together with what the rest of the
table holds pass nav.checker.find_conflicts. Pure: no ROS, the clock is injected.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, List, Sequence, Tuple

from ..cells import NEIGHBOURS, Cell, Grid
from ..complete.goals import assign_goals, solve_cells
from ..complete.params import CompleteParams
from .checker import find_conflicts
from .motion import MotionModel
from .reservations import ReservationTable


@dataclass(frozen=True)
class Mover:
    """A robot of the instance. goals: where a requester may end, best first (its goal, then
    free slots of the goal's waypoint); empty for a standing robot (its own cell, or the
    nearest free cell when a requester needs that one)."""
    robot: str
    start: Cell
    heading: int
    goals: Tuple[Cell, ...] = ()
    start_step: int = -1       # the first step of its path (-1: the base time)
    not_before: int = -1       # no move before this step (Backend.report_floor)

    @property
    def asking(self) -> bool:
        return bool(self.goals)


@dataclass
class CompletePlan:
    """The fallback's answer. On success, per robot that gets a path: its first step and its
    motion-model state at each step from there (standing robots that do not move get none)."""
    ok: bool
    reason: str = ""
    paths: Dict[str, Tuple[int, List[int]]] = field(default_factory=dict)
    goals: Dict[str, Cell] = field(default_factory=dict)
    unplaced: Dict[str, str] = field(default_factory=dict)   # requester -> why it has no goal
    start_step: int = 0          # T0: the step from which the search's moves are timed
    agents: int = 0
    explored: int = 0
    seconds: float = 0.0


def turns_towards(heading: int, direction: int) -> List[int]:
    """The headings a robot facing `heading` passes through, one 90-degree turn per step, to face
    `direction` (empty when it already does; a half turn goes left twice)."""
    diff = (direction - heading) % 4
    if diff == 0:
        return []
    if diff == 3:
        return [direction]
    return [(heading + k) % 4 for k in range(1, diff + 1)]


def timed_states(model: MotionModel, cell_paths: Sequence[Sequence[Cell]],
                 headings: Sequence[int]) -> List[List[int]]:
    """The search's paths (one cell per configuration, each ending at its last arrival) as
    motion-model states, one per step, expanded synchronously (module doc): all agents move at
    the last step of each configuration change, after their turns."""
    has_heading = model.heading_of(model.state((0, 0), 0)) is not None
    length = max(len(p) for p in cell_paths)
    heading = list(headings)
    out = [[model.state(p[0], h)] for p, h in zip(cell_paths, heading, strict=True)]
    for t in range(length - 1):
        plans: Dict[int, Tuple[List[int], int]] = {}     # agent -> (turns, direction)
        for a, p in enumerate(cell_paths):
            if t + 1 >= len(p) or p[t] == p[t + 1]:
                continue
            d = NEIGHBOURS.index((p[t + 1][0] - p[t][0], p[t + 1][1] - p[t][1]))
            plans[a] = (turns_towards(heading[a], d) if has_heading else [], d)
        width = 1 + max((len(turns) for turns, _ in plans.values()), default=0)
        for a, p in enumerate(cell_paths):
            if t + 1 >= len(p):
                continue              # it has arrived for good: its path is over
            seq = out[a]
            if a not in plans:
                seq.extend([seq[-1]] * width)
                continue
            turns, d = plans[a]
            seq.extend(model.state(p[t], h) for h in turns)
            seq.extend([seq[-1]] * (width - 1 - len(turns)))
            seq.append(model.state(p[t + 1], d))
            heading[a] = d
    return out


def table_paths(table: ReservationTable,
                grid: Grid) -> Tuple[Dict[str, Sequence[Cell]], Dict[str, int]]:
    """What the table holds, in the checker's form: each path from the step its current cell is
    held (a robot waiting for a later start holds it from the base time), each cell of a
    standing as a robot of its own ('name#k') from its step on."""
    paths: Dict[str, Sequence[Cell]] = {}
    starts: Dict[str, int] = {}
    for robot in table.robots:
        res = table.reservation(robot)
        assert res is not None       # one of the table's robots
        if res.standing:
            for k, c in enumerate(res.cells):
                paths["%s#%d" % (robot, k)] = [grid.cell_of(c)]
                starts["%s#%d" % (robot, k)] = res.start_step
            continue
        first = res.first_kept
        lead = max(0, res.start_step + first - res.hold_from)
        cells = [res.cells[first]] * lead + res.cells[first:]
        paths[robot] = [grid.cell_of(c) for c in cells]
        starts[robot] = res.start_step + first - lead
    return paths, starts


def plan_complete(grid: Grid, model: MotionModel, table: ReservationTable,
                  movers: Sequence[Mover], slots: Dict[Cell, Tuple[Cell, ...]],
                  params: CompleteParams, clock: Callable[[], float]) -> CompletePlan:
    """Plan `movers` together by the complete search (module doc). `table` holds everything
    else and none of the movers (the caller takes their reservations out of a copy); it is
    not changed."""
    began = clock()
    base = table.base_time
    names = [m.robot for m in movers]
    if len(set(names)) != len(names) or not movers:
        return CompletePlan(False, "the instance needs distinct robots, got %s" % names)
    # the obstacles are what robots outside the instance hold for good: their parkings and
    # standings (a robot still on its way is where its path ends, at the latest from its
    # arrival on)
    held = set(table.park_owner) | set(table.standing_owner)
    obstacles = {grid.cell_of(c) for c in held}
    for m in movers:
        if not grid.is_free(m.start) or m.start in obstacles:
            return CompletePlan(False, "robot %s starts on %s, a wall, a closed door or a cell "
                                "another robot holds for good" % (m.robot, list(m.start)))
    starts = [m.start for m in movers]
    if len(set(starts)) != len(starts):
        return CompletePlan(False, "two robots of the instance start on one cell")
    search_grid = Grid(grid.width, grid.height, [], name=grid.name)
    search_grid.free = bytearray(grid.free)
    for c in obstacles:
        search_grid.free[grid.cell_id(c)] = 0
    goals, unplaced, why = assign_goals(
        search_grid, movers, slots, lambda c: table.holder_for_good(grid.cell_id(c)) or "")
    if why:
        return CompletePlan(False, why, unplaced=unplaced, agents=len(movers))
    result, cell_paths, why = solve_cells(search_grid, movers, goals, params, began, clock,
                                          rotations=False)
    spent = clock() - began
    if cell_paths is None:
        return CompletePlan(False, why, goals=goals, unplaced=unplaced, agents=len(movers),
                            explored=result.explored, seconds=spent)
    states = timed_states(model, cell_paths, [m.heading for m in movers])
    # T0, the step of the first move: as early as the checker allows beside the robots still
    # on their way (their paths, and the next cells they hold softly, are not in the search),
    # at the latest once all of them have arrived (from there only obstacles remain)
    # (and never before a mover's older paths are over: Backend.report_floor)
    early = max([base] + [max(m.start_step, m.not_before) for m in movers])
    arrivals = set()
    for robot in table.robots:
        res = table.reservation(robot)
        assert res is not None       # one of the table's robots
        if not res.standing and res.arrival_step > early:
            arrivals.add(res.arrival_step)
    why = ""
    for t0 in [early] + sorted(arrivals):
        plan = CompletePlan(True, goals=goals, unplaced=unplaced, start_step=t0,
                            agents=len(movers), explored=result.explored, seconds=spent)
        for m, cells, seq in zip(movers, cell_paths, states, strict=True):
            if (not m.asking or m.robot in unplaced) and len(cells) == 1:
                continue              # a standing robot that stays: its standing is kept
            first = base if m.start_step < 0 else m.start_step
            plan.paths[m.robot] = (first, [seq[0]] * (t0 - first) + seq)
        why = check_plan(grid, model, table, movers, plan)
        if not why:
            return plan
    return CompletePlan(False, "the complete search's paths fail the checker: %s" % why,
                        goals=goals, unplaced=unplaced, agents=len(movers),
                        explored=result.explored, seconds=spent)


def check_plan(grid: Grid, model: MotionModel, table: ReservationTable, movers: Sequence[Mover],
               plan: CompletePlan) -> str:
    """Why the plan's paths are not safe beside what `table` holds ('' when they are): moves of
    the motion model only, from each robot's start to its goal, and no conflict (nav.checker)
    among them, the table's reservations and the standings of the movers that stay."""
    paths, starts = table_paths(table, grid)
    for m in movers:
        if m.robot not in plan.paths:
            paths[m.robot], starts[m.robot] = [m.start], table.base_time
            continue
        first, seq = plan.paths[m.robot]
        if model.cell_of[seq[0]] != grid.cell_id(m.start) or (
                model.heading_of(seq[0]) not in (None, m.heading)):
            return "robot %s's path does not start where it stands" % m.robot
        if grid.cell_of(model.cell_of[seq[-1]]) != plan.goals[m.robot]:
            return "robot %s's path does not end on its goal" % m.robot
        for i in range(1, len(seq)):
            if seq[i] not in model.succ[seq[i - 1]]:
                return "robot %s: step %d is no move of the %s model" % (
                    m.robot, first + i, model.name)
        paths[m.robot] = [grid.cell_of(model.cell_of[s]) for s in seq]
        starts[m.robot] = first
    problems = find_conflicts(paths, starts, is_free=grid.is_free, limit=3)
    if problems:
        return "; ".join(problems)
    rotation = find_rotation(paths, starts)
    if rotation:
        return rotation
    # a robot on its way may skip its planned waits: its next cell is its own until its
    # planned entry (ReservationTable.soft_claims), and no new path may enter it before
    for m in movers:
        if m.robot not in plan.paths:
            continue
        first, seq = plan.paths[m.robot]
        for i, s in enumerate(seq):
            for other, (since, until) in table.soft_claims.get(model.cell_of[s], {}).items():
                if since <= first + i < until:
                    return "robot %s enters %s at step %d, which %s may reach before step %d" % (
                        m.robot, list(grid.cell_of(model.cell_of[s])), first + i, other, until)
    return ""


def find_rotation(paths: Dict[str, Sequence[Cell]], starts: Dict[str, int]) -> str:
    """A rotation among the paths ('' when there is none): robots that enter, at one step, each
    the cell another of them leaves at that step, round a cycle (the executor cannot run it:
    module doc). A path holds its last cell for good after its end."""
    def at(robot: str, step: int) -> Cell:
        cells = paths[robot]
        i = min(max(step - starts[robot], 0), len(cells) - 1)
        return (cells[i][0], cells[i][1])
    ends = [starts[r] + len(p) - 1 for r, p in paths.items() if p]
    for step in range(min(starts.values(), default=0) + 1, max(ends, default=0) + 1):
        leaving: Dict[Cell, str] = {}     # cell -> the robot that leaves it at this step
        entering: Dict[str, Cell] = {}    # robot -> the cell it enters at this step
        for robot, cells in paths.items():
            if not cells or step <= starts[robot] or step > starts[robot] + len(cells) - 1:
                continue
            before, now = at(robot, step - 1), at(robot, step)
            if before != now:
                leaving[before], entering[robot] = robot, now
        for first in entering:
            robot, seen = first, []
            while robot in entering and robot not in seen:
                seen.append(robot)
                robot = leaving.get(entering[robot], "")
            if robot == first:
                return "rotation at step %d: %s move round a cycle" % (step, ", ".join(seen))
    return ""
