"""Independent conflict checker for planned paths (shares no code with the planner).

A path is a list of cells, one per step from its start step; after its last step the robot
stays on its last cell for good. Checks: every move is a wait or a step to a 4-neighbour on
a free cell, no two robots on one cell at one step (parked robots included), no two robots
swapping cells between two steps.
"""
from __future__ import annotations

from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

Cell = Tuple[int, int]


def find_conflicts(paths: Dict[str, Sequence[Cell]], start_steps: Optional[Dict[str, int]] = None,
                   is_free: Optional[Callable[[Cell], bool]] = None, limit: int = 20) -> List[str]:
    """Return up to `limit` human-readable violations (empty list = the paths are safe)."""
    start_steps = start_steps or {}
    problems: List[str] = []
    spans = {}
    for name, path in paths.items():
        if not path:
            problems.append("%s: empty path" % name)
            continue
        s0 = start_steps.get(name, 0)
        spans[name] = (s0, s0 + len(path) - 1)
        problems.extend(_move_problems(name, path, s0, is_free))
    if not spans:
        return problems
    first = min(s for s, _ in spans.values())
    last = max(e for _, e in spans.values())

    def where(name: str, step: int) -> Optional[Cell]:
        s0, end = spans[name]
        if step < s0:
            return None        # not yet planned: nothing reserved
        p = paths[name][min(step, end) - s0]
        return (p[0], p[1])

    for step in range(first, last + 1):
        problems.extend(_vertex_conflicts(spans, where, step))
        if step > first:
            problems.extend(_swap_conflicts(spans, where, step))
        if len(problems) >= limit:
            break
    return problems[:limit]


Where = Callable[[str, int], Optional[Cell]]     # (robot, step) -> its cell, None before its path


def _move_problems(name: str, path: Sequence[Cell], s0: int,
                   is_free: Optional[Callable[[Cell], bool]]) -> List[str]:
    """A path's steps on blocked cells and its moves to a cell that is not a 4-neighbour."""
    problems = []
    for i, cell in enumerate(path):
        cell = (cell[0], cell[1])
        if is_free is not None and not is_free(cell):
            problems.append("%s: step %d on blocked cell %s" % (name, s0 + i, cell))
        if i:
            prev = (path[i - 1][0], path[i - 1][1])
            if abs(prev[0] - cell[0]) + abs(prev[1] - cell[1]) > 1:
                problems.append("%s: jumps from %s to %s at step %d" % (name, prev, cell, s0 + i))
    return problems


def _vertex_conflicts(robots: Iterable[str], where: Where, step: int) -> List[str]:
    problems = []
    occupied: Dict[Cell, str] = {}
    for name in robots:
        here = where(name, step)
        if here is None:
            continue
        other = occupied.get(here)
        if other is not None:
            problems.append("vertex conflict: %s and %s on %s at step %d" % (other, name, here, step))
        occupied[here] = name
    return problems


def _swap_conflicts(robots: Iterable[str], where: Where, step: int) -> List[str]:
    """Robots swapping cells between step - 1 and step."""
    problems = []
    moved: Dict[Tuple[Cell, Cell], str] = {}
    for name in robots:
        a, b = where(name, step - 1), where(name, step)
        if a is None or b is None or a == b:
            continue
        other = moved.get((b, a))
        if other is not None:
            problems.append("swap conflict: %s and %s between %s and %s at steps %d-%d"
                            % (other, name, a, b, step - 1, step))
        moved[(a, b)] = name
    return problems


def check_result_paths(paths: Iterable[Optional[Sequence[Cell]]],
                       is_free: Optional[Callable[[Cell], bool]] = None) -> List[str]:
    """Convenience for batch results: paths indexed by agent, all starting at step 0."""
    named = {str(i): p for i, p in enumerate(paths) if p is not None}
    return find_conflicts(named, is_free=is_free)
