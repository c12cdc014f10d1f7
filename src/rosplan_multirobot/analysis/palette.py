"""Robot colours shared by the plots and the scenario GUI: 32 colours, any two at least 27 apart
in CIELAB (Delta E 1976), the first nine matplotlib's own, none close to white, black or the wall
grey. Robot i (in natural order: robot2 before robot10) gets ROBOT_COLOURS[i % 32]."""
from __future__ import annotations

from typing import Dict, Iterable, List

from ..world import _natural_key

ROBOT_COLOURS: List[str] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
    "#17becf", "#0000ff", "#ff1eff", "#3c4b00", "#5a00a5", "#f0b478", "#00e100", "#a5d296",
    "#ff0078", "#78004b", "#0069ff", "#00785a", "#c3c3ff", "#965a00", "#ff8787", "#c300a5",
    "#00e1a5", "#c369ff", "#879696", "#870f1e", "#ffb400", "#003c96", "#f0b4c3", "#87d21e",
]


def natural_sorted(names: Iterable[str]) -> List[str]:
    """robot1, robot2, ..., robot10 (not robot1, robot10, robot2)."""
    return sorted(names, key=_natural_key)


def robot_colours(names: Iterable[str]) -> Dict[str, str]:
    """A colour per robot, by the robots' natural order."""
    return {n: ROBOT_COLOURS[i % len(ROBOT_COLOURS)] for i, n in enumerate(natural_sorted(names))}
