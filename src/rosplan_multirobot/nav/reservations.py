"""ReservationTable: the space-time cells (the seed's table Delta) held by planned robots.

A robot's path reserves its cell at every step from its start step to its arrival step
(vertex), every move between two cells (so nobody swaps with it), and its goal cell from the
arrival step on, for good (parking) until the robot is released, replanned or cancelled.
A robot known to stand somewhere before it has asked for a path (stand()) holds that cell from
the given step on, for good, until its first plan replaces the standing; a standing does not
hold back the base time (the robot reports no progress before it has a path).
Keys are ints over flat cell ids so the search's membership tests stay cheap:
vertex step * num_cells + cell, move (step * num_cells + from) * num_cells + to (arriving).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Collection, Dict, List, Optional, Set


class ReservationConflict(ValueError):
    """A path would take a space-time cell or move that another robot holds."""


@dataclass
class RobotReservation:
    start_step: int
    cells: List[int]          # cell id at start_step + i
    first_kept: int = 0       # index of the first step not yet released
    released_to: int = 0      # the robot reported this step: nothing before it is held
    standing: bool = False    # stands on cells[0] from start_step on and has no path yet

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
        self.standing_step: Dict[int, int] = {}  # cell -> step from which a standing robot holds it
        self.standing_owner: Dict[int, str] = {}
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
            else:
                p = self.standing_step.get(cell)
                if p is not None and step >= p:
                    who = self.standing_owner[cell]
        return who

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

    def standing_robot_at(self, cell: int) -> Optional[str]:
        return self.standing_owner.get(cell)

    @property
    def standing_robots(self) -> List[str]:
        return list(self.standing_owner.values())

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
    def reserve(self, robot: str, start_step: int, cells: List[int],
                overruled: Collection[str] = ()) -> None:
        """Hold `cells` (one per step from start_step) for `robot`, replacing its previous
        reservations; the last cell stays held from the arrival step on. The standings of the
        `overruled` robots do not count: they have to get out of the way when they plan (see
        OnlinePlanner.plan)."""
        if not cells:
            raise ValueError("robot %s: empty path" % robot)
        self._hold(robot, RobotReservation(start_step, list(cells)), overruled)

    def stand(self, robot: str, cell: int, step: int) -> None:
        """`robot`, which has no path yet, stands on `cell`: hold it from `step` on, for good,
        until the robot's first reservation replaces the standing."""
        self._hold(robot, RobotReservation(step, [cell], standing=True), ())

    def _hold(self, robot: str, res: RobotReservation, overruled: Collection[str]) -> None:
        previous = self._robots.get(robot)
        if previous is not None:
            self._drop(robot, previous)
        conflict = self._first_conflict(robot, res, overruled)
        if conflict is not None:
            if previous is not None:
                self._add(robot, previous)
            raise ReservationConflict("robot %s: %s" % (robot, conflict))
        self._add(robot, res)

    def release_before(self, robot: str, step: int) -> bool:
        """Drop `robot`'s reservations for steps before `step` (it reached step `step`)."""
        res = self._robots.get(robot)
        if res is None or res.standing:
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
    def _first_conflict(self, robot: str, res: RobotReservation,
                        overruled: Collection[str]) -> Optional[str]:
        nc = self.num_cells
        start_step, cells = res.start_step, res.cells
        for i, c in enumerate(cells):
            t = start_step + i
            who = self.owner_at(c, t)
            if who is not None and who != robot and not (
                    who in overruled and self.standing_owner.get(c) == who):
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
        if res.standing and goal in self.park_owner:
            return "stands on cell %d, where %s parks from step %d" % (
                goal, self.park_owner[goal], self.park_step[goal])
        return None

    def _add(self, robot: str, res: RobotReservation) -> None:
        if res.standing:
            cell = res.cells[0]
            self.standing_step[cell] = res.start_step
            self.standing_owner[cell] = robot
            self._robots[robot] = res
            return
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
        if res.standing:
            cell = res.cells[0]
            if self.standing_owner.get(cell) == robot:
                del self.standing_owner[cell]
                del self.standing_step[cell]
            del self._robots[robot]
            return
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
        # a standing robot reports nothing before it has a path: it must not pin the base
        kept = [r.first_kept_step for r in self._robots.values() if not r.standing]
        earliest = min(kept) if kept else released_step
        if earliest > self._base:
            self._base = earliest
