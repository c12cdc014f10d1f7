"""Yields: the rules by which robots standing without a path make room, and their yield moves.

Robots standing without a path yield, in this order, until a path is found:
  1. the one standing on the goal;
  2. the one whose place alone cuts the goal off from the start once everybody stands still;
  3. those near the shortest static path that keeps clear of the robots that do not yield;
  4. all of them.
A robot that yields and is not itself asking in this request or batch is given a yield move
(reserved at once, reported in NavAnswer.yields): back to its own place once the path has passed
when it only stands in the way, otherwise to the nearest free cell no other reservation uses --
a slot of its own waypoint first, then a cell of no waypoint. When no yield move exists, the
request is BLOCKED by that robot and nothing changes. A robot of the batch that got no path is
such a yielder too (two robots meeting head-on in an aisle, each planned through the other): the
paths through it are planned again, waiting at their starts while it gets out of the way, and
then it asks once more around them (NavigatorCore._retry_around). A robot whose path is taken
back holds again what it held before the batch (BLOCKED: nothing changed for it); when that is a
path not yet driven, the paths planned since around its new one that would cross it are taken
back first (NavigatorCore._withdraw), so the reservations never hold two paths in conflict.
"""
from __future__ import annotations

from collections import deque
from typing import Any, Dict, FrozenSet, List, Optional, Tuple

from .cells import NEIGHBOURS
from .navigator import Cell, NavAnswer, PathStep, PlanRequest
from .validation import RequestChecks


class YieldRules(RequestChecks):
    YIELD_CANDIDATES = 10        # goals tried for one yield move

    def _replan_yields(self, asking: FrozenSet[str]) -> Optional[str]:
        """Yield moves for every standing robot (not asking) whose place a path of this batch
        uses; the first robot without one (None: all moved)."""
        self._unyield_soft()
        need = sorted(robot for robot in self._standing_places("")
                      if robot not in asking and self._users_of_place(robot) & self._batch)
        for robot in need:
            moved = self._plan_yield(robot)
            if moved is None:
                return robot
            self._yield_steps[robot], self._soft[robot] = moved
        return None

    def _unyield_soft(self) -> None:
        """Take back this batch's yield moves: the yielders stand where they stood."""
        for robot, (taken, heading) in self._soft.items():
            self._take(robot)
            self._put_back(robot, taken)
            self._headings[robot] = heading
        self._soft, self._yield_steps = {}, {}

    @staticmethod
    def _attach_yields(planned: Dict[int, NavAnswer], moves: Dict[str, List[PathStep]]) -> None:
        """Report each yield move with the answers whose paths pass where the yielder stood (the
        first answer with a path when none does)."""
        if not moves:
            return
        done = [i for i, a in planned.items() if a.success]
        for robot, steps in moves.items():
            place = steps[0].cell
            hit = [i for i in done if any(s.cell == place for s in planned[i].steps)]
            for i in hit or done[:1]:
                planned[i].yields[robot] = steps
        for i in done:
            if planned[i].yields:
                planned[i].message += " (yield moves for %s)" % ", ".join(sorted(planned[i].yields))

    def _plan_yield(self, robot: str) -> Optional[Tuple[List[PathStep], Any]]:
        """A yield move for standing `robot`, reserved, with what it replaced (the standing and
        the heading); or None (its standing kept)."""
        place = self._standing_places("").get(robot)
        if place is None:
            return None
        start = self._place_cell(place)
        heading = self._headings.get(robot, 0)
        taken = self._take(robot)
        for goal in self._yield_goals(robot, start):
            req = PlanRequest(robot, start, heading, goal)
            found = self._search(req, goal, self.base_time, set())
            if found.success:
                self._reserve(robot, found, set())
                steps = self._steps(robot, found, self.base_time, heading)
                self._headings[robot] = steps[-1].heading
                return steps, (taken, heading)
        self._put_back(robot, taken)
        return None

    def _yield_goals(self, robot: str, start: Cell) -> List[Cell]:
        """Where a yielding robot may go: back to its own cell, else the nearest cells that no
        other reservation uses -- slots of its own waypoint first (it stays at its waypoint),
        then cells of no waypoint (it keeps other robots' goals free), then any."""
        own = [c for cells in self.slots.values() if start in cells for c in cells]
        slot_cells = {c for cells in self.slots.values() for c in cells}
        near = self._cells_by_distance(start, 12)
        rank = {c: i for i, c in enumerate(near)}
        mine = sorted((c for c in set(own) if c in rank), key=lambda c: rank[c])
        goals = [start] + mine
        goals += [c for c in near if c not in slot_cells and c not in goals]
        goals += [c for c in near if c not in goals]
        ok = [g for g in goals if g == start or not self._used_by_other(g, robot)]
        return ok[:self.YIELD_CANDIDATES]

    def _cells_by_distance(self, start: Cell, radius: int) -> List[Cell]:
        """Free cells within `radius` moves of `start`, nearest first (breadth first)."""
        seen = {start}
        queue = deque([(start, 0)])
        out = []
        while queue:
            cell, d = queue.popleft()
            if cell != start:
                out.append(cell)
            if d >= radius:
                continue
            for dx, dy in NEIGHBOURS:
                n = (cell[0] + dx, cell[1] + dy)
                if n in seen or self._cell_problem(n) is not None:
                    continue
                seen.add(n)
                queue.append((n, d + 1))
        return out
