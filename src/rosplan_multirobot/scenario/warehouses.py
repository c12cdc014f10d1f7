"""Generated warehouses: seeded random worlds the project has not been tuned on (issue 26), for
bench/fleet.py and the generated-warehouse rostests.

A warehouse is a hall of rack blocks (one-cell rack columns with one-cell aisles between them,
blocks stacked with one-cell cross aisles between, some aisles capped into dead ends, the top
block's aisles ending at the wall), a staging area along one side where robots start, and rooms
behind a wall, reached only through a one-cell corridor with a door in it. Waypoints lie on rack
faces (an aisle cell beside a rack), in the staging area, in the rooms and at both mouths of the
door corridor (the door's `between` and `operated_from` waypoints, each with explicit slots
beside the mouth so robots sent there need not all stand in the corridor's way).

Everything is a pure function of (seed, robots): `random.Random` seeded with a string, no
global state, no rospy. The world comes out of world.parse_world, so every check of a world file
applies to it; `warehouse_scenario` gives the matching scenario mapping (the format of
scenarios/*.yaml) in which at least `crossing` robots must pass the door corridor, some each way.

    python -m rosplan_multirobot.scenario.warehouses --seed 3 --robots 16 --out DIR
        writes DIR/world.yaml and DIR/scenario.yaml (validated by the scenario tool's own checks)
"""
from __future__ import annotations

import argparse
import math
import os
import random
import sys
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Set, Tuple

import yaml

from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from ..world import World, _natural_key, parse_world, save_world, world_to_data

Cell = Tuple[int, int]

DOMAIN = "domains/doors/domain.pddl"
DOOR = "door"                       # the door's name (a PDDL object)
DOOR_HALL, DOOR_ROOM = "door_hall", "door_room"    # the corridor's mouths
MIN_ROBOTS, MAX_ROBOTS = 2, 64
RESOLUTION = 0.5


class WarehouseError(ValueError):
    """A warehouse cannot be generated for these arguments (the message says why)."""


@dataclass(frozen=True)
class Warehouse:
    """A generated world and what the scenario needs to know about its parts."""
    world: World
    seed: int
    robots: int
    rack_faces: Tuple[str, ...]      # waypoints beside racks (the hall's goals)
    staging: Tuple[str, ...]         # hall waypoints robots start on
    rooms: Tuple[Tuple[str, ...], ...]   # per room, its waypoints
    corridor: Tuple[Cell, ...]       # the one-cell corridor's cells, hall end first
    door_cell: Cell


def default_crossing(robots: int) -> int:
    """Robots of a generated scenario that must pass the door corridor: five at least (the
    issue's failing case), a third of a larger fleet."""
    return min(robots, max(5, robots // 3))


def generate_warehouse(seed: int, robots: int = 16) -> Warehouse:
    """The warehouse of `seed` sized for `robots` robots (about 18 x 14 cells for 16, 26 x 20 for
    32). Deterministic: the same arguments give the same world."""
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise WarehouseError("seed: expected an integer, got %r" % (seed,))
    if isinstance(robots, bool) or not isinstance(robots, int) or not MIN_ROBOTS <= robots <= MAX_ROBOTS:
        raise WarehouseError("robots: expected an integer from %d to %d, got %r"
                             % (MIN_ROBOTS, MAX_ROBOTS, robots))
    rng = random.Random("warehouse:%d:%d" % (seed, robots))
    scale = math.sqrt(max(1.0, robots / 16.0))
    width = int(round(18 * scale)) + rng.randint(0, 2)
    height = int(round(14 * scale)) + rng.randint(0, 1)
    # A layout too small for the fleet (few rack faces drawn) grows until it fits.
    for _ in range(8):
        house = _layout(rng, seed, robots, width, height)
        if house is not None:
            return house
        width += 2
    raise WarehouseError("no warehouse for %d robots fits %d x %d cells" % (robots, width, height))


@dataclass
class _Draft:
    """A layout being drawn, the rooms at the bottom: grid[y][x], y = 0 at the bottom."""
    width: int
    height: int
    big: bool                                   # a fleet of more than 20 robots
    grid: List[List[str]]
    room_h: int = 3
    corridor_len: int = 2
    hall_y0: int = 0                            # the hall's bottom aisle row
    top: int = 0                                # the hall's top row
    stage_x: List[int] = field(default_factory=list)     # the staging strip's columns
    stage_east: bool = False
    rack_x0: int = 0                            # the rack area's columns
    rack_x1: int = 0
    cx: int = 0                                 # the door corridor's column
    corridor: List[Cell] = field(default_factory=list)   # its cells, hall end first
    door_cell: Cell = (0, 0)
    walls_x: List[int] = field(default_factory=list)     # the rooms' interior walls

    def free(self, x: int, y: int) -> None:
        self.grid[y][x] = "."


@dataclass
class _Waypoints:
    cells: Dict[str, Cell]
    slots: Dict[str, List[Cell]]
    racks: List[str]
    staging: List[str]
    rooms: List[Tuple[str, ...]]


def _layout(rng: random.Random, seed: int, robots: int, width: int,
            height: int) -> Optional[Warehouse]:
    """One draw of the layout, built with the rooms at the bottom and then mirrored at random;
    None when it has too few waypoints for `robots` robots and their goals. Each step draws
    from `rng` in turn, so the steps' order is the layout's."""
    draft = _Draft(width, height, robots > 20, [["#"] * width for _ in range(height)])
    _draw_hall(rng, draft)
    faces = _draw_racks(rng, draft, _rack_blocks(rng, draft.hall_y0, draft.top))
    room_bounds = _draw_rooms(rng, draft)
    wps = _place_waypoints(rng, draft, faces, room_bounds)
    # Starts and goals are distinct waypoints: each side needs a waypoint for every robot
    # starting there and for every robot ending there.
    going_in, going_out, room_stay, hall_n = _counts(robots, default_crossing(robots))
    if (sum(len(n) for n in wps.rooms) < going_out + going_in + 2 * room_stay
            or len(wps.racks) + len(wps.staging) < 2 * hall_n - going_in + going_out):
        return None
    return _mirrored(rng, draft, wps, seed, robots)


def _draw_hall(rng: random.Random, d: _Draft) -> None:
    """The rows of the rooms and the corridor, and the hall above them with its staging strip."""
    d.room_h = rng.choice((3, 4)) if d.big else 3
    d.corridor_len = rng.choice((2, 3))
    d.hall_y0 = 1 + d.room_h + d.corridor_len
    d.top = d.height - 2
    # Staging area: a strip along one side of the hall, the rest holds the rack blocks.
    stage_w = 4 if d.big else 3
    d.stage_east = rng.random() < 0.5
    if d.stage_east:
        d.stage_x = list(range(d.width - 1 - stage_w, d.width - 1))
        d.rack_x0, d.rack_x1 = 1, d.width - 2 - stage_w
    else:
        d.stage_x = list(range(1, 1 + stage_w))
        d.rack_x0, d.rack_x1 = 1 + stage_w, d.width - 2
    for y in range(d.hall_y0, d.top + 1):
        for x in range(1, d.width - 1):
            d.free(x, y)


def _rack_blocks(rng: random.Random, hall_y0: int, top: int) -> List[Tuple[int, int]]:
    """Rack blocks: rows above the bottom aisle, each block 2..4 rows of racks then a cross
    aisle; a block that reaches the top wall leaves its aisles open at the bottom only (dead
    ends). (first row, last row) of each."""
    blocks: List[Tuple[int, int]] = []
    y = hall_y0 + 1
    while y <= top:
        left = top - y + 1
        if left < 2:
            break
        length = rng.choice([n for n in (2, 3, 4) if n <= left])
        blocks.append((y, y + length - 1))
        y += length + 1                                   # the cross aisle above it
    return blocks


def _draw_racks(rng: random.Random, d: _Draft, blocks: List[Tuple[int, int]]) -> List[Cell]:
    """The racks of every block into the grid; the rack faces drawn (aisle cells beside them)."""
    # A wide rack area gets a vertical cross aisle between two halves.
    split: Optional[int] = None
    if d.rack_x1 - d.rack_x0 >= 13 and rng.random() < 0.7:
        split = rng.randint(d.rack_x0 + 5, d.rack_x1 - 5)
    phase = rng.randint(0, 1)
    racks: Set[Cell] = set()
    rack_columns = [x for x in range(d.rack_x0 + phase, d.rack_x1 + 1, 2) if x != split]
    faces: List[Cell] = []
    for b0, b1 in blocks:
        _draw_block(rng, d, b0, b1, rack_columns, split, racks, faces)
    for (x, yy) in racks:
        d.grid[yy][x] = "#"
    return faces


def _draw_block(rng: random.Random, d: _Draft, b0: int, b1: int, rack_columns: List[int],
                split: Optional[int], racks: Set[Cell], faces: List[Cell]) -> None:
    """One block's racks (to `racks`) and faces (to `faces`)."""
    columns = [x for x in rack_columns if rng.random() > 0.12]     # a missing rack: a wider gap
    for x in columns:
        for yy in range(b0, b1 + 1):
            racks.add((x, yy))
    reaches_top = b1 == d.top
    # Dead ends: some aisles between two racks get a rack cap at their top end.
    for x in range(d.rack_x0, d.rack_x1 + 1):
        if (x - 1 in columns and x + 1 in columns and not reaches_top and b1 - b0 >= 2
                and rng.random() < 0.3):
            racks.add((x, b1))
    for x in range(d.rack_x0, d.rack_x1 + 1):
        if x in columns or x == split:
            continue
        aisle = [(x, yy) for yy in range(b0, b1 + 1) if (x, yy) not in racks
                 and ((x - 1, yy) in racks or (x + 1, yy) in racks)]
        # one face per aisle, two in an aisle of three cells or more (not side by side)
        picks = rng.sample(aisle, 2) if len(aisle) >= 3 else aisle[:1]
        if len(picks) == 2 and abs(picks[0][1] - picks[1][1]) == 1:
            picks = picks[:1]
        faces.extend(picks)


def _draw_rooms(rng: random.Random, d: _Draft) -> List[Tuple[int, int]]:
    """The wall band with the one-cell corridor and its door, then the rooms behind it; the
    rooms' (west wall, east wall) columns."""
    grid = d.grid
    d.cx = cx = (rng.randint(d.rack_x0 + 1, d.rack_x1 - 1) if rng.random() < 0.7
                 else rng.choice(d.stage_x))
    d.corridor = [(cx, d.hall_y0 - 1 - i) for i in range(d.corridor_len)]     # hall end first
    d.door_cell = (d.corridor[len(d.corridor) // 2] if d.corridor_len == 3
                   else d.corridor[rng.randint(0, 1)])
    for (x, yy) in d.corridor:
        grid[yy][x] = "D" if (x, yy) == d.door_cell else "."
    for yy in range(1, d.room_h + 1):
        for x in range(1, d.width - 1):
            d.free(x, yy)
    rooms_n = rng.randint(3, 4) if d.big else rng.randint(2, 3)
    walls_x: List[int] = []
    candidates = [x for x in range(3, d.width - 3) if abs(x - cx) > 1]
    for _ in range(rooms_n - 1):
        options = [x for x in candidates if all(abs(x - w) >= 4 for w in walls_x)]
        if not options:
            break
        walls_x.append(rng.choice(options))
    walls_x.sort()
    for wx in walls_x:
        gap = rng.randint(1, d.room_h)
        for yy in range(1, d.room_h + 1):
            if yy != gap:
                grid[yy][wx] = "#"
    d.walls_x = walls_x
    return list(zip([0] + walls_x, walls_x + [d.width - 1], strict=True))


def _place_waypoints(rng: random.Random, d: _Draft, faces: List[Cell],
                     room_bounds: List[Tuple[int, int]]) -> _Waypoints:
    """The corridor's mouths (with their slots), the rack faces, the staging cells and the
    rooms' waypoints."""
    grid, cx, hall_y0 = d.grid, d.cx, d.hall_y0
    mouth_hall, mouth_room = (cx, hall_y0), (cx, d.corridor[-1][1] - 1)
    waypoints: Dict[str, Cell] = {DOOR_HALL: mouth_hall, DOOR_ROOM: mouth_room}
    slots = {DOOR_HALL: [mouth_hall] + [(x, hall_y0) for x in (cx - 1, cx + 1)
                                        if grid[hall_y0][x] == "."],
             DOOR_ROOM: [mouth_room] + [(x, mouth_room[1]) for x in (cx - 1, cx + 1)
                                        if grid[mouth_room[1]][x] == "."]}
    reserved = {c for cs in slots.values() for c in cs} | set(d.corridor)
    rack_names: List[str] = []
    for i, cell in enumerate(sorted(set(faces), key=lambda c: (c[1], c[0]))):
        if cell in reserved:
            continue
        name = "rack%d" % (i + 1)
        waypoints[name] = cell
        rack_names.append(name)
    stage_names: List[str] = []
    # Staging cells: the strip's columns alternate staging and lane from the wall in, so every
    # robot standing there has a lane beside it; none on the bottom aisle row (the thoroughfare).
    from_wall = sorted(d.stage_x, reverse=d.stage_east)
    for yy in range(d.top, hall_y0, -1):
        for x in from_wall[::2]:
            if (x, yy) not in reserved:
                name = "stage%d" % (len(stage_names) + 1)
                waypoints[name] = (x, yy)
                stage_names.append(name)
    room_names = [_room_waypoints(rng, d, r, x0, x1, reserved, waypoints)
                  for r, (x0, x1) in enumerate(room_bounds)]
    return _Waypoints(waypoints, slots, rack_names, stage_names, room_names)


def _room_waypoints(rng: random.Random, d: _Draft, r: int, x0: int, x1: int, reserved: Set[Cell],
                    waypoints: Dict[str, Cell]) -> Tuple[str, ...]:
    """Room r's waypoints (added to `waypoints`): half the free cells of the room, none in or
    beside an interior wall's opening."""
    cells = [(x, yy) for x in range(x0 + 1, x1) for yy in range(1, d.room_h + 1)
             if d.grid[yy][x] == "." and (x, yy) not in reserved
             and not _beside_opening(d.grid, (x, yy), d.walls_x)]
    rng.shuffle(cells)
    cells = sorted(cells[:max(2, len(cells) // 2)], key=lambda c: (c[0], -c[1]))
    names = []
    for k, cell in enumerate(cells):
        name = "room%d_%d" % (r + 1, k + 1)
        waypoints[name] = cell
        names.append(name)
    return tuple(names)


def _mirrored(rng: random.Random, d: _Draft, wps: _Waypoints, seed: int, robots: int) -> Warehouse:
    """The draft mirrored at random (east-west, north-south), as a checked world."""
    width, height = d.width, d.height
    flip_x, flip_y = rng.random() < 0.5, rng.random() < 0.5

    def place(c: Cell) -> Cell:
        return (width - 1 - c[0] if flip_x else c[0], height - 1 - c[1] if flip_y else c[1])

    rows = []
    for yy in range(height - 1, -1, -1):
        src = height - 1 - yy if flip_y else yy
        row = d.grid[src]
        rows.append("".join(reversed(row)) if flip_x else "".join(row))
    data: Dict[str, Any] = {
        "name": "warehouse_s%d_r%d" % (seed, robots), "resolution": RESOLUTION,
        "origin": [0.0, 0.0], "grid": rows,
        "waypoints": {n: list(place(c)) for n, c in wps.cells.items()},
        "slots": {n: [list(place(c)) for c in cs] for n, cs in wps.slots.items()},
        "doors": {DOOR: {"cells": [list(place(d.door_cell))], "between": [DOOR_HALL, DOOR_ROOM],
                         "operated_from": [DOOR_HALL, DOOR_ROOM], "initially": "closed"}},
    }
    world = parse_world(data, "<generated %s>" % data["name"])
    return Warehouse(world, seed, robots, tuple(wps.racks), tuple(wps.staging),
                     tuple(wps.rooms), tuple(place(c) for c in d.corridor), place(d.door_cell))


def _counts(robots: int, crossing: int) -> Tuple[int, int, int, int]:
    """(going in, going out, staying in the rooms, starting in the hall) of a scenario:
    half the crossing robots (rounded up) go in, a few robots start and stay in the rooms."""
    going_in = (crossing + 1) // 2
    going_out = crossing - going_in
    room_stay = max(1, robots // 8)
    return going_in, going_out, room_stay, robots - going_out - room_stay


def _beside_opening(grid: List[List[str]], cell: Cell, walls_x: Sequence[int]) -> bool:
    """Whether cell is an interior wall's opening or next to one (kept clear for passing)."""
    x, y = cell
    return any(abs(x - wx) <= 1 and grid[y][wx] == "." for wx in walls_x)


def free_cells(world: World, open_doors: bool = True) -> Set[Cell]:
    blocked = world.blocked(list(world.doors) if open_doors else [])
    return {(x, y) for x in range(world.width) for y in range(world.height)
            if (x, y) not in blocked}


def connected(world: World) -> bool:
    """Whether every free cell reaches every other, the doors open (4-connected)."""
    cells = free_cells(world)
    if not cells:
        return False
    start = min(cells)
    seen = {start}
    queue = deque([start])
    while queue:
        x, y = queue.popleft()
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n in cells and n not in seen:
                seen.add(n)
                queue.append(n)
    return seen == cells


def warehouse_scenario(house: Warehouse, world_file: str = "world.yaml",
                       crossing: Optional[int] = None, door_robots: Optional[int] = None) -> Dict[str, Any]:
    """The scenario mapping for a generated warehouse: house.robots robots, each with a goal;
    `crossing` of them (default_crossing) must pass the door corridor, half of them (rounded
    up) from the hall into the rooms, the others out of the rooms; a few robots in the hall
    (`door_robots`, default 2, 3 beyond 20 robots) may open and close the door, which starts
    closed. Starts and goals are distinct waypoints, drawn with the warehouse's seed."""
    n = house.robots
    crossing = default_crossing(n) if crossing is None else crossing
    if not 2 <= crossing <= n:
        raise WarehouseError("crossing: expected 2 to %d robots, got %r" % (n, crossing))
    door_robots = (3 if n > 20 else 2) if door_robots is None else door_robots
    going_in, going_out, room_stay, hall_n = _counts(n, crossing)
    if door_robots < 1 or door_robots > n - going_out - room_stay:
        raise WarehouseError("door_robots: expected 1 to %d, got %r"
                             % (n - going_out - room_stay, door_robots))
    rng = random.Random("scenario:%d:%d:%d" % (house.seed, n, crossing))
    room_wps = [w for names in house.rooms for w in names]
    rng.shuffle(room_wps)
    room_starts = room_wps[:going_out + room_stay]
    room_goals = room_wps[going_out + room_stay:]
    starts_pool = list(house.staging) + list(house.rack_faces)   # staging first
    hall_starts = starts_pool[:hall_n]
    hall_goals = [w for w in house.rack_faces + house.staging if w not in hall_starts]
    rng.shuffle(hall_goals)
    if len(room_goals) < going_in + room_stay or len(hall_goals) < hall_n - going_in + going_out:
        raise WarehouseError("warehouse %s has too few waypoints for %d robots with %d crossing"
                             % (house.world.name, n, crossing))
    robots: Dict[str, Dict[str, Any]] = {}
    goals: Dict[str, str] = {}
    names = ["robot%d" % (i + 1) for i in range(n)]
    hall_robots, room_robots = names[:hall_n], names[hall_n:]
    # The door robots are the first hall robots; the first of them is one of those going in.
    in_robots = hall_robots[:going_in]
    for robot, start in zip(hall_robots, hall_starts, strict=True):
        spec: Dict[str, Any] = {"start": start}
        if hall_robots.index(robot) >= door_robots:
            spec["capabilities"] = [DEFAULT_VOCABULARY.drive]   # the doors domain's drive only
        robots[robot] = spec
        goals[robot] = room_goals.pop() if robot in in_robots else hall_goals.pop()
    for k, (robot, start) in enumerate(zip(room_robots, room_starts, strict=True)):
        robots[robot] = {"start": start, "capabilities": [DEFAULT_VOCABULARY.drive]}
        goals[robot] = hall_goals.pop() if k < going_out else room_goals.pop()
    return {
        "name": house.world.name,
        "world": world_file,
        "domain": DOMAIN,
        "robots": robots,
        "goals": {"robots": goals},
    }


def crossing_robots(house: Warehouse, scenario: Dict[str, Any]) -> Dict[str, str]:
    """Robot -> 'in' or 'out' for the robots of `scenario` whose goal is on the other side of
    the door (start and goal in different regions with the door closed)."""
    world = house.world
    region = {}
    for i, group in enumerate(world.regions(open_doors=[])):
        for name in group:
            region[name] = i
    rooms = region[DOOR_ROOM]
    out: Dict[str, str] = {}
    for robot, goal in scenario["goals"]["robots"].items():
        start = scenario["robots"][robot]["start"]
        if region[start] != region[goal]:
            out[robot] = "in" if region[goal] == rooms else "out"
    return out


def write_warehouse(seed: int, robots: int, out_dir: str, crossing: Optional[int] = None) -> Dict[str, str]:
    """Generate the warehouse and its scenario, check the scenario with the scenario tool's own
    validation, write DIR/world.yaml and DIR/scenario.yaml; the two paths."""
    from .load import scenario_from_dict
    house = generate_warehouse(seed, robots)
    scenario = warehouse_scenario(house, crossing=crossing)
    os.makedirs(out_dir, exist_ok=True)
    world_path = os.path.join(out_dir, "world.yaml")
    scenario_path = os.path.join(out_dir, "scenario.yaml")
    save_world(house.world, world_path)
    scenario_from_dict(scenario, scenario_path, out_dir)     # raises ScenarioError if invalid
    text = ("# Generated by python -m rosplan_multirobot.scenario.warehouses --seed %d --robots %d"
            "\n# (issue 26): %s\n" % (seed, robots, ", ".join(
                "%s %s" % (r, d) for r, d in sorted(crossing_robots(house, scenario).items(),
                                                 key=lambda kv: _natural_key(kv[0])))))
    with open(scenario_path, "w") as f:
        f.write(text)
        yaml.safe_dump(scenario, f, sort_keys=False, default_flow_style=None)
    return {"world": world_path, "scenario": scenario_path}


def ascii_map(house: Warehouse, scenario: Optional[Dict[str, Any]] = None) -> str:
    """The grid as text, top row first: '#' wall or rack, 'D' the door, 'o' a waypoint, 'R' a
    robot's start when a scenario is given."""
    world = house.world
    rows = world_to_data(world)["grid"]
    marks: Dict[Cell, str] = {c: "o" for c in world.waypoints.values()}
    if scenario is not None:
        for spec in scenario["robots"].values():
            marks[world.waypoints[spec["start"]]] = "R"
    lines = []
    for i, row in enumerate(rows):
        y = world.height - 1 - i
        lines.append("".join(marks.get((x, y), ch) for x, ch in enumerate(row)))
    return "\n".join(lines)


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rosplan_multirobot.scenario.warehouses",
                                 description="Write a generated warehouse world and its scenario.")
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--robots", type=int, default=16)
    ap.add_argument("--crossing", type=int, default=None,
                    help="robots that must pass the door corridor (default: max(5, robots/3))")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--show", action="store_true", help="print the map")
    args = ap.parse_args(argv)
    from .model import ScenarioError
    try:
        paths = write_warehouse(args.seed, args.robots, args.out, args.crossing)
    except (WarehouseError, ScenarioError) as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    for kind, path in paths.items():
        print("%-9s %s" % (kind, path))
    if args.show:
        house = generate_warehouse(args.seed, args.robots)
        print(ascii_map(house, warehouse_scenario(house, crossing=args.crossing)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
