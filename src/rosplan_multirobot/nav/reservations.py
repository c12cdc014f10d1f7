"""ReservationTable: the space-time cells (the seed's table Delta) held by planned robots.

A robot's path reserves its cell at every step from its start step to its arrival step
(vertex), every move between two cells (so nobody swaps with it), and its goal cell from the
arrival step on, for good (parking) until the robot is released, replanned or cancelled.
Keys are ints over flat cell ids so the search's membership tests stay cheap:
vertex step * num_cells + cell, move (step * num_cells + from) * num_cells + to (arriving).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Set


class ReservationConflict(ValueError):
    """A path would take a space-time cell or move that another robot holds."""


@dataclass
class RobotReservation:
    start_step: int
    cells: List[int]          # cell id at start_step + i
    first_kept: int = 0       # index of the first step not yet released
    released_to: int = 0      # the robot reported this step: nothing before it is held

    @property
    def arrival_step(self) -> int:
        return self.start_step + len(self.cells) - 1

    @property
    def first_kept_step(self) -> int:
        return max(self.start_step + self.first_kept, self.released_to)


class ReservationTable:
    def __init__(self, num_cells: int):
        self.num_cells = num_cells
        self.vertex: Dict[int, str] = {}
        self.moves: Dict[int, str] = {}
        self.park_step: Dict[int, int] = {}     # cell -> step from which it is held for good
        self.park_owner: Dict[int, str] = {}
        self._times_at: Dict[int, Set[int]] = {}
        self._robots: Dict[str, RobotReservation] = {}
        self.last_step = 0                      # no finite reservation lies beyond this step
        self._base = 0

    # --- queries used by the planner -------------------------------------------------------
    def owner_at(self, cell: int, step: int) -> Optional[str]:
        """The robot holding `cell` at `step`, or None."""
        who = self.vertex.get(step * self.num_cells + cell)
        if who is None:
            p = self.park_step.get(cell)
            if p is not None and step >= p:
                who = self.park_owner[cell]
        return who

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

    # --- updates ---------------------------------------------------------------------------
    def reserve(self, robot: str, start_step: int, cells: List[int]) -> None:
        """Hold `cells` (one per step from start_step) for `robot`, replacing its previous
        reservations; the last cell stays held from the arrival step on."""
        if not cells:
            raise ValueError("robot %s: empty path" % robot)
        previous = self._robots.get(robot)
        if previous is not None:
            self._drop(robot, previous)
        conflict = self._first_conflict(robot, start_step, cells)
        if conflict is not None:
            if previous is not None:
                self._add(robot, previous)
            raise ReservationConflict("robot %s: %s" % (robot, conflict))
        self._add(robot, RobotReservation(start_step, list(cells)))

    def release_before(self, robot: str, step: int) -> bool:
        """Drop `robot`'s reservations for steps before `step` (it reached step `step`)."""
        res = self._robots.get(robot)
        if res is None:
            return False
        keep_from = min(max(step - res.start_step, res.first_kept), len(res.cells) - 1)
        nc = self.num_cells
        for i in range(res.first_kept, keep_from):
            t = res.start_step + i
            self._del_vertex(res.cells[i], t)
            self.moves.pop(((t + 1) * nc + res.cells[i]) * nc + res.cells[i + 1], None)
        res.first_kept = keep_from
        res.released_to = max(res.released_to, step)
        self._advance_base(step)
        return True

    def restore(self, robot: str, res: RobotReservation) -> None:
        """Put back a reservation taken out with take() (the robot must hold none now)."""
        if robot in self._robots:
            raise ValueError("robot %s already holds reservations" % robot)
        self._add(robot, res)

    def take(self, robot: str) -> Optional[RobotReservation]:
        """Remove and return `robot`'s reservations (None if it holds none)."""
        res = self._robots.get(robot)
        if res is not None:
            self._drop(robot, res)
        return res

    def cancel(self, robot: str) -> bool:
        res = self._robots.get(robot)
        if res is None:
            return False
        self._drop(robot, res)
        self._advance_base(self._base)
        return True

    # --- internals -------------------------------------------------------------------------
    def _first_conflict(self, robot: str, start_step: int, cells: List[int]) -> Optional[str]:
        nc = self.num_cells
        for i, c in enumerate(cells):
            t = start_step + i
            who = self.owner_at(c, t)
            if who is not None and who != robot:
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
        return None

    def _add(self, robot: str, res: RobotReservation) -> None:
        nc = self.num_cells
        cells = res.cells
        last = len(cells) - 1
        for i in range(res.first_kept, last):
            t = res.start_step + i
            self.vertex[t * nc + cells[i]] = robot
            self._times_at.setdefault(cells[i], set()).add(t)
            self.moves[((t + 1) * nc + cells[i]) * nc + cells[i + 1]] = robot
        goal = cells[-1]
        self.park_step[goal] = res.arrival_step
        self.park_owner[goal] = robot
        self._robots[robot] = res
        if res.arrival_step > self.last_step:
            self.last_step = res.arrival_step

    def _drop(self, robot: str, res: RobotReservation) -> None:
        nc = self.num_cells
        cells = res.cells
        for i in range(res.first_kept, len(cells) - 1):
            t = res.start_step + i
            self._del_vertex(cells[i], t)
            self.moves.pop(((t + 1) * nc + cells[i]) * nc + cells[i + 1], None)
        goal = cells[-1]
        if self.park_owner.get(goal) == robot:
            del self.park_owner[goal]
            del self.park_step[goal]
        del self._robots[robot]

    def _del_vertex(self, cell: int, step: int) -> None:
        self.vertex.pop(step * self.num_cells + cell, None)
        times = self._times_at.get(cell)
        if times is not None:
            times.discard(step)
            if not times:
                del self._times_at[cell]

    def _advance_base(self, released_step: int) -> None:
        if self._robots:
            earliest = min(r.first_kept_step for r in self._robots.values())
        else:
            earliest = released_step
        if earliest > self._base:
            self._base = earliest
