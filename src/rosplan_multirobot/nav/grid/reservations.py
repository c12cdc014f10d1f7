"""ReservationTable: the space-time cells held by the robots of the grid backend.

Every robot in the table holds, at every step from the base time on, the cells where it may be:
- a robot with a path holds its cell at every step from its start step to its arrival step
  (vertex), every move between two cells (so nobody swaps with it), its goal cell from the
  arrival on (parking), and the cell of its latest report (or its start) from the base time up
  to that step: it stands there now, whatever the plan time of the others. Its next cell is
  held softly from the base time until its planned entry once the robot has reported a step of
  the path (it may be driving): the executor lets a robot skip its
  planned waits and enter as soon as the robots planned there before it have left, so a later
  plan must not squeeze in ahead of it (a soft hold only keeps new searches out: it is no
  conflict for what is reserved already, nor for progress reports);
- a standing robot (no path: before its first plan, after its arrival, after park or cancel)
  holds its cells -- one, or every cell its disc overlaps when it stopped between cells -- from
  the given step on, for good. A standing does not hold back the base time (the robot reports no
  progress) and may be overruled by a request that needs its place (it is then given a yield
  move, nav/core.py).
Keys are ints over flat cell ids so the search's membership tests stay cheap:
vertex step * num_cells + cell, move (step * num_cells + from) * num_cells + to (arriving).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Collection, Dict, Iterable, List, Optional, Set, Tuple


class ReservationConflict(ValueError):
    """A path would take a space-time cell or move that another robot holds."""


@dataclass
class RobotReservation:
    start_step: int
    cells: List[int]          # path: cell id at start_step + i; standing: the cells held
    first_kept: int = 0       # index of the first step not yet released
    released_to: int = 0      # the robot reported this step: nothing before it is held
    standing: bool = False    # holds `cells` from start_step on, for good, without a path
    hold_from: int = 0        # path: its current cell is held from this step to first_kept_step
    arrived: int = -1         # standing after arriving: the arrival step it reported
    started: bool = False     # path: the robot has reported a step of it (it may be moving)

    @property
    def arrival_step(self) -> int:
        return self.start_step + len(self.cells) - 1

    @property
    def first_kept_step(self) -> int:
        return max(self.start_step + self.first_kept, self.released_to)

    @property
    def current_cell(self) -> int:
        return self.cells[0] if self.standing else self.cells[self.first_kept]


class ReservationTable:
    def __init__(self, num_cells: int):
        self.num_cells = num_cells
        self.vertex: Dict[int, str] = {}
        # cell -> robot -> [from, until) steps it holds that cell softly (its next cell)
        self.soft_claims: Dict[int, Dict[str, Tuple[int, int]]] = {}
        self.moves: Dict[int, str] = {}
        self.park_step: Dict[int, int] = {}     # cell -> step from which it is held for good
        self.park_owner: Dict[int, str] = {}
        self.standing_step: Dict[int, int] = {}  # cell -> step from which a standing robot holds it
        self.standing_owner: Dict[int, str] = {}
        self._times_at: Dict[int, Set[int]] = {}
        self._robots: Dict[str, RobotReservation] = {}
        self.last_step = 0                      # no finite reservation lies beyond this step
        self._base = 0

    def copy(self) -> "ReservationTable":
        out = ReservationTable.__new__(ReservationTable)
        out.num_cells = self.num_cells
        out.vertex, out.moves = dict(self.vertex), dict(self.moves)
        out.soft_claims = {c: dict(claims) for c, claims in self.soft_claims.items()}
        out.park_step, out.park_owner = dict(self.park_step), dict(self.park_owner)
        out.standing_step, out.standing_owner = dict(self.standing_step), dict(self.standing_owner)
        out._times_at = {c: set(t) for c, t in self._times_at.items()}
        out._robots = {r: replace(res, cells=list(res.cells)) for r, res in self._robots.items()}
        out.last_step, out._base = self.last_step, self._base
        return out

    # --- queries used by the planner -------------------------------------------------------
    def owner_at(self, cell: int, step: int) -> Optional[str]:
        """The robot holding `cell` at `step`, or None."""
        who = self.vertex.get(step * self.num_cells + cell)
        if who is None:
            p = self.park_step.get(cell)
            if p is not None and step >= p:
                who = self.park_owner[cell]
            else:
                p = self.standing_step.get(cell)
                if p is not None and step >= p:
                    who = self.standing_owner[cell]
        return who

    def holders_between(self, cell: int, first: int, last: int,
                        robot: str = "") -> Set[str]:
        """The robots other than `robot` holding `cell` at some step in [first, last] (soft
        holds not counted)."""
        found = set()
        for t in range(first, last + 1):
            who = self.owner_at(cell, t)
            if who is not None and who != robot:
                found.add(who)
        return found

    def held_for_good(self, overruled: Collection[str] = ()) -> Dict[int, int]:
        """cell -> step from which it stays held (parked and standing robots), without the
        standings of the `overruled` robots; the parking dict itself when nobody else stands."""
        standing = [(c, p) for c, p in self.standing_step.items()
                    if self.standing_owner[c] not in overruled]
        if not standing:
            return self.park_step
        held = dict(self.park_step)
        for cell, step in standing:
            held[cell] = min(step, held.get(cell, step))
        return held

    def holder_for_good(self, cell: int) -> Optional[str]:
        return self.park_owner.get(cell) or self.standing_owner.get(cell)

    @property
    def standing_robots(self) -> List[str]:
        return sorted(r for r, res in self._robots.items() if res.standing)

    def standing_cells(self, robot: str) -> List[int]:
        res = self._robots.get(robot)
        return list(res.cells) if res is not None and res.standing else []

    def last_vertex_step(self, cell: int) -> int:
        """Last step any robot passes through `cell` (-1 if none; parking not included)."""
        times = self._times_at.get(cell)
        return max(times) if times else -1

    @property
    def base_time(self) -> int:
        """The earliest step still reserved, never moving backwards (0 for a fresh table)."""
        return self._base

    @property
    def robots(self) -> List[str]:
        return list(self._robots)

    def reservation(self, robot: str) -> Optional[RobotReservation]:
        return self._robots.get(robot)

    def users_of(self, cells: Iterable[int], from_step: int, robot: str = "") -> Set[str]:
        """Robots other than `robot` whose reservations use one of `cells` at a step >= from_step
        (their paths, holds, parkings and standings)."""
        wanted = set(cells)
        found = set()
        for other, res in self._robots.items():
            if other == robot:
                continue
            if res.standing:
                if wanted & set(res.cells):
                    found.add(other)
                continue
            first = res.first_kept
            if res.cells[-1] in wanted or res.cells[first] in wanted:
                found.add(other)
                continue
            for i in range(first, len(res.cells)):
                if res.start_step + i >= from_step and res.cells[i] in wanted:
                    found.add(other)
                    break
        return found

    # --- updates ---------------------------------------------------------------------------
    def reserve(self, robot: str, start_step: int, cells: List[int],
                overruled: Collection[str] = ()) -> None:
        """Hold `cells` (one per step from start_step) for `robot`, replacing its previous
        reservations; the start cell is held from the base time, the last cell from the arrival
        on. The standings of the `overruled` robots do not count (they are given yield moves)."""
        if not cells:
            raise ValueError("robot %s: empty path" % robot)
        res = RobotReservation(start_step, list(cells), hold_from=min(self._base, start_step))
        previous = self._robots.get(robot)
        if previous is not None:
            self._drop(robot, previous)
        conflict = self._first_conflict(robot, res, overruled)
        if conflict is not None:
            if previous is not None:
                self._add(robot, previous)
            raise ReservationConflict("robot %s: %s" % (robot, conflict))
        self._add(robot, res)

    def stand(self, robot: str, cells: Iterable[int], step: int, arrived: int = -1) -> Set[str]:
        """`robot` stands on `cells` from `step` on, for good, replacing whatever it held.
        Forced: a robot stands where it stands. Returns the other robots whose reservations
        use those cells from `step` on (they must replan); a cell another standing robot already
        holds stays that robot's."""
        cells = list(dict.fromkeys(cells))
        if not cells:
            raise ValueError("robot %s: stands on no cell" % robot)
        previous = self._robots.get(robot)
        if previous is not None:
            self._drop(robot, previous)
        conflicts = self.users_of(cells, step, robot)
        self._add(robot, RobotReservation(step, cells, standing=True, arrived=arrived))
        self._advance_base(self._base)
        return conflicts

    def release_before(self, robot: str, step: int) -> bool:
        """Drop `robot`'s reservations for steps before `step` (it reached step `step`); at its
        arrival step the robot becomes a standing on its goal."""
        res = self._robots.get(robot)
        if res is None or res.standing:
            return False
        if step >= res.arrival_step:
            self.stand(robot, [res.cells[-1]], self._base, arrived=res.arrival_step)
            self._advance_base(res.arrival_step)
            return True
        self._drop(robot, res)
        res.first_kept = min(max(step - res.start_step, res.first_kept), len(res.cells) - 1)
        res.released_to = max(res.released_to, step)
        res.hold_from = self._base
        res.started = True
        self._add(robot, res)
        self._advance_base(step)
        return True

    def take(self, robot: str) -> Optional[RobotReservation]:
        """Remove and return `robot`'s reservations (None if it holds none)."""
        res = self._robots.get(robot)
        if res is not None:
            self._drop(robot, res)
        return res

    def restore(self, robot: str, res: RobotReservation) -> None:
        """Put back a reservation taken out with take() (the robot must hold none now)."""
        if robot in self._robots:
            raise ValueError("robot %s already holds reservations" % robot)
        self._add(robot, res)

    def remove(self, robot: str) -> bool:
        """Forget `robot` entirely (only for robots the navigator does not know)."""
        res = self._robots.get(robot)
        if res is None:
            return False
        self._drop(robot, res)
        self._advance_base(self._base)
        return True

    # --- internals -------------------------------------------------------------------------
    def _first_conflict(self, robot: str, res: RobotReservation,
                        overruled: Collection[str]) -> Optional[str]:
        nc = self.num_cells
        start_step, cells = res.start_step, res.cells

        def holder(c: int, t: int) -> Optional[str]:
            who = self.owner_at(c, t)
            if who is None or who == robot or (
                    who in overruled and self.standing_owner.get(c) == who):
                return None
            return who

        for t in range(res.hold_from, start_step):
            who = holder(cells[0], t)
            if who is not None:
                return "start cell %d at step %d (before the start) is held by %s" % (
                    cells[0], t, who)
        for i, c in enumerate(cells):
            t = start_step + i
            who = holder(c, t)
            if who is not None:
                return "cell %d at step %d is held by %s" % (c, t, who)
            if i and cells[i - 1] != c:
                who = self.moves.get((t * nc + c) * nc + cells[i - 1])
                if who is not None:
                    return "swaps cells %d and %d with %s at step %d" % (cells[i - 1], c, who, t)
        goal, arrival = cells[-1], start_step + len(cells) - 1
        last = self.last_vertex_step(goal)
        if last >= arrival:
            return "parks on cell %d at step %d but another robot passes there at step %d" % (
                goal, arrival, last)
        other = self.park_owner.get(goal)
        if other is not None and other != robot:
            # both would hold it for good (and the table keeps one parking per cell)
            return "parks on cell %d, where %s parks from step %d" % (
                goal, other, self.park_step[goal])
        return None

    def conflicts_of(self, robot: str, res: RobotReservation) -> Set[str]:
        """The other robots whose paths or parkings collide with `res`, a path of `robot` as
        take() returned it, were it restored now: the cells, holds, swaps and parking reserve()
        checks, from the first step it still holds. Standings are not counted (a standing in a
        path's way is overruled and given a yield move, nav/core.py), nor are soft holds."""
        if res.standing:
            return set()
        nc = self.num_cells
        cells, first, start = res.cells, res.first_kept, res.start_step
        found: Set[str] = set()

        def note(who: Optional[str]) -> None:
            if who is not None and who != robot:
                found.add(who)

        def path_holder(c: int, t: int) -> Optional[str]:
            who = self.vertex.get(t * nc + c)
            if who is None and self.park_step.get(c, t + 1) <= t:
                who = self.park_owner[c]
            return who

        for t in range(res.hold_from, start + first):
            note(path_holder(cells[first], t))
        for i in range(first, len(cells)):
            t = start + i
            note(path_holder(cells[i], t))
            if i > first and cells[i - 1] != cells[i]:
                note(self.moves.get((t * nc + cells[i]) * nc + cells[i - 1]))
        goal, arrival = cells[-1], res.arrival_step
        for t in self._times_at.get(goal, ()):
            if t >= arrival:
                note(self.vertex.get(t * nc + goal))
        note(self.park_owner.get(goal))      # both would hold it for good
        return found

    def soft_holder(self, cell: int, step: int) -> Optional[str]:
        """A robot holding `cell` softly at `step` (its next cell), or None."""
        for robot, (first, until) in self.soft_claims.get(cell, {}).items():
            if first <= step < until:
                return robot
        return None

    def _set_vertex(self, cell: int, step: int, robot: str) -> None:
        key = step * self.num_cells + cell
        if self.vertex.setdefault(key, robot) == robot:
            self._times_at.setdefault(cell, set()).add(step)

    def _next_cell(self, res: RobotReservation) -> Optional[int]:
        """Index of the first cell after the robot's current one that differs from it."""
        cells, here = res.cells, res.cells[res.first_kept]
        for j in range(res.first_kept + 1, len(cells)):
            if cells[j] != here:
                return j
        return None

    def _add(self, robot: str, res: RobotReservation) -> None:
        self._robots[robot] = res
        if res.standing:
            for cell in res.cells:
                if cell not in self.standing_owner:
                    self.standing_step[cell] = res.start_step
                    self.standing_owner[cell] = robot
            return
        nc = self.num_cells
        cells = res.cells
        last = len(cells) - 1
        first = res.first_kept
        for t in range(res.hold_from, res.start_step + first):
            self._set_vertex(cells[first], t, robot)
        for i in range(first, last):
            t = res.start_step + i
            self._set_vertex(cells[i], t, robot)
            self.moves[((t + 1) * nc + cells[i]) * nc + cells[i + 1]] = robot
        j = self._next_cell(res) if res.started else None
        if j is not None:
            self.soft_claims.setdefault(cells[j], {})[robot] = (res.hold_from, res.start_step + j)
        goal = cells[-1]
        self.park_step[goal] = res.arrival_step
        self.park_owner[goal] = robot
        if res.arrival_step > self.last_step:
            self.last_step = res.arrival_step

    def _drop(self, robot: str, res: RobotReservation) -> None:
        del self._robots[robot]
        if res.standing:
            for cell in res.cells:
                if self.standing_owner.get(cell) == robot:
                    del self.standing_owner[cell]
                    del self.standing_step[cell]
            return
        nc = self.num_cells
        cells = res.cells
        first = res.first_kept
        j = self._next_cell(res) if res.started else None
        if j is not None:
            claims = self.soft_claims.get(cells[j], {})
            claims.pop(robot, None)
            if not claims:
                self.soft_claims.pop(cells[j], None)
        for t in range(res.hold_from, res.start_step + first):
            self._del_vertex(cells[first], t, robot)
        for i in range(first, len(cells) - 1):
            t = res.start_step + i
            self._del_vertex(cells[i], t, robot)
            key = ((t + 1) * nc + cells[i]) * nc + cells[i + 1]
            if self.moves.get(key) == robot:
                del self.moves[key]
        goal = cells[-1]
        if self.park_owner.get(goal) == robot:
            del self.park_owner[goal]
            del self.park_step[goal]

    def _del_vertex(self, cell: int, step: int, robot: str) -> None:
        key = step * self.num_cells + cell
        if self.vertex.get(key) != robot:
            return
        del self.vertex[key]
        times = self._times_at.get(cell)
        if times is not None:
            times.discard(step)
            if not times:
                del self._times_at[cell]

    def _advance_base(self, released_step: int) -> None:
        # a standing robot reports nothing: it must not pin the base
        kept = [r.first_kept_step for r in self._robots.values() if not r.standing]
        earliest = min(kept) if kept else max(released_step, self._base)
        if earliest > self._base:
            self._base = earliest
