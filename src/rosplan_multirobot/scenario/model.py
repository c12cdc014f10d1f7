"""Scenario files (scenarios/*.yaml): which world, which robots start where, extra waypoints,
initial door states and goals -- everything the generators need to write a mission.

    name: sim1
    world: worlds/doors.yaml              # relative to the scenario file, then the package root
    domain: domains/doors/domain.pddl
    robots:
      robot1: {start: wp1}                # a waypoint of the world or of `waypoints`
      robot2: {pose: [0.75, 1.25, 0.0]}   # or a pose (x, y metres, yaw radians) / {cell: [x, y]}
    waypoints:                            # extra waypoints: a cell, or a position in metres
      wp11: {cell: [3, 3]}
      wp12: {position: [6.25, 4.25]}
    doors: {a: open}                      # initial states overriding the world's `initially`
    goals:
      robots: {robot2: wp10}              # robot end points
      doors: {b: closed}                  # door end states
      visit: [wp9]                        # waypoints some robot must have visited
      facts: ["(at box1 ward)"]           # atoms of the domain's own that must hold
    objects: {item: [box1, box2]}         # objects of the user's own: type: [names]
    init: ["(at box1 lab)", "(= (load robot1) 0)"]   # their initial facts and function values
    vocabulary: {robot_key: r, drive: move, at: at_bot}   # the domain's own names (optional;
                                          # pddl/vocabulary.py infers what is not given)
    orders: {rate_per_hour: 240, duration: 300, pickups: [..], drops: [..], item: {..}}
                                          # goal orders arriving while the fleet works
                                          # instead of one goal (order_spec.py)

Parsing checks the structure and names (every message names the file and the key at fault);
map and domain checks (walls, shared cells, reachability) live in validation.py; load.py reads a
file and runs all of them (load_scenario, scenario_from_dict). `init` and `goals.facts` are
PDDL literals in strings; here only their shape is checked, validation.py reads them against the
domain (predicates, arities, objects and their types).
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, NoReturn, Optional, Tuple

from ..pddl.state import AtomKey, State
from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from ..pddl.vocabulary import SCENARIO_KEYS as VOCABULARY_KEYS
from ..pddl.vocabulary import Vocabulary
from ..textfile import clip_message, shown_path
from ..world import Cell, World, WorldError, _natural_key, load_world
from .launch_args import LAUNCH_ARGS, LaunchArgError, Value, check_launch_args
from .order_spec import OrderSpec, parse_orders

PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))

# The doors domain's operators; a robot without `capabilities` runs every operator its type
# admits (validation.py sets them once the domain is read): these for the doors domain.
DEFAULT_CAPABILITIES = DEFAULT_VOCABULARY.default_operators
HEADINGS = {"east": 0.0, "north": math.pi / 2, "west": math.pi, "south": -math.pi / 2}
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
TOP_KEYS = ("name", "world", "domain", "robots", "waypoints", "doors", "objects", "init", "goals",
            "launch", "vocabulary", "orders")
GOAL_KEYS = ("robots", "doors", "visit", "facts")
LAUNCH_KEYS = tuple(LAUNCH_ARGS)
MAX_SCENARIO_BYTES = 4 * 1024 * 1024
MESSAGE_LIMIT = 2000
# Names become file, ROS and PDDL names (OUT/<name>/, /robot1/cmd_vel): the world's bound.
MAX_NAME_LENGTH = 100

Fail = Callable[[str], NoReturn]     # raises ScenarioError naming the file


class ScenarioError(ValueError):
    """A scenario is invalid; the message names the file and the key at fault. It is clipped to
    MESSAGE_LIMIT characters: it may repeat a value (a name, a path) of any size."""

    def __init__(self, message: str) -> None:
        super().__init__(clip_message(message, MESSAGE_LIMIT))


@dataclass
class Robot:
    name: str
    start: str                      # the waypoint it starts on (robot_at in the problem)
    x: float                        # its initial pose in the map frame
    y: float
    yaw: float
    capabilities: Tuple[str, ...] = DEFAULT_CAPABILITIES
    type: str = DEFAULT_VOCABULARY.robot_type
    placed_by_pose: bool = False    # given as pose/cell rather than a start waypoint
    capabilities_given: bool = False   # the scenario listed them (else: all its type admits)


@dataclass
class Goals:
    robots: Dict[str, str] = field(default_factory=dict)    # robot -> end waypoint
    doors: Dict[str, bool] = field(default_factory=dict)    # door -> open at the end?
    visit: List[str] = field(default_factory=list)
    facts: List[str] = field(default_factory=list)           # PDDL atoms as the file gives them
    # facts read against the domain (validation.py): what the problem's goal holds
    fact_atoms: List[AtomKey] = field(default_factory=list)


@dataclass
class Scenario:
    name: str
    world: World                    # the world file's map with the extra waypoints added
    world_path: str
    domain_path: str
    robots: Dict[str, Robot]
    extra_waypoints: Dict[str, Cell]
    doors_open: Dict[str, bool]     # every door of the world -> open initially?
    goals: Goals
    launch: Dict[str, Value] = field(default_factory=dict)
    path: str = "<memory>"
    vocabulary_given: Dict[str, str] = field(default_factory=dict)   # the `vocabulary:` section
    # the domain's names, resolved by validation.py from the domain and vocabulary_given
    vocabulary: Vocabulary = DEFAULT_VOCABULARY
    objects: Dict[str, str] = field(default_factory=dict)   # the user's objects: name -> type
    init: List[str] = field(default_factory=list)           # PDDL literals as the file gives them
    # init read against the domain (validation.py): facts and function values the problem adds
    init_state: State = field(default_factory=State)
    orders: Optional[OrderSpec] = None      # an order stream instead of one goal (order_spec.py)

    @property
    def open_doors(self) -> List[str]:
        return sorted(d for d, is_open in self.doors_open.items() if is_open)

    def waypoint_names(self) -> List[str]:
        return sorted(self.world.waypoints, key=_natural_key)


def problem_objects(scenario: Scenario) -> Dict[str, str]:
    """Every object of the problem -> its type: the world's waypoints, the robots, the doors and
    the user's objects (validation.py checks that no two of them share a name)."""
    vocab = scenario.vocabulary
    objects = {wp: vocab.waypoint_type for wp in scenario.world.waypoints}
    objects.update({r.name: r.type for r in scenario.robots.values()})
    objects.update({d: vocab.door_type for d in scenario.world.doors})
    objects.update(scenario.objects)
    return objects


def _name_ok(name: object) -> bool:
    """Whether name can be a scenario, robot, waypoint or type name: _NAME in full (not before
    a trailing newline, as '$' would allow), at most MAX_NAME_LENGTH characters."""
    return isinstance(name, str) and len(name) <= MAX_NAME_LENGTH and _NAME.fullmatch(name) is not None


def resolve_path(value: str, base_dir: str) -> str:
    """A relative path is looked up next to the scenario file first, then in the package root,
    so scenarios in scenarios/ can say `worlds/doors.yaml`."""
    if os.path.isabs(value):
        return value
    for root in (base_dir, PACKAGE_ROOT):
        candidate = os.path.normpath(os.path.join(root, value))
        if os.path.exists(candidate):
            return candidate
    return os.path.normpath(os.path.join(base_dir, value))


def parse_scenario(data: Any, path: str, base_dir: str) -> Scenario:
    def fail(msg: str) -> NoReturn:   # (ScenarioError clips the message)
        raise ScenarioError("%s: %s" % (shown_path(path), msg))

    name = _parse_top(data, path, fail)
    world_path, base_world, domain_path = _parse_files(data, base_dir, fail)
    world = World(name=base_world.name, resolution=base_world.resolution,
                  origin=base_world.origin, width=base_world.width, height=base_world.height,
                  walls=base_world.walls, waypoints=dict(base_world.waypoints),
                  doors=dict(base_world.doors), path=base_world.path,
                  slots=dict(base_world.slots))
    extra = _parse_extra_waypoints(data.get("waypoints") or {}, world, fail)
    world.waypoints.update(extra)
    doors_open = _parse_doors_open(data.get("doors") or {}, world, fail)
    robots = _parse_robots(data["robots"], world, fail)
    objects = _parse_objects(data.get("objects") or {}, fail)
    init = _literal_texts(data.get("init") or [], "init", fail)
    goals = _parse_goals(data.get("goals") or {}, world, robots, fail,
                         may_be_empty=data.get("orders") is not None)
    launch = _parse_launch(data.get("launch") or {}, fail)
    vocabulary = _parse_vocabulary(data.get("vocabulary") or {}, fail)
    orders = parse_orders(data.get("orders"), world, fail)
    return Scenario(name=name, world=world, world_path=world_path, domain_path=domain_path,
                    robots=robots, extra_waypoints=extra, doors_open=doors_open, goals=goals,
                    launch=launch, path=path, vocabulary_given=vocabulary,
                    objects=objects, init=init, orders=orders)


def _parse_top(data: Any, path: str, fail: Fail) -> str:
    """The top-level keys' checks; the scenario's name."""
    if not isinstance(data, dict):
        fail("expected a mapping with keys %s" % ", ".join(TOP_KEYS))
    unknown = set(data) - set(TOP_KEYS)
    if unknown:
        fail("unknown key(s): %s (known: %s)" % (", ".join(sorted(map(str, unknown))),
                                                 ", ".join(TOP_KEYS)))
    for key in ("world", "robots"):
        if key not in data:
            fail("missing key '%s'" % key)
    name = data.get("name", os.path.splitext(os.path.basename(path))[0])
    if not _name_ok(name):
        fail("key 'name': expected a PDDL-safe name like sim1, got %r" % (name,))
    return str(name)


def _parse_files(data: Dict[str, Any], base_dir: str, fail: Fail) -> Tuple[str, World, str]:
    """(world path, the world file's world, domain path)."""
    if not isinstance(data["world"], str):
        fail("key 'world': expected the path of a world file, got %r" % (data["world"],))
    world_path = resolve_path(data["world"], base_dir)
    try:
        base_world = load_world(world_path)
    except WorldError as e:
        fail("key 'world': %s" % e)
    domain = data.get("domain", "domains/doors/domain.pddl")
    if not isinstance(domain, str):
        fail("key 'domain': expected the path of a PDDL domain file, got %r" % (domain,))
    domain_path = resolve_path(domain, base_dir)
    if not os.path.isfile(domain_path):
        fail("key 'domain': no such file %s" % domain_path)
    return world_path, base_world, domain_path


def _parse_doors_open(raw_doors: Any, world: World, fail: Fail) -> Dict[str, bool]:
    """door -> initially open, the world's states with the scenario's `doors:` over them."""
    doors_open = {d.name: d.initially_open for d in world.doors.values()}
    if not isinstance(raw_doors, dict):
        fail("key 'doors': expected a mapping door: open|closed")
    for door, state in raw_doors.items():
        if door not in world.doors:
            fail("doors.%s: unknown door (world %s has %s)"
                 % (door, world.name, ", ".join(sorted(world.doors)) or "no doors"))
        doors_open[door] = _door_state(state, "doors.%s" % door, fail)
    return doors_open


def _parse_launch(launch: Any, fail: Fail) -> Dict[str, Value]:
    if not isinstance(launch, dict):
        fail("key 'launch': expected a mapping of launch arguments (%s)" % ", ".join(LAUNCH_KEYS))
    try:
        checked = check_launch_args(launch)
    except LaunchArgError as e:
        fail(str(e))
    return dict(checked)


def _parse_objects(raw: Any, fail: Fail) -> Dict[str, str]:
    """The `objects:` section's structure, type: [names] -> {name: type}; the types, and the
    names against the map's and the domain's, are checked in validation.py."""
    if not isinstance(raw, dict):
        fail("key 'objects': expected a mapping type: [names], e.g. {item: [box1, box2]}")
    objects: Dict[str, str] = {}
    for otype, names in raw.items():
        what = "objects.%s" % otype
        if not _name_ok(otype):
            fail("%s: expected a PDDL type name, got %r" % (what, otype))
        if not isinstance(names, list) or not names:
            fail("%s: expected a non-empty list of object names, got %r" % (what, names))
        for i, name in enumerate(names):
            if not _name_ok(name):
                fail("%s[%d]: expected a PDDL object name like box1, got %r" % (what, i, name))
            if name in objects:
                fail("%s[%d]: %s is declared twice (also a %s)" % (what, i, name, objects[name]))
            objects[name] = otype
    return objects


def _literal_texts(raw: Any, key: str, fail: Fail) -> List[str]:
    """A list of PDDL literals in strings ('(at box1 lab)'); their content is read against
    the domain in validation.py."""
    if not isinstance(raw, list):
        fail("key '%s': expected a list of PDDL literals in strings, e.g. [\"(at box1 lab)\"]" % key)
    for i, text in enumerate(raw):
        if not isinstance(text, str) or not text.strip().startswith("("):
            fail("%s[%d]: expected a PDDL literal in a string, e.g. \"(at box1 lab)\", got %r"
                 % (key, i, text))
    return [t.strip() for t in raw]


def _parse_vocabulary(raw: Any, fail: Fail) -> Dict[str, str]:
    """The `vocabulary:` section's structure: known keys, PDDL names (checked against the
    domain in validation.py)."""
    if not isinstance(raw, dict):
        fail("key 'vocabulary': expected a mapping (keys: %s)" % ", ".join(VOCABULARY_KEYS))
    out: Dict[str, str] = {}
    for key, value in raw.items():
        if key not in VOCABULARY_KEYS:
            fail("vocabulary: unknown key %r (known: %s)" % (key, ", ".join(VOCABULARY_KEYS)))
        if key == "robot_key" and isinstance(value, str):
            value = value.lstrip("?")
        if not isinstance(value, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", value):
            fail("vocabulary.%s: expected a PDDL name, got %r" % (key, value))
        out[key] = value.lower()
    return out


def _number(value: Any, what: str, fail: Fail) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        fail("%s: expected a number, got %r" % (what, value))
    return float(value)


def _cell(value: Any, what: str, fail: Fail) -> Cell:
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        fail("%s: expected a cell [x, y] of integers, got %r" % (what, value))
    return (value[0], value[1])


def _position(value: Any, what: str, fail: Fail) -> Tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        fail("%s: expected a position [x, y] in metres, got %r" % (what, value))
    return _number(value[0], what + "[0]", fail), _number(value[1], what + "[1]", fail)


def _check_cell(world: World, cell: Cell, what: str, fail: Fail) -> None:
    if not world.in_bounds(cell):
        fail("%s: cell %s is off the %dx%d grid" % (what, list(cell), world.width, world.height))
    if cell in world.walls:
        fail("%s: cell %s is a wall" % (what, list(cell)))
    door = world.door_at(cell)
    if door:
        fail("%s: cell %s is a cell of door %s" % (what, list(cell), door.name))


def _parse_extra_waypoints(raw: Any, world: World, fail: Fail) -> Dict[str, Cell]:
    if not isinstance(raw, dict):
        fail("key 'waypoints': expected a mapping name: {cell: [x, y]} or {position: [x, y]}")
    extra: Dict[str, Cell] = {}
    for name, spec in raw.items():
        what = "waypoints.%s" % name
        if not _name_ok(name):
            fail("%s: expected a PDDL-safe waypoint name like wp11" % what)
        if name in world.waypoints:
            fail("%s: the world already has a waypoint %s" % (what, name))
        if isinstance(spec, list):
            spec = {"cell": spec}
        if not isinstance(spec, dict) or len(spec) != 1 or not set(spec) <= {"cell", "position"}:
            fail("%s: expected {cell: [x, y]} or {position: [x, y]}, got %r" % (what, spec))
        if "cell" in spec:
            cell = _cell(spec["cell"], what + ".cell", fail)
        else:
            cell = world.cell_of(*_position(spec["position"], what + ".position", fail))
        _check_cell(world, cell, what, fail)
        other = world.waypoint_at(cell) or next((n for n, c in extra.items() if c == cell), None)
        if other:
            fail("%s: cell %s already holds waypoint %s" % (what, list(cell), other))
        extra[name] = cell
    return extra


def _heading(value: Any, what: str, fail: Fail) -> float:
    if isinstance(value, str):
        if value.lower() not in HEADINGS:
            fail("%s: unknown heading %r (radians, or east/north/west/south)" % (what, value))
        return HEADINGS[value.lower()]
    return _number(value, what, fail)


def _parse_robots(raw: Any, world: World, fail: Fail) -> Dict[str, Robot]:
    if not isinstance(raw, dict) or not raw:
        fail("key 'robots': expected a non-empty mapping name: {start: WAYPOINT} or {pose: [x, y, yaw]}")
    robots: Dict[str, Robot] = {}
    for name, spec in raw.items():
        what = "robots.%s" % name
        if not _name_ok(name):
            fail("%s: expected a ROS/PDDL-safe robot name like robot1" % what)
        if name in world.waypoints or name in world.doors:
            fail("%s: name clashes with a waypoint or door of the world" % what)
        if not isinstance(spec, dict):
            fail("%s: expected a mapping with start, pose or cell" % what)
        unknown = set(spec) - {"start", "pose", "cell", "yaw", "capabilities", "type"}
        if unknown:
            fail("%s: unknown key(s) %s (known: start, pose, cell, yaw, capabilities, type)"
                 % (what, ", ".join(sorted(unknown))))
        forms = [k for k in ("start", "pose", "cell") if k in spec]
        if len(forms) != 1:
            fail("%s: give exactly one of start (a waypoint), pose [x, y, yaw] or cell [x, y]" % what)
        yaw = _heading(spec["yaw"], what + ".yaw", fail) if "yaw" in spec else 0.0
        start, x, y, yaw = _robot_place(name, spec, yaw, world, fail)
        caps = spec.get("capabilities", list(DEFAULT_CAPABILITIES))   # replaced once the domain is read
        if not isinstance(caps, list) or not all(isinstance(c, str) for c in caps):
            fail("%s.capabilities: expected a list of action names, got %r" % (what, caps))
        rtype = spec.get("type", DEFAULT_VOCABULARY.robot_type)
        if not _name_ok(rtype):
            fail("%s.type: expected a PDDL type name, got %r" % (what, rtype))
        robots[name] = Robot(name, start, x, y, yaw, tuple(caps), rtype, "start" not in spec,
                             "capabilities" in spec)
    return robots


def _robot_place(name: str, spec: Dict[str, Any], yaw: float, world: World,
                 fail: Fail) -> Tuple[str, float, float, float]:
    """(start waypoint, x, y, yaw) of a robot given by start, pose or cell; a robot placed off
    the named waypoints gets a start waypoint of its own (added to the world)."""
    what = "robots.%s" % name
    if "start" in spec:
        start = spec["start"]
        if not isinstance(start, str) or start not in world.waypoints:
            fail("%s.start: unknown waypoint %r (known: %s)"
                 % (what, start, ", ".join(sorted(world.waypoints, key=_natural_key))))
        x, y = world.cell_center(world.waypoints[start])
        return start, x, y, yaw
    if "pose" in spec:
        pose = spec["pose"]
        if not isinstance(pose, (list, tuple)) or len(pose) not in (2, 3):
            fail("%s.pose: expected [x, y] or [x, y, yaw] in metres and radians, got %r"
                 % (what, pose))
        x, y = _position(pose[:2], what + ".pose", fail)
        if len(pose) == 3:
            yaw = _heading(pose[2], what + ".pose[2]", fail)
        cell = world.cell_of(x, y)
        # Robots start on cell centres: the path planner and the executors' odometry
        # assume the start pose is the centre of the start cell.
        if world.in_bounds(cell):
            x, y = world.cell_center(cell)
    else:
        cell = _cell(spec["cell"], what + ".cell", fail)
        x, y = world.cell_center(cell)
    _check_cell(world, cell, what, fail)
    # A robot placed off the named waypoints still needs one for robot_at.
    start = world.waypoint_at(cell) or "%s_start" % name
    world.waypoints.setdefault(start, cell)
    return start, x, y, yaw


def _door_state(value: object, what: str, fail: Callable[[str], NoReturn]) -> bool:
    if value in ("open", "closed"):
        return value == "open"
    fail("%s: expected 'open' or 'closed', got %r" % (what, value))


def _parse_goals(raw: Any, world: World, robots: Dict[str, Robot], fail: Fail,
                 may_be_empty: bool = False) -> Goals:
    if not isinstance(raw, dict):
        fail("key 'goals': expected a mapping with %s" % ", ".join(GOAL_KEYS))
    unknown = set(raw) - set(GOAL_KEYS)
    if unknown:
        fail("goals: unknown key(s) %s (known: %s)" % (", ".join(sorted(map(str, unknown))),
                                                      ", ".join(GOAL_KEYS)))
    goals = Goals()
    ends = raw.get("robots") or {}
    if not isinstance(ends, dict):
        fail("goals.robots: expected a mapping robot: waypoint")
    for robot, wp in ends.items():
        if robot not in robots:
            fail("goals.robots.%s: unknown robot (known: %s)" % (robot, ", ".join(robots)))
        if not isinstance(wp, str) or wp not in world.waypoints:
            fail("goals.robots.%s: unknown waypoint %r (known: %s)"
                 % (robot, wp, ", ".join(sorted(world.waypoints, key=_natural_key))))
        goals.robots[robot] = wp
    doors = raw.get("doors") or {}
    if not isinstance(doors, dict):
        fail("goals.doors: expected a mapping door: open|closed")
    for door, state in doors.items():
        if door not in world.doors:
            fail("goals.doors.%s: unknown door (world %s has %s)"
                 % (door, world.name, ", ".join(sorted(world.doors)) or "no doors"))
        goals.doors[door] = _door_state(state, "goals.doors.%s" % door, fail)
    visit = raw.get("visit") or []
    if not isinstance(visit, list):
        fail("goals.visit: expected a list of waypoints")
    for i, wp in enumerate(visit):
        if not isinstance(wp, str) or wp not in world.waypoints:
            fail("goals.visit[%d]: unknown waypoint %r" % (i, wp))
        goals.visit.append(wp)
    goals.facts = _literal_texts(raw.get("facts") or [], "goals.facts", fail)
    if not (goals.robots or goals.doors or goals.visit or goals.facts or may_be_empty):
        fail("goals: empty (and no orders); give at least one robot end point, door state, waypoint to visit or fact")
    return goals


def scenario_to_dict(scenario: Scenario) -> Dict[str, object]:
    """The scenario as YAML-ready data (what the GUI saves), paths relative to the package root
    when they are inside it."""
    def rel(p: str) -> str:
        r = os.path.relpath(p, PACKAGE_ROOT)
        return p if r.startswith("..") else r
    robots = {r.name: _robot_to_dict(r) for r in scenario.robots.values()}
    data: Dict[str, object] = {"name": scenario.name, "world": rel(scenario.world_path),
            "domain": rel(scenario.domain_path), "robots": robots}
    if scenario.extra_waypoints:
        data["waypoints"] = {n: {"cell": list(c)} for n, c in scenario.extra_waypoints.items()}
    initial = {d.name: d.initially_open for d in scenario.world.doors.values()}
    changed = {d: ("open" if o else "closed") for d, o in scenario.doors_open.items()
               if initial.get(d) != o}
    if changed:
        data["doors"] = changed
    if scenario.objects:
        by_type: Dict[str, List[str]] = {}
        for name, otype in scenario.objects.items():
            by_type.setdefault(otype, []).append(name)
        data["objects"] = by_type
    if scenario.init:
        data["init"] = list(scenario.init)
    data["goals"] = _goals_to_dict(scenario.goals)
    if scenario.launch:
        data["launch"] = dict(scenario.launch)
    if scenario.vocabulary_given:
        data["vocabulary"] = dict(scenario.vocabulary_given)
    if scenario.orders is not None:
        data["orders"] = scenario.orders.as_dict()
    return data


def _robot_to_dict(r: Robot) -> Dict[str, object]:
    entry: Dict[str, object] = ({"pose": [round(r.x, 3), round(r.y, 3), round(r.yaw, 4)]} if r.placed_by_pose
                                else {"start": r.start})
    if r.yaw and "start" in entry:
        entry["yaw"] = round(r.yaw, 4)
    if r.capabilities_given:
        entry["capabilities"] = list(r.capabilities)
    if r.type != DEFAULT_VOCABULARY.robot_type:
        entry["type"] = r.type
    return entry


def _goals_to_dict(g: Goals) -> Dict[str, object]:
    goals: Dict[str, object] = {}
    if g.robots:
        goals["robots"] = dict(g.robots)
    if g.doors:
        goals["doors"] = {d: ("open" if o else "closed") for d, o in g.doors.items()}
    if g.visit:
        goals["visit"] = list(g.visit)
    if g.facts:
        goals["facts"] = list(g.facts)
    return goals
