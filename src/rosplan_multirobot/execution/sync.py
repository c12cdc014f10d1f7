"""Keeping execution in the planned order (an action-dependency graph over path steps).

nav_multirobot's paths are collision-free only if every robot moves exactly one cell per time
unit; real robots do not. The fix: a robot never enters a cell
before every robot that the plan put in that cell earlier has left it. "Left" is read from that
robot's progress, the highest step it reported in sub_goal_achieved: robot r, last in cell c at
step L before my step s, has left c once its progress reaches L + 1 (it arrived in its next cell).
Then the order of occupation of every cell is the planned one, whatever the speeds.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

Cell = Tuple[int, int]
Pose = Tuple[float, float, float]


@dataclass(frozen=True)
class Step:
    """One step of a planned path, as PathStep: absolute step number, cell, heading, move."""
    step: float             # absolute step (tick); fractional between two poses (timed_sync)
    x: int
    y: int
    heading: int
    move: int = 0
    time: float = 0.0
    # world pose (x, y, yaw) of a timed-pose path (roadmap backend); None on grid paths
    pose: Optional[Pose] = None

    @property
    def cell(self) -> Cell:
        return (self.x, self.y)



def pose_of(step: Step) -> Pose:
    """The world pose of a timed-pose path's step (every step of such a path has one)."""
    if step.pose is None:
        raise ValueError("step %d has no pose (a step of a grid path)" % step.step)
    return step.pose

class PlanBoard:
    """Every robot's latest planned path and its progress, as seen by one robot.

    Progress belongs to a path, not to a robot: a robot's next path starts at the base time of
    the reservations, which may be far below the last step it reached on its previous path, so
    carrying the old progress over would let others into cells it has not left yet. set_path
    therefore resets the robot's progress to the new path's first step (it is planned from where
    the robot stands), and a report counts only when its cell is the path's cell at that step
    (late reports of an old path travel on another connection than RobotPath). A report that
    arrives before its path is dropped, not kept: an old path's report can name the same cell
    and step as the new path and would move the progress too far; the robot's periodic repeat
    of its latest report (goto_waypoint's heartbeat) brings the progress back.
    """

    def __init__(self) -> None:
        self.paths: Dict[str, List[Step]] = {}
        self.progress: Dict[str, float] = {}
        self._cells: Dict[str, Dict[float, Cell]] = {}
        self._visits: Dict[str, Dict[Cell, List[float]]] = {}   # robot -> cell -> sorted steps
        # cell -> the robots whose path visits it: blockers() asks every robot's loop at every
        # tick, and looking at every path made that quadratic in the fleet (100 robots at 20 Hz:
        # 200,000 path lookups a second in one fleet host)
        self._visitors: Dict[Cell, Dict[str, None]] = {}
        # timed paths: robot -> (steps, bounding box of the poses from each index on)
        self._boxes: Dict[str, Tuple[List[float], List[Tuple[float, float, float, float]]]] = {}

    def set_path(self, robot: str, steps: Sequence[Step]) -> None:
        path = sorted(steps, key=lambda s: s.step)
        if self.paths.get(robot) == path:
            return              # the same path again (a latched message re-sent): keep progress
        self.paths[robot] = path
        self._cells[robot] = {s.step: s.cell for s in path}
        visits: Dict[Cell, List[float]] = {}
        for s in path:
            visits.setdefault((s.x, s.y), []).append(s.step)
        for cell in self._visits.get(robot, {}):
            if cell not in visits:
                del self._visitors[cell][robot]
        for cell in visits:
            self._visitors.setdefault(cell, {})[robot] = None
        self._visits[robot] = visits
        self._boxes.pop(robot, None)
        if path and all(s.pose is not None for s in path):
            boxes = []
            xmin = ymin = math.inf
            xmax = ymax = -math.inf
            for s in reversed(path):
                x, y = pose_of(s)[:2]
                xmin, xmax, ymin, ymax = min(xmin, x), max(xmax, x), min(ymin, y), max(ymax, y)
                boxes.append((xmin, ymin, xmax, ymax))
            boxes.reverse()
            self._boxes[robot] = ([s.step for s in path], boxes)
        self.progress.pop(robot, None)
        if not path:
            return
        self.progress[robot] = path[0].step

    def box_from(self, robot: str, progress: float) -> Optional[Tuple[float, float, float, float]]:
        """Bounding box of the poses of `robot`'s timed path from the pose before `progress`
        on (its rest of the way), or None without a timed path."""
        entry = self._boxes.get(robot)
        if entry is None:
            return None
        steps, boxes = entry
        k = max(0, bisect.bisect_right(steps, progress) - 1)
        return boxes[k]

    def reported_step(self, robot: str) -> Optional[Step]:
        """The step of `robot`'s path its progress has reached (the latest at or before it),
        or None without a path."""
        path = self.paths.get(robot)
        if not path:
            return None
        entry = self._boxes.get(robot)
        steps = entry[0] if entry is not None else [s.step for s in path]
        k = bisect.bisect_right(steps, self.progress.get(robot, path[0].step)) - 1
        return path[max(0, k)]

    def report(self, robot: str, step: float, cell: Optional[Cell] = None) -> bool:
        """robot reached `cell` at `step` (sub_goal_achieved); progress never goes back within
        a path. False when the report is not on the robot's current path (ignored)."""
        cells = self._cells.get(robot)
        if cells is not None and cell is not None and cells.get(step) != tuple(cell):
            return False        # not this path's cell at that step: an old or unknown path
        if step > self.progress.get(robot, -1):
            self.progress[robot] = step
        return True

    def blockers(self, robot: str, cell: Cell, step: float) -> List[Tuple[str, float]]:
        """(other robot, step it must reach) for every robot planned in `cell` before `step`
        that has not left it yet, and (other robot, inf) for a robot standing on `cell` at the
        end of its path (it will not leave: waiting does not help) or standing on it out of
        plan order. Empty: `robot` may enter `cell` for its step `step`.

        Out of plan order: the robot's latest report puts it on `cell` at a step after `step`.
        Then `robot`'s path was planned from a base time that has passed (nav planned it before
        a report of the other robot reached it, and that robot drove on meanwhile): the order
        says `robot` goes first, so nothing would hold it, yet the cell is taken. It is held
        like a robot parked in the way (the parked timeout, then a repair plans again from where
        the robots are), not driven into the other one."""
        waiting: List[Tuple[str, float]] = []
        cell = (cell[0], cell[1])
        for other in self._visitors.get(cell, ()):
            path = self.paths[other]
            if other == robot or not path:
                continue
            visits = self._visits[other][cell]
            progress = self.progress.get(other, -1)
            last_step = path[-1]
            if (last_step.x, last_step.y) == cell and progress >= last_step.step:
                waiting.append((other, math.inf))
                continue
            if progress > step and self._cells[other].get(progress) == cell:
                waiting.append((other, math.inf))     # there out of plan order (docstring)
                continue
            k = bisect.bisect_left(visits, step)
            if k == 0:
                continue
            needed = visits[k - 1] + 1
            if progress < needed:
                waiting.append((other, needed))
        return waiting
