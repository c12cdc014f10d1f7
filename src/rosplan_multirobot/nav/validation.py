"""Request checks every backend shares: the whole request is checked before anything changes,
and a bad one is answered BAD_REQUEST naming the field and why."""
from __future__ import annotations

from typing import Optional

from .backend import Backend
from .navigator import (
    MAX_NAME,
    MAX_START_DELAY,
    Cell,
    NavAnswer,
    PlanRequest,
    as_cell,
    bad_request,
    clip,
    is_int,
)


class RequestChecks(Backend):
    def _check_robot(self, robot: object) -> Optional[NavAnswer]:
        if not isinstance(robot, str) or not robot:
            return bad_request("empty robot name")
        if len(robot) > MAX_NAME:
            return bad_request("robot name of %d characters (at most %d): %s"
                               % (len(robot), MAX_NAME, clip(robot)))
        if self._robots is not None and robot not in self._robots:
            return bad_request("robot %s: unknown robot (known: %s)"
                               % (clip(robot), ", ".join(sorted(self._robots)) or
                                  "none: nav_multirobot's ~robots and ~robot_starts are empty"))
        return None

    def _validate(self, r: PlanRequest) -> Optional[NavAnswer]:
        """The whole request checked before anything changes (None: fine)."""
        bad = self._check_robot(r.robot)
        if bad is not None:
            return bad

        def fail(msg: str) -> NavAnswer:
            return bad_request("robot %s: %s" % (r.robot, msg))

        for what, cell in (("start", r.start), ("goal", r.goal)):
            if not (isinstance(cell, (tuple, list)) and len(cell) == 2 and all(map(is_int, cell))):
                return fail("%s cell %r is not two integers" % (what, cell))
            why = self._cell_problem(as_cell(cell))
            if why is not None:
                return fail("%s cell %s is %s" % (what, list(cell), why))
        if r.heading not in (0, 1, 2, 3) or not is_int(r.heading):
            return fail("start heading %r: expected 0 (east), 1 (north), 2 (west), 3 (south)"
                        % (r.heading,))
        e = r.earliest_start_step
        if not is_int(e) or e < -1:
            return fail("earliest_start_step %r: expected -1 (the base time) or a step >= 0"
                        % (e,))
        if e > self.base_time + MAX_START_DELAY:
            return fail("earliest_start_step %d is more than %d steps after the base time %d "
                        "(a path's steps must stay far within int32)"
                        % (e, MAX_START_DELAY, self.base_time))
        return None

    def _cell_problem(self, cell: Cell) -> Optional[str]:
        w = self.world
        if not (0 <= cell[0] < w.width and 0 <= cell[1] < w.height):
            return "off the %dx%d map" % (w.width, w.height)
        if self._blocked_cell(cell):
            return "a wall or a closed door"
        return None
