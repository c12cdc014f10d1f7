"""World files (worlds/*.yaml): the one map format read by the simulator, nav_multirobot and
the problem generator.

A world is an occupancy grid of square cells (rows listed from the top, y = 0 at the bottom, as
map_server images), named waypoints on cells, and doors that block cells while closed.
"""
from __future__ import annotations

import math
import os
import re
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, FrozenSet, Iterable, List, NoReturn, Optional, Set, Tuple, Union

import yaml

from .safe_yaml import load_yaml_file
from .textfile import TextFileError, clip_message

Cell = Tuple[int, int]

WALL, FREE, DOOR = "#", ".", "D"

# Limits on what a world file may ask for: a grid of at most MAX_CELLS cells, a cell size and an
# origin within these bounds (metres), so every position computed from them is a finite number.
MAX_CELLS = 4_194_304            # 2048 x 2048
RESOLUTION_RANGE = (1e-3, 1e3)
MAX_ORIGIN = 1e7
MAX_FILE_BYTES = 64 * 1024 * 1024
# Waypoint and door names become PDDL objects: lower-case PDDL names.
NAME_RE = re.compile(r"[a-z][a-z0-9_\-]*")
MAX_NAME_LENGTH = 100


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
    # waypoint -> the cells robots sent there may stop on (explicit `slots` of the world file;
    # a waypoint without an entry uses its cell and free neighbours, nav/slots.py)
    slots: Dict[str, Tuple[Cell, ...]] = field(default_factory=dict)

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
        """The cell holding position (x, y); WorldError for a position that is not finite."""
        if not (_finite_number(x) and _finite_number(y)):
            raise WorldError("%s: position (%r, %r) is not a pair of finite numbers" % (self.path, x, y))
        far = 2.0 ** 53    # a position this far out is off any grid; keep it an int
        return (int(max(-far, min(far, (x - self.origin[0]) // self.resolution))),
                int(max(-far, min(far, (y - self.origin[1]) // self.resolution))))

    def check_pose(self, pose: object, what: str) -> Cell:
        """The free cell of a pose [x, y] or [x, y, yaw] (metres, radians) given under key `what`;
        WorldError naming this world and the key when it is malformed, not finite, off the map
        or on a wall."""
        if not isinstance(pose, (list, tuple)) or len(pose) not in (2, 3):
            raise WorldError("%s: %s: expected [x, y] or [x, y, yaw], got %r" % (self.path, what, pose))
        for i, v in enumerate(pose):
            if not _finite_number(v):
                raise WorldError("%s: %s[%d]: expected a finite number, got %r" % (self.path, what, i, v))
        cell = self.cell_of(pose[0], pose[1])
        if not self.in_bounds(cell):
            raise WorldError("%s: %s: (%g, %g) is off the %dx%d map" % (self.path, what, pose[0], pose[1],
                                                                        self.width, self.height))
        if cell in self.walls:
            raise WorldError("%s: %s: (%g, %g) is on a wall (cell %s)" % (self.path, what, pose[0], pose[1],
                                                                          list(cell)))
        return cell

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

    def move_distances(self, start: Cell) -> Dict[Cell, int]:
        """Fewest 4-connected moves from start to every cell it reaches, every door open."""
        dist = {start: 0}
        queue = deque([start])
        while queue:
            x, y = queue.popleft()
            for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if n not in dist and self.in_bounds(n) and n not in self.walls:
                    dist[n] = dist[(x, y)] + 1
                    queue.append(n)
        return dist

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


def _finite_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _natural_key(name: str) -> List[Union[int, str]]:
    import re
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def load_world(path: str) -> World:
    """Read and check a world file; raises WorldError naming the file and the key or row."""
    try:
        data = load_yaml_file(path, MAX_FILE_BYTES, "world file")
    except TextFileError as e:    # the cause tells callers (the GUI) which problem it was
        raise WorldError(str(e)) from e
    return parse_world(data, path)


Fail = Callable[[str], NoReturn]     # raises WorldError naming the file


def parse_world(data: Any, path: str = "<memory>") -> World:
    def fail(msg: str) -> NoReturn:   # clipped: a message may repeat a value of any size
        raise WorldError(clip_message("%s: %s" % (path, msg), 2000))

    resolution, origin = _parse_header(data, fail)
    width, height, walls, door_cells = _parse_grid(data["grid"], fail)
    parse_cell = _cell_parser(width, height, fail)
    waypoints = _parse_waypoints(data["waypoints"], walls, door_cells, parse_cell, fail)
    doors = _parse_doors(data.get("doors") or {}, waypoints, door_cells, parse_cell, fail)
    slots = _parse_slots(data.get("slots") or {}, waypoints, walls | door_cells, parse_cell, fail)
    world = World(name=str(data.get("name", os.path.splitext(os.path.basename(path))[0])),
                  resolution=float(resolution), origin=(float(origin[0]), float(origin[1])),
                  width=width, height=height, walls=frozenset(walls), waypoints=waypoints,
                  doors=doors, path=path, slots=slots)
    _check_door_sides(world, fail)
    return world


CellParser = Callable[[object, str], Cell]     # (value, what it is) -> the cell, or fail


def _parse_header(data: Any, fail: Fail) -> Tuple[float, Any]:
    """The checks of the mapping's keys, name, resolution and origin: (resolution, origin)."""
    if not isinstance(data, dict):
        fail("expected a mapping with keys name, resolution, origin, grid, waypoints, doors")
    for key in ("resolution", "grid", "waypoints"):
        if key not in data:
            fail("missing key '%s'" % key)
    unknown = set(data) - {"name", "resolution", "origin", "grid", "waypoints", "doors", "slots"}
    if unknown:
        fail("unknown key(s): %s" % ", ".join(sorted(unknown)))

    resolution = data["resolution"]
    low, high = RESOLUTION_RANGE
    if not _finite_number(resolution) or not low <= resolution <= high:
        fail("key 'resolution': expected metres per cell, a number from %g to %g, got %r"
             % (low, high, resolution))
    origin = data.get("origin", [0.0, 0.0])
    if (not isinstance(origin, (list, tuple)) or len(origin) != 2
            or not all(_finite_number(v) and abs(v) <= MAX_ORIGIN for v in origin)):
        fail("key 'origin': expected [x, y] in metres, finite and within %g, got %r" % (MAX_ORIGIN, origin))
    if "name" in data and not isinstance(data["name"], str):
        fail("key 'name': expected a string, got %r" % (data["name"],))
    return resolution, origin


def _parse_grid(rows: Any, fail: Fail) -> Tuple[int, int, Set[Cell], Set[Cell]]:
    """(width, height, wall cells, door cells) of the rows, given from the top."""
    if not isinstance(rows, list) or not rows or not all(isinstance(r, str) for r in rows):
        fail("key 'grid': expected a list of strings (rows from the top)")
    width = len(rows[0])
    height = len(rows)
    if width * height > MAX_CELLS:
        fail("key 'grid': %d x %d = %d cells, more than the %d a world may have"
             % (width, height, width * height, MAX_CELLS))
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
    return width, height, walls, door_cells


def _cell_parser(width: int, height: int, fail: Fail) -> CellParser:
    def parse_cell(value: object, what: str) -> Cell:
        if (not isinstance(value, (list, tuple)) or len(value) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
            fail("%s: expected a cell [x, y] of integers, got %r" % (what, value))
        cell = (value[0], value[1])
        if not (0 <= cell[0] < width and 0 <= cell[1] < height):
            fail("%s: cell %s is off the %dx%d grid" % (what, list(cell), width, height))
        return cell

    return parse_cell


def _parse_waypoints(wps: Any, walls: Set[Cell], door_cells: Set[Cell], parse_cell: CellParser,
                     fail: Fail) -> Dict[str, Cell]:
    waypoints: Dict[str, Cell] = {}
    if not isinstance(wps, dict):
        fail("key 'waypoints': expected a mapping name: [x, y]")
    for name, value in wps.items():
        what = "waypoints.%s" % _shown(name)
        _check_name(name, what, fail)
        cell = parse_cell(value, what)
        if cell in walls:
            fail("%s: cell %s is a wall" % (what, list(cell)))
        if cell in door_cells:
            fail("%s: cell %s is a door cell" % (what, list(cell)))
        waypoints[str(name)] = cell
    return waypoints


def _parse_doors(raw_doors: Any, waypoints: Dict[str, Cell], door_cells: Set[Cell],
                 parse_cell: CellParser, fail: Fail) -> Dict[str, Door]:
    """The doors, which between them claim every door cell of the grid."""
    doors: Dict[str, Door] = {}
    if not isinstance(raw_doors, dict):
        fail("key 'doors': expected a mapping name: {cells, between, operated_from, initially}")
    claimed: Set[Cell] = set()
    for name, spec in raw_doors.items():
        door = _parse_door(name, spec, waypoints, door_cells, parse_cell, fail)
        claimed.update(door.cells)
        doors[door.name] = door
    stray = door_cells - claimed
    if stray:
        fail("grid: door cell(s) %s belong to no door in 'doors'" % sorted(list(c) for c in stray))
    return doors


def _parse_door(name: Any, spec: Any, waypoints: Dict[str, Cell], door_cells: Set[Cell],
                parse_cell: CellParser, fail: Fail) -> Door:
    what = "doors.%s" % _shown(name)
    _check_name(name, what, fail)
    if name in waypoints:
        fail("%s: a waypoint has this name too (waypoints and doors share one namespace)" % what)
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
    between = spec["between"]
    if not isinstance(between, list) or len(between) != 2 or between[0] == between[1]:
        fail("%s.between: expected two different waypoint names" % what)
    operated = spec.get("operated_from", list(between))
    if not isinstance(operated, list) or not operated:
        fail("%s.operated_from: expected a non-empty list of waypoint names" % what)
    for wp in list(between) + list(operated):
        if not isinstance(wp, str) or wp not in waypoints:
            fail("%s: unknown waypoint %r" % (what, wp))
    state = spec.get("initially", "closed")
    if state not in ("open", "closed"):
        fail("%s.initially: expected 'open' or 'closed', got %r" % (what, state))
    return Door(str(name), cells, (between[0], between[1]), tuple(operated), state == "open")


def _parse_slots(raw_slots: Any, waypoints: Dict[str, Cell], blocked: Set[Cell],
                 parse_cell: CellParser, fail: Fail) -> Dict[str, Tuple[Cell, ...]]:
    """waypoint -> its slot cells, the waypoint's own first (`blocked`: walls and door cells)."""
    slots: Dict[str, Tuple[Cell, ...]] = {}
    if not isinstance(raw_slots, dict):
        fail("key 'slots': expected a mapping waypoint: [[x, y], ...]")
    for name, cells in raw_slots.items():
        what = "slots.%s" % name
        if name not in waypoints:
            fail("%s: unknown waypoint '%s'" % (what, name))
        if not isinstance(cells, list) or not cells:
            fail("%s: expected a non-empty list of cells" % what)
        parsed = tuple(parse_cell(c, what) for c in cells)
        for c in parsed:
            if c in blocked:
                fail("%s: cell %s is a wall or a door cell" % (what, list(c)))
        if waypoints[name] not in parsed:
            parsed = (waypoints[name],) + parsed
        slots[str(name)] = parsed
    return slots


def _check_door_sides(world: World, fail: Fail) -> None:
    """Each waypoint a door names (between, operated_from) lies in a free region, all doors
    closed, that borders one of the door's cells: a door cannot join or be worked from
    waypoints that are nowhere near it."""
    if not world.doors:
        return
    region_of: Dict[str, int] = {}
    for i, group in enumerate(world.regions(open_doors=[])):
        for name in group:
            region_of[name] = i
    blocked = world.blocked(open_doors=[])
    cell_region: Dict[Cell, int] = {}
    for name, i in region_of.items():
        cell_region[world.waypoints[name]] = i
    for door in world.doors.values():
        touching = set()
        for (x, y) in door.cells:
            for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if world.in_bounds(n) and n not in blocked:
                    touching.add(_region_at(world, n, blocked, cell_region))
        for key, names in (("between", door.between), ("operated_from", door.operated_from)):
            for wp in names:
                if region_of[wp] not in touching:
                    fail("doors.%s.%s: waypoint %s is not beside the door: no free path with the doors "
                         "closed leads from it to a cell next to the door's cells %s"
                         % (door.name, key, wp, [list(c) for c in door.cells]))


def _region_at(world: World, start: Cell, blocked: Set[Cell], cell_region: Dict[Cell, int]) -> int:
    """The region index of the waypoints reachable from start (-1 when none is)."""
    seen = {start}
    queue = deque([start])
    while queue:
        c = queue.popleft()
        if c in cell_region:
            return cell_region[c]
        x, y = c
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n not in seen and world.in_bounds(n) and n not in blocked:
                seen.add(n)
                queue.append(n)
    return -1


def _shown(name: object) -> str:
    text = str(name)
    return text if len(text) <= 40 else "%s... (%d characters)" % (text[:40], len(text))


def _check_name(name: object, what: str, fail: Fail) -> None:
    if not isinstance(name, str) or len(name) > MAX_NAME_LENGTH or not NAME_RE.fullmatch(name):
        fail("%s: %r is not a usable name: it becomes a PDDL object, so a lower-case letter, then "
             "lower-case letters, digits, '_' or '-' (at most %d characters)"
             % (what, _shown(name), MAX_NAME_LENGTH))


def open_world(width: int, height: int, resolution: float = 0.5, name: str = "open",
               waypoints: Optional[Dict[str, Cell]] = None) -> World:
    """A rectangular room of width x height cells with a one-cell wall all round (built in code
    for tests and benchmarks that need more room than the worlds in worlds/)."""
    if width < 3 or height < 3:
        raise WorldError("%s: an open world needs at least 3x3 cells, got %dx%d"
                         % (name, width, height))
    walls = frozenset((x, y) for x in range(width) for y in range(height)
                      if x in (0, width - 1) or y in (0, height - 1))
    return World(name=name, resolution=float(resolution), origin=(0.0, 0.0), width=width,
                 height=height, walls=walls, waypoints=dict(waypoints or {}))


def world_to_data(world: World) -> Dict[str, Any]:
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
        **({"slots": {n: [list(c) for c in cells] for n, cells in world.slots.items()}}
           if world.slots else {}),
    }


def save_world(world: World, path: str) -> None:
    with open(path, "w") as f:
        yaml.safe_dump(world_to_data(world), f, sort_keys=False, default_flow_style=None)
