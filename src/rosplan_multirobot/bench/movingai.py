"""Readers for the MovingAI MAPF benchmark: .map (octile grid) and .scen (agents).

Coordinates are kept as in the files: x = column, y = row counted from the top.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import List

from rosplan_multirobot.nav.cells import Cell, Grid

FREE_CHARS = set(".GS")
BLOCKED_CHARS = set("@OTW")


class MovingAIError(ValueError):
    """A .map or .scen file is malformed; the message names the file and line."""


@dataclass(frozen=True)
class ScenarioAgent:
    start: Cell
    goal: Cell
    optimal_length: float


def read_map(path: str) -> Grid:
    with open(path) as f:
        lines = f.read().splitlines()
    header = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        i += 1
    if i == len(lines):
        raise MovingAIError("%s: no 'map' line after the header" % path)
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError) as err:
        raise MovingAIError("%s: header needs integer 'height' and 'width'" % path) from err
    rows = lines[i + 1:i + 1 + height]
    if len(rows) != height:
        raise MovingAIError("%s: %d map rows, header says %d" % (path, len(rows), height))
    blocked = []
    for y, row in enumerate(rows):
        if len(row) < width:
            raise MovingAIError("%s line %d: %d cells, expected %d"
                                % (path, i + 2 + y, len(row), width))
        for x, ch in enumerate(row[:width]):
            if ch in BLOCKED_CHARS:
                blocked.append((x, y))
            elif ch not in FREE_CHARS:
                raise MovingAIError("%s line %d column %d: unknown cell '%s'"
                                    % (path, i + 2 + y, x + 1, ch))
    return Grid(width, height, blocked, name=os.path.splitext(os.path.basename(path))[0])


def read_scen(path: str) -> List[ScenarioAgent]:
    agents = []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            parts = line.split()
            if not parts or parts[0] == "version":
                continue
            if len(parts) < 9:
                raise MovingAIError("%s line %d: expected 9 fields, got %d"
                                    % (path, number, len(parts)))
            try:
                sx, sy, gx, gy = (int(v) for v in parts[4:8])
                optimal = float(parts[8])
            except ValueError as err:
                raise MovingAIError("%s line %d: start/goal must be integers" % (path, number)) from err
            agents.append(ScenarioAgent((sx, sy), (gx, gy), optimal))
    return agents
