"""Generate warehouse task-planning problems for 8, 16 and 32 robots (turtlebot_doors domain).

Run from the repository root: .venv/bin/python domains/warehouse/generate.py [--out DIR]
(default build/warehouse/warehouse_{8,16,32}.pddl; make bench-planning writes and plans them).

A warehouse floor built in code: racks of shelving (walls) in rows with aisles between them, a
dock per robot along the south wall where the robots start, and two pick stations per robot at
the rack faces along the aisles. Every waypoint lies in one free region, so `connected` holds for
every ordered pair (as the scenario tool writes it) with the Euclidean distance in metres. The
goal: every station visited, by whichever robot; the planner allocates the stations, so the
problem grows with the fleet as a real mission does. The metric is the makespan
(total-time): without one LPG-td minimises the number of actions and leaves the makespan to
chance. Written with the PDDL core's writer and parsed back against domains/doors/domain.pddl.
With ``doors`` (make bench-planning's door rows), closed dock doors at some docks each lead to a
loading bay to visit: the door must be opened from its dock first.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from typing import Dict, List, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "src"))
from rosplan_multirobot.pddl import State, load_domain, parse_problem, write_problem  # noqa: E402
from rosplan_multirobot.world import World  # noqa: E402

DOMAIN = os.path.join(ROOT, "domains", "doors", "domain.pddl")
FLEETS = (8, 16, 32)
STATIONS_PER_ROBOT = 2
RACK_LENGTH = 6          # cells along x
RACK_GAP = 2             # aisle cells between racks along x
BAY_DISTANCE = 2.0       # metres from a dock through its door to the loading bay


def warehouse_world(robots: int, stations_per_robot: int = STATIONS_PER_ROBOT) -> World:
    """Racks two cells deep in rows, 2-cell aisles, docks on row 1, stations facing the racks."""
    stations = robots * stations_per_robot
    racks_per_row = max(2, math.ceil(math.sqrt(stations / 4)))
    rows = math.ceil(stations / (4 * racks_per_row))       # a rack has a station at each corner
    width = 2 + racks_per_row * (RACK_LENGTH + RACK_GAP) + RACK_GAP
    width = max(width, robots + 4)
    height = 4 + rows * 4 + 2
    walls = {(x, y) for x in range(width) for y in range(height)
             if x in (0, width - 1) or y in (0, height - 1)}
    waypoints: Dict[str, Tuple[int, int]] = {}
    for r in range(robots):
        waypoints["dock%d" % (r + 1)] = (2 + r * (width - 4) // max(1, robots - 1), 1)
    count = 0
    for row in range(rows):
        y0 = 4 + row * 4                      # rack cells y0, y0+1; aisles y0-1 and y0+2
        for k in range(racks_per_row):
            x0 = RACK_GAP + 1 + k * (RACK_LENGTH + RACK_GAP)
            walls.update((x, y) for x in range(x0, x0 + RACK_LENGTH) for y in (y0, y0 + 1))
            for cell in ((x0, y0 - 1), (x0 + RACK_LENGTH - 1, y0 - 1), (x0, y0 + 2),
                         (x0 + RACK_LENGTH - 1, y0 + 2)):
                if count < stations:
                    count += 1
                    waypoints["station%d" % count] = cell
    return World(name="warehouse%d" % robots, resolution=0.5, origin=(0.0, 0.0), width=width,
                 height=height, walls=frozenset(walls), waypoints=waypoints)


def dock_doors(robots: int, doors: int) -> List[Tuple[str, str, str]]:
    """(door, dock, bay) for each of ``doors`` dock doors, spread along the docks: a closed door
    at the dock leads out to a loading bay, which no connection reaches until it is opened."""
    docks = sorted({1 + (k * robots) // max(1, doors) for k in range(doors)})
    return [("dockdoor%d" % (k + 1), "dock%d" % dock, "bay%d" % (k + 1))
            for k, dock in enumerate(docks)]


def warehouse_problem(robots: int, stations_per_robot: int = STATIONS_PER_ROBOT,
                      doors: int = 0) -> str:
    """The problem text; ``doors`` dock doors (dock_doors) add a bay to visit behind each."""
    world = warehouse_world(robots, stations_per_robot)
    domain = load_domain(DOMAIN)
    facts = {("robot_at", "robot%d" % (r + 1), "dock%d" % (r + 1)) for r in range(robots)}
    fluents = {}
    for a, b in world.connections():
        facts.add(("connected", a, b))
        (xa, ya), (xb, yb) = world.waypoint_position(a), world.waypoint_position(b)
        fluents[("distance", a, b)] = round(math.hypot(xa - xb, ya - yb), 3)
    objects = {wp: "waypoint" for wp in world.waypoints}
    objects.update({"robot%d" % (r + 1): "robot" for r in range(robots)})
    goals: List[tuple] = [("visited", wp) for wp in sorted(world.waypoints)
                          if wp.startswith("station")]
    bays = dock_doors(robots, doors)
    for door, dock, bay in bays:
        objects.update({door: "door", bay: "waypoint"})
        # the door is opened and closed from its dock, and joins the dock to the bay
        facts.update({("close", door), ("unlock", door, dock, dock, bay),
                      ("lock", door, dock, dock, bay)})
        fluents[("distance", dock, bay)] = fluents[("distance", bay, dock)] = BAY_DISTANCE
        goals.append(("visited", bay))
    text = write_problem(domain, world.name, objects, State(facts, fluents), goals,
                         metric=("minimize", "(total-time)"))
    header = ("; A warehouse: %d robots at their docks, %d stations to visit (any robot)%s.\n"
              "; Generated by domains/warehouse/generate.py; domain domains/doors/domain.pddl.\n"
              % (robots, len(goals) - len(bays),
                 ", %d loading bays behind dock doors" % len(bays) if bays else ""))
    parse_problem(text, domain)          # what the knowledge base will load
    return header + text


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "warehouse"))
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    for robots in FLEETS:
        path = os.path.join(args.out, "warehouse_%d.pddl" % robots)
        with open(path, "w") as f:
            f.write(warehouse_problem(robots))
        print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
