"""Robot start poses from the ~robots parameter (a list of dicts, or YAML text of one).

Accepted forms, per robot:
    {name: robot1, x: 2.25, y: 2.75, yaw: 0.0}          pose in the map frame (m, rad)
    {name: robot1, waypoint: wp1, yaw: 1.57}            centre of a waypoint's cell
    {name: robot1, cell: [4, 5], heading: north}        centre of a cell
yaw / heading: radians, or one of east, north, west, south (the grid headings); default east (0).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Dict, List, Tuple

from ..angles import HEADING_YAW
from ..safe_yaml import load_yaml
from ..textfile import TextFileError
from ..world import World
from .geometry import circle_overlaps_rect

# heading names in world files and robot lists: the yaws of angles.HEADING_YAW (0 east .. 3 south)
HEADINGS = {name: HEADING_YAW[i] for i, names in enumerate((("east", "e"), ("north", "n"),
                                                            ("west", "w"), ("south", "s")))
            for name in names}
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


class SpawnError(ValueError):
    """A robot entry is malformed; the message names the entry and the key at fault."""


@dataclass(frozen=True)
class RobotSpec:
    name: str
    x: float
    y: float
    yaw: float = 0.0


def _number(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpawnError("%s: expected a number, got %r" % (what, value))
    return float(value)


def _heading(entry: Dict[str, Any], what: str) -> float:
    keys = [k for k in ("yaw", "heading") if k in entry]
    if len(keys) > 1:
        raise SpawnError("%s: give yaw or heading, not both" % what)
    if not keys:
        return 0.0
    value = entry[keys[0]]
    if isinstance(value, str):
        if value.lower() not in HEADINGS:
            raise SpawnError("%s.%s: unknown heading %r (use radians or east/north/west/south)"
                             % (what, keys[0], value))
        return HEADINGS[value.lower()]
    return _number(value, "%s.%s" % (what, keys[0]))


def _check_clear(world: World, x: float, y: float, radius: float, what: str) -> None:
    """The robot's footprint must not overlap a wall or an initially closed door: the solver
    would fling it out on the first step."""
    blocked = world.blocked()
    cx, cy = world.cell_of(x, y)
    half = world.resolution / 2
    for cell in sorted((cx + dx, cy + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)):
        if cell not in blocked and world.in_bounds(cell):
            continue
        centre = world.cell_center(cell)
        if circle_overlaps_rect(x, y, radius, centre, (half, half)):
            door = world.door_at(cell)
            thing = "closed door %s" % door.name if door else "wall cell %s" % list(cell)
            raise SpawnError("%s: a robot of radius %g m at (%.2f, %.2f) overlaps %s"
                             % (what, radius, x, y, thing))


def _start_position(world: World, entry: Dict[str, Any], what: str) -> Tuple[float, float]:
    """(x, y) of an entry given by x and y, a waypoint or a cell."""
    forms: List[str] = [f for f in ("x", "waypoint", "cell") if f in entry]
    if "y" in entry and "x" not in entry:
        forms.append("y")
    if len(forms) != 1 or forms == ["y"]:
        raise SpawnError("%s: give exactly one of x and y, waypoint, or cell" % what)
    if forms[0] == "x":
        if "y" not in entry:
            raise SpawnError("%s: missing key 'y'" % what)
        return _number(entry["x"], what + ".x"), _number(entry["y"], what + ".y")
    if forms[0] == "waypoint":
        wp = entry["waypoint"]
        if wp not in world.waypoints:
            raise SpawnError("%s.waypoint: unknown waypoint %r in world %s"
                             % (what, wp, world.name))
        return world.waypoint_position(wp)
    cell = entry["cell"]
    if (not isinstance(cell, (list, tuple)) or len(cell) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in cell)):
        raise SpawnError("%s.cell: expected [x, y] integers, got %r" % (what, cell))
    return world.cell_center((cell[0], cell[1]))


def parse_robots(world: World, robots: Any, radius: float = 0.18) -> List[RobotSpec]:
    if isinstance(robots, str):
        try:
            robots = load_yaml(robots, "robots") if robots.strip() else []
        except TextFileError as e:
            raise SpawnError(str(e)) from e
    if robots is None:
        robots = []
    if not isinstance(robots, list):
        raise SpawnError("robots: expected a list of {name, x, y, yaw} / {name, waypoint} / "
                         "{name, cell} entries, got %s" % type(robots).__name__)
    specs: List[RobotSpec] = []
    for i, entry in enumerate(robots):
        what = "robots[%d]" % i
        if not isinstance(entry, dict):
            raise SpawnError("%s: expected a mapping, got %r" % (what, entry))
        name = entry.get("name")
        if not isinstance(name, str) or not _NAME.match(name):
            raise SpawnError("%s.name: expected a ROS name like robot1, got %r" % (what, name))
        what = "robots[%d] (%s)" % (i, name)
        unknown = set(entry) - {"name", "x", "y", "yaw", "heading", "waypoint", "cell"}
        if unknown:
            raise SpawnError("%s: unknown key(s) %s" % (what, ", ".join(sorted(unknown))))
        x, y = _start_position(world, entry, what)
        cell = world.cell_of(x, y)
        if not world.in_bounds(cell) or world.is_wall(cell):
            raise SpawnError("%s: start (%.2f, %.2f) is in cell %s, which is %s"
                             % (what, x, y, list(cell),
                                "off the grid" if not world.in_bounds(cell) else "a wall"))
        _check_clear(world, x, y, radius, what)
        if any(s.name == name for s in specs):
            raise SpawnError("%s: duplicate robot name" % what)
        for other in specs:
            if math.hypot(other.x - x, other.y - y) < 2 * radius:
                raise SpawnError("%s: start overlaps %s (centres %.2f m apart, need %.2f)"
                                 % (what, other.name, math.hypot(other.x - x, other.y - y),
                                    2 * radius))
        specs.append(RobotSpec(name, x, y, _heading(entry, what)))
    return specs
