"""Plane geometry shared by the simulator and the renderer (pure, no pybullet)."""
from __future__ import annotations

import math
from typing import Dict, Iterable, List, Sequence, Tuple

Point = Tuple[float, float]

Cell = Tuple[int, int]
CellRect = Tuple[int, int, int, int]   # x0, y0, x1, y1: inclusive cell range


def _rect(r: List[int]) -> CellRect:
    return (r[0], r[1], r[2], r[3])


def merge_cells(cells: Iterable[Cell]) -> List[CellRect]:
    """Cover a set of cells with few axis-aligned rectangles: horizontal runs first, then runs with
    the same extent in consecutive rows are stacked. Fewer boxes = a faster broadphase."""
    cells = set(cells)
    runs_by_row = {}
    for y in sorted({c[1] for c in cells}):
        xs = sorted(c[0] for c in cells if c[1] == y)
        runs = []
        start = prev = xs[0]
        for x in xs[1:]:
            if x != prev + 1:
                runs.append((start, prev))
                start = x
            prev = x
        runs.append((start, prev))
        runs_by_row[y] = runs
    # (x0, x1) -> [x0, y0, x1, y1] still growing upwards
    open_rects: Dict[Tuple[int, int], List[int]] = {}
    done: List[CellRect] = []
    for y in sorted(runs_by_row):
        still_open = {}
        for run in runs_by_row[y]:
            rect = open_rects.pop(run, None)
            if rect is not None and rect[3] == y - 1:
                rect[3] = y
            else:
                if rect is not None:
                    done.append(_rect(rect))
                rect = [run[0], y, run[1], y]
            still_open[run] = rect
        done.extend(_rect(r) for r in open_rects.values())
        open_rects = still_open
    done.extend(_rect(r) for r in open_rects.values())
    return sorted(done, key=lambda r: (r[1], r[0]))


def rect_extent(rect: CellRect, resolution: float,
                origin: Tuple[float, float]) -> Tuple[Point, Point]:
    """Centre (x, y) and half sizes (hx, hy) in metres of a cell rectangle."""
    x0, y0, x1, y1 = rect
    hx = (x1 - x0 + 1) * resolution / 2.0
    hy = (y1 - y0 + 1) * resolution / 2.0
    return (origin[0] + x0 * resolution + hx, origin[1] + y0 * resolution + hy), (hx, hy)


def circle_overlaps_rect(cx: float, cy: float, radius: float, centre: Sequence[float],
                         half: Sequence[float]) -> bool:
    dx = max(abs(cx - centre[0]) - half[0], 0.0)
    dy = max(abs(cy - centre[1]) - half[1], 0.0)
    return math.hypot(dx, dy) < radius

