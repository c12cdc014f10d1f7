"""World files (worlds/*.yaml): the one map format read by the simulator, nav_multirobot and
the problem generator.

A world is an occupancy grid of square cells (rows listed from the top, y = 0 at the bottom, as
map_server images), named waypoints on cells, and doors that block cells while closed.
"""
from __future__ import annotations

import os
from collections import deque
from dataclasses import dataclass, field
from typing import Dict, FrozenSet, Iterable, List, Optional, Set, Tuple

import yaml

Cell = Tuple[int, int]

WALL, FREE, DOOR = "#", ".", "D"


class WorldError(ValueError):
    """A world file is malformed; the message names the file and the key or row at fault."""


@dataclass(frozen=True)
class Door:
    name: str
    cells: Tuple[Cell, ...]
    between: Tuple[str, str]
    operated_from: Tuple[str, ...]
    initially_open: bool


@dataclass
class World:
    name: str
    resolution: float
    origin: Tuple[float, float]
    width: int
    height: int
    walls: FrozenSet[Cell]
    waypoints: Dict[str, Cell]
    doors: Dict[str, Door] = field(default_factory=dict)
    path: str = "<memory>"

    def in_bounds(self, cell: Cell) -> bool:
        x, y = cell
        return 0 <= x < self.width and 0 <= y < self.height

    def is_wall(self, cell: Cell) -> bool:
        return cell in self.walls or not self.in_bounds(cell)

    def door_at(self, cell: Cell) -> Optional[Door]:
        for door in self.doors.values():
            if cell in door.cells:
                return door
        return None

    def blocked(self, open_doors: Optional[Iterable[str]] = None) -> Set[Cell]:
        """Cells no robot may occupy: walls, plus the cells of every door not in open_doors
        (None = the doors' initial states)."""
        if open_doors is None:
            open_doors = [d.name for d in self.doors.values() if d.initially_open]
        opened = set(open_doors)
        cells = set(self.walls)
        for door in self.doors.values():
            if door.name not in opened:
                cells.update(door.cells)
        return cells

    def is_free(self, cell: Cell, open_doors: Optional[Iterable[str]] = None) -> bool:
        return self.in_bounds(cell) and cell not in self.blocked(open_doors)

    def cell_center(self, cell: Cell) -> Tuple[float, float]:
        return (self.origin[0] + (cell[0] + 0.5) * self.resolution,
                self.origin[1] + (cell[1] + 0.5) * self.resolution)

    def cell_of(self, x: float, y: float) -> Cell:
        return (int((x - self.origin[0]) // self.resolution),
                int((y - self.origin[1]) // self.resolution))

    def waypoint_position(self, name: str) -> Tuple[float, float]:
        if name not in self.waypoints:
            raise WorldError("%s: unknown waypoint '%s' (known: %s)"
                             % (self.path, name, ", ".join(sorted(self.waypoints))))
        return self.cell_center(self.waypoints[name])

    def waypoint_at(self, cell: Cell) -> Optional[str]:
        for name, c in self.waypoints.items():
            if c == cell:
                return name
        return None

    def regions(self, open_doors: Optional[Iterable[str]] = None) -> List[Set[str]]:
        """Waypoints grouped by the free region they lie in (4-connected flood fill)."""
        blocked = self.blocked(open_doors)
        seen: Dict[Cell, int] = {}
        groups: List[Set[str]] = []
        for name in sorted(self.waypoints, key=_natural_key):
            start = self.waypoints[name]
            if start in seen:
                groups[seen[start]].add(name)
                continue
            index = len(groups)
            groups.append({name})
            queue = deque([start])
            seen[start] = index
            while queue:
                x, y = queue.popleft()
                for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                    if n not in seen and self.in_bounds(n) and n not in blocked:
                        seen[n] = index
                        queue.append(n)
        return groups

    def connections(self, open_doors: Optional[Iterable[str]] = None) -> Set[Tuple[str, str]]:
        """Ordered waypoint pairs (a, b), a != b, joined by free space: the PDDL `connected` facts.
        Doors are closed unless in open_doors (None = their initial states)."""
        pairs = set()
        for group in self.regions(open_doors):
            for a in group:
                for b in group:
                    if a != b:
                        pairs.add((a, b))
        return pairs


def _natural_key(name: str):
    import re
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def load_world(path: str) -> World:
    """Read and check a world file; raises WorldError naming the file and the key or row."""
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise WorldError("%s: cannot read world file: %s" % (path, e.strerror)) from e
    except yaml.YAMLError as e:
        raise WorldError("%s: not valid YAML: %s" % (path, e)) from e
    return parse_world(data, path)


def parse_world(data, path: str = "<memory>") -> World:
    def fail(msg):
        raise WorldError("%s: %s" % (path, msg))

    if not isinstance(data, dict):
        fail("expected a mapping with keys name, resolution, origin, grid, waypoints, doors")
    for key in ("resolution", "grid", "waypoints"):
        if key not in data:
            fail("missing key '%s'" % key)
    unknown = set(data) - {"name", "resolution", "origin", "grid", "waypoints", "doors"}
    if unknown:
        fail("unknown key(s): %s" % ", ".join(sorted(unknown)))

    resolution = data["resolution"]
    if not isinstance(resolution, (int, float)) or isinstance(resolution, bool) or resolution <= 0:
        fail("key 'resolution': expected a positive number of metres per cell, got %r" % (resolution,))
    origin = data.get("origin", [0.0, 0.0])
    if (not isinstance(origin, (list, tuple)) or len(origin) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin)):
        fail("key 'origin': expected [x, y] in metres, got %r" % (origin,))

    rows = data["grid"]
    if not isinstance(rows, list) or not rows or not all(isinstance(r, str) for r in rows):
        fail("key 'grid': expected a list of strings (rows from the top)")
    width = len(rows[0])
    height = len(rows)
    walls: Set[Cell] = set()
    door_cells: Set[Cell] = set()
    for i, row in enumerate(rows):
        if len(row) != width:
            fail("grid row %d (from the top): %d cells, expected %d like the first row"
                 % (i + 1, len(row), width))
        y = height - 1 - i
        for x, ch in enumerate(row):
            if ch == WALL:
                walls.add((x, y))
            elif ch == DOOR:
                door_cells.add((x, y))
            elif ch != FREE:
                fail("grid row %d (from the top), column %d: unknown cell '%s' "
                     "(use '#' wall, '.' free, 'D' door)" % (i + 1, x + 1, ch))

    def parse_cell(value, what) -> Cell:
        if (not isinstance(value, (list, tuple)) or len(value) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
            fail("%s: expected a cell [x, y] of integers, got %r" % (what, value))
        cell = (value[0], value[1])
        if not (0 <= cell[0] < width and 0 <= cell[1] < height):
            fail("%s: cell %s is off the %dx%d grid" % (what, list(cell), width, height))
        return cell

    waypoints: Dict[str, Cell] = {}
    wps = data["waypoints"]
    if not isinstance(wps, dict):
        fail("key 'waypoints': expected a mapping name: [x, y]")
    for name, value in wps.items():
        what = "waypoints.%s" % name
        cell = parse_cell(value, what)
        if cell in walls:
            fail("%s: cell %s is a wall" % (what, list(cell)))
        if cell in door_cells:
            fail("%s: cell %s is a door cell" % (what, list(cell)))
        waypoints[str(name)] = cell

    doors: Dict[str, Door] = {}
    raw_doors = data.get("doors") or {}
    if not isinstance(raw_doors, dict):
        fail("key 'doors': expected a mapping name: {cells, between, operated_from, initially}")
    claimed: Set[Cell] = set()
    for name, spec in raw_doors.items():
        what = "doors.%s" % name
        if not isinstance(spec, dict):
            fail("%s: expected a mapping with cells, between, operated_from, initially" % what)
        for key in ("cells", "between"):
            if key not in spec:
                fail("%s: missing key '%s'" % (what, key))
        if not isinstance(spec["cells"], list) or not spec["cells"]:
            fail("%s.cells: expected a non-empty list of cells" % what)
        cells = tuple(parse_cell(c, "%s.cells" % what) for c in spec["cells"])
        for c in cells:
            if c not in door_cells:
                fail("%s.cells: cell %s is not marked 'D' in the grid" % (what, list(c)))
        claimed.update(cells)
        between = spec["between"]
        if not isinstance(between, list) or len(between) != 2:
            fail("%s.between: expected two waypoint names" % what)
        operated = spec.get("operated_from", list(between))
        if not isinstance(operated, list):
            fail("%s.operated_from: expected a list of waypoint names" % what)
        for wp in list(between) + list(operated):
            if wp not in waypoints:
                fail("%s: unknown waypoint '%s'" % (what, wp))
        state = spec.get("initially", "closed")
        if state not in ("open", "closed"):
            fail("%s.initially: expected 'open' or 'closed', got %r" % (what, state))
        doors[str(name)] = Door(str(name), cells, (between[0], between[1]),
                                tuple(operated), state == "open")
    stray = door_cells - claimed
    if stray:
        fail("grid: door cell(s) %s belong to no door in 'doors'" % sorted(list(c) for c in stray))

    return World(name=str(data.get("name", os.path.splitext(os.path.basename(path))[0])),
                 resolution=float(resolution), origin=(float(origin[0]), float(origin[1])),
                 width=width, height=height, walls=frozenset(walls), waypoints=waypoints,
                 doors=doors, path=path)


def open_world(width: int, height: int, resolution: float = 0.5, name: str = "open",
               waypoints: Optional[Dict[str, Cell]] = None) -> World:
    """A rectangular room of width x height cells with a one-cell wall all round (built in code
    for tests and benchmarks that need more room than the seed worlds)."""
    if width < 3 or height < 3:
        raise WorldError("%s: an open world needs at least 3x3 cells, got %dx%d"
                         % (name, width, height))
    walls = frozenset((x, y) for x in range(width) for y in range(height)
                      if x in (0, width - 1) or y in (0, height - 1))
    return World(name=name, resolution=float(resolution), origin=(0.0, 0.0), width=width,
                 height=height, walls=walls, waypoints=dict(waypoints or {}))


def world_to_data(world: World) -> dict:
    """The YAML mapping of a world (parse_world(world_to_data(w)) rebuilds w)."""
    door_cells = {c for d in world.doors.values() for c in d.cells}
    rows = []
    for y in range(world.height - 1, -1, -1):
        rows.append("".join(WALL if (x, y) in world.walls else DOOR if (x, y) in door_cells
                            else FREE for x in range(world.width)))
    return {
        "name": world.name, "resolution": world.resolution, "origin": list(world.origin),
        "grid": rows,
        "waypoints": {n: list(c) for n, c in sorted(world.waypoints.items(),
                                                    key=lambda kv: _natural_key(kv[0]))},
        "doors": {d.name: {"cells": [list(c) for c in d.cells], "between": list(d.between),
                           "operated_from": list(d.operated_from),
                           "initially": "open" if d.initially_open else "closed"}
                  for d in world.doors.values()},
    }


def save_world(world: World, path: str) -> None:
    with open(path, "w") as f:
        yaml.safe_dump(world_to_data(world), f, sort_keys=False, default_flow_style=None)
