"""Parking and progress: a robot stands where it is (park), reports the steps it reaches
(progress: what it held before is released, unless it cannot have got there), and gives up its
path (cancel). A report of a step the robot cannot have driven to yet, at ~max_speed since its
path was answered or its last report, is refused."""
from __future__ import annotations

import math
from typing import Sequence, Tuple

from .navigator import (
    Ack,
    Cell,
    NavAnswer,
    Outcome,
    Pose,
    as_cell,
    bad_request,
    clip,
    heading_of_yaw,
    is_int,
)
from .validation import RequestChecks


class ParkingRules(RequestChecks):
    def park(self, robot: str, pose: Pose) -> NavAnswer:
        """`robot` stands at `pose` (m, m, rad) from now on, for good, replacing its path or
        standing in one step. Forced: a robot stands where it stands. PLANNED when nobody else
        is planned there; BLOCKED (naming them) when other robots' reservations use the place:
        the standing is held either way, and they must replan."""
        with self._lock:
            bad = self._check_robot(robot)
            if bad is not None:
                return bad
            if (not isinstance(pose, (tuple, list)) or len(pose) != 3
                    or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in pose)):
                return bad_request("robot %s: pose %r is not three finite numbers"
                                   % (clip(robot), pose))
            x, y, yaw = (float(v) for v in pose)
            cell = self.world.cell_of(x, y)
            why = self._cell_problem(cell)
            if why is not None:
                return bad_request("robot %s: pose (%.2f, %.2f) is on cell %s, %s"
                                   % (clip(robot), x, y, list(cell), why))
            self._headings[robot] = heading_of_yaw(yaw)
            conflicts = sorted(self._stand(robot, (x, y, yaw)))
            step = self._standing_step(robot, cell)
            if conflicts:
                return NavAnswer(Outcome.BLOCKED, "robot %s stands at (%.2f, %.2f) from step %d; "
                                 "%s planned through it and must replan"
                                 % (robot, x, y, self.base_time, ", ".join(conflicts)),
                                 [step], tuple(conflicts))
            return NavAnswer(Outcome.PLANNED, "robot %s stands at (%.2f, %.2f) from step %d"
                             % (robot, x, y, self.base_time), [step])

    def park_on(self, robot: str, cell: Cell, heading: int = 0) -> NavAnswer:
        """park() at the centre of `cell`, facing grid heading `heading`."""
        if not (isinstance(cell, (tuple, list)) and len(cell) == 2 and all(map(is_int, cell))):
            return bad_request("robot %s: cell %r is not two integers" % (clip(robot), cell))
        if heading not in (0, 1, 2, 3):
            return bad_request("robot %s: heading %r: expected 0 (east), 1 (north), 2 (west) "
                               "or 3 (south)" % (clip(robot), heading))
        why = self._cell_problem(as_cell(cell))
        if why is not None:
            return bad_request("robot %s: cell %s is %s" % (clip(robot), list(cell), why))
        x, y = self.world.cell_center(tuple(cell))
        return self.park(robot, (x, y, heading * math.pi / 2))

    def progress(self, robot: str, cell: Cell, step: int) -> Ack:
        """`robot` reached `cell` at `step` of its path: release what it held before. Refused
        (state unchanged) when it is not on the robot's path, or when the robot cannot have got
        there: a robot planned on the way before it has not reported leaving."""
        with self._lock:
            bad = self._check_robot(robot)
            if bad is not None:
                return Ack(False, bad.message)
            if not (isinstance(cell, (tuple, list)) and len(cell) == 2
                    and all(map(is_int, cell))) or not is_int(step):
                return Ack(False, "robot %s: progress needs a cell [x, y] and a step, got %r, %r"
                           % (clip(robot), cell, step))
            self._report_blockers = ()
            too_fast = self._too_fast(robot, int(step))
            if too_fast:
                return Ack(False, too_fast)
            ack = self._progress(robot, (int(cell[0]), int(cell[1])), int(step))
            if ack.ok:
                self._reported[robot] = max(self._reported.get(robot, -1), int(step))
            if ack.ok and self.clock is not None and robot in self._since \
                    and step > self._since[robot][1]:
                self._since[robot] = (self.clock(), int(step))
            return ack

    def _too_fast(self, robot: str, step: int) -> str:
        """Why a report of `step` is ahead of what the robot can have driven since its path was
        answered or its last accepted report ('' when it is not)."""
        if self.clock is None or robot not in self._since:
            return ""
        then, last = self._since[robot]
        if step <= last:
            return ""
        metres = self._travel(robot, last, step)
        elapsed = max(0.0, self.clock() - then)
        if metres <= self.max_speed * elapsed + self.world.resolution / 2:
            return ""
        return ("robot %s cannot have reached step %d yet (the report is in the future): its path covers %.2f m from step %d, "
                "%.2f s ago (at most %.2f m/s)" % (robot, step, metres, last, elapsed,
                                                     self.max_speed))

    def _paths_answered(self, answered: Sequence[Tuple[str, NavAnswer]]) -> None:
        """Remember when each new path (and yield move) was answered: the time origin of the
        robots' progress."""
        if self.clock is None:
            return
        now = self.clock()
        for robot, a in answered:
            # a queued robot may have been given a path to its waiting place
            if not (a.success or a.outcome is Outcome.QUEUED) or not a.steps:
                continue
            self._since[robot] = (now, a.steps[0].step)
            for yielder, steps in a.yields.items():
                self._since[yielder] = (now, steps[0].step)

    def cancel(self, robot: str) -> Ack:
        """`robot` gives up its path: it stands where it last reported, for good."""
        with self._lock:
            bad = self._check_robot(robot)
            if bad is not None:
                return Ack(False, bad.message)
            return self._cancel(robot)
