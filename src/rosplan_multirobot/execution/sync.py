"""Keeping execution in the planned order (an action-dependency graph over path steps).

nav_multirobot's paths are collision-free only if every robot moves exactly one cell per time
unit; real robots do not (the seed's stated weakness). The fix: a robot never enters a cell
before every robot that the plan put in that cell earlier has left it. "Left" is read from that
robot's progress, the highest step it reported in sub_goal_achieved: robot r, last in cell c at
step L before my step s, has left c once its progress reaches L + 1 (it arrived in its next cell).
Then the order of occupation of every cell is the planned one, whatever the speeds.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

Cell = Tuple[int, int]


@dataclass(frozen=True)
class Step:
    """One step of a planned path, as PathStep: absolute step number, cell, heading, move."""
    step: int
    x: int
    y: int
    heading: int
    move: int = 0
    time: float = 0.0

    @property
    def cell(self) -> Cell:
        return (self.x, self.y)


FORWARD, TURN_LEFT, TURN_RIGHT, WAIT = 0, 1, 2, 3


class PlanBoard:
    """Every robot's latest planned path and its progress, as seen by one robot."""

    def __init__(self):
        self.paths: Dict[str, List[Step]] = {}
        self.progress: Dict[str, int] = {}

    def set_path(self, robot: str, steps: Sequence[Step]) -> None:
        self.paths[robot] = sorted(steps, key=lambda s: s.step)

    def clear_path(self, robot: str) -> None:
        self.paths.pop(robot, None)

    def report(self, robot: str, step: int) -> None:
        """robot reached the cell of `step` (sub_goal_achieved); progress never goes back."""
        if step > self.progress.get(robot, -1):
            self.progress[robot] = step

    def blockers(self, robot: str, cell: Cell, step: int) -> List[Tuple[str, int]]:
        """(other robot, step it must reach) for every robot planned in `cell` before `step`
        that has not left it yet. Empty: `robot` may enter `cell` for its step `step`."""
        waiting: List[Tuple[str, int]] = []
        for other, path in self.paths.items():
            if other == robot or not path:
                continue
            last = _last_step_in(path, cell, step)
            if last is None:
                continue
            needed = last + 1
            if self.progress.get(other, -1) < needed:
                waiting.append((other, needed))
        return waiting


def _last_step_in(path: Sequence[Step], cell: Cell, before: int) -> Optional[int]:
    last = None
    for s in path:
        if s.step >= before:
            break
        if s.cell == cell:
            last = s.step
    return last
