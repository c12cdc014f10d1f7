"""Map and domain checks of a parsed scenario: robots on distinct free cells, capabilities the
domain knows, names that are distinct lower-case PDDL objects, every goal reachable on the map by
a robot able to do it. That the problem generate writes loads is checked after these, by load.py
(the generator reads a validated scenario, so it sits above this module).

Reachability follows the domain's door rule: a closed door opens only when a robot able to run
the door-opening operator can reach one of its operated_from waypoints; opened doors widen every
robot's region, so the open set grows to a fixpoint before the goals are checked.

The names of the domain's parts (the drive, the location and connectivity predicates, the door
operators and predicates, the robot key) are the scenario's vocabulary (pddl/vocabulary.py),
resolved here from the domain and the scenario's `vocabulary:` section; everything after
validation reads them from scenario.vocabulary.

The user's own objects, initial facts and goal facts (`objects`, `init`, `goals.facts`) are read
here against the domain as a problem's would be (pddl.parse_fact): known predicates and
functions, their arities, known objects of fitting types. What the tool writes from the map and
the robots (the vocabulary's location, connectivity and door facts, the distance function) is
not theirs to state: it is refused with the key that sets it.
"""
from __future__ import annotations

from typing import Callable, Dict, List, NoReturn, Set

from ..dispatch.plan import operators_for_robot
from ..pddl import Atom, Domain, PddlError, State, load_domain, parse_fact
from ..pddl.errors import clip
from ..pddl.state import AtomKey
from ..pddl.vocabulary import Vocabulary, VocabularyError, resolve
from ..world import NAME_RE, Cell
from .model import Scenario, ScenarioError, problem_objects
from .order_spec import check_items

Fail = Callable[[str], NoReturn]     # raises ScenarioError naming the scenario file


def validate(scenario: Scenario) -> None:
    fail = _failer(scenario.path)
    _check_robot_cells(scenario, fail)
    domain = _check_domain(scenario, fail)
    _check_names(scenario, domain, fail)
    _check_objects(scenario, domain, fail)
    _check_facts(scenario, domain, fail)
    if scenario.orders is not None:
        check_items(scenario.orders, domain, problem_objects(scenario), fail)
    _check_reachability(scenario, fail)


def _failer(path: str) -> Fail:
    def fail(msg: str) -> NoReturn:
        raise ScenarioError("%s: %s" % (path, msg))
    return fail


def _check_robot_cells(scenario: Scenario, fail: Fail) -> None:
    world = scenario.world
    taken: Dict[Cell, str] = {}
    for robot in scenario.robots.values():
        cell = world.cell_of(robot.x, robot.y)
        what = "robots.%s" % robot.name
        if not world.in_bounds(cell):
            fail("%s: start (%.2f, %.2f) is off the map" % (what, robot.x, robot.y))
        if cell in world.walls:
            fail("%s: start (%.2f, %.2f) is on a wall (cell %s)" % (what, robot.x, robot.y, list(cell)))
        if cell in taken:
            fail("%s: starts on cell %s, where %s already starts (one robot per cell)"
                 % (what, list(cell), taken[cell]))
        taken[cell] = robot.name
        door = world.door_at(cell)
        if door and not scenario.doors_open.get(door.name):
            fail("%s: starts in closed door %s" % (what, door.name))


def _check_domain(scenario: Scenario, fail: Fail) -> Domain:
    try:
        domain = load_domain(scenario.domain_path)
    except PddlError as e:
        fail("key 'domain': %s" % e)
    # A robot's type is any type of the domain (not only a subtype of `robot`): the drive's
    # robot parameter must admit it, which resolving the vocabulary checks.
    declared = sorted(t for t in domain.types if t != "object")
    for robot in scenario.robots.values():
        if robot.type not in domain.types:
            fail("robots.%s.type: %r is not a type of domain %s (its types: %s); declare it in "
                 "the domain's (:types ...) or give the robot one of those with `type:`"
                 % (robot.name, robot.type, domain.name, ", ".join(declared) or "none"))
    robot_types = sorted({r.type for r in scenario.robots.values()})
    try:
        vocab = resolve(domain, scenario.vocabulary_given, robot_types,
                        doors=bool(scenario.world.doors))
    except VocabularyError as e:
        fail("%s (domain %s)" % (e, scenario.domain_path))
    needed = [vocab.at, vocab.connected] + ([vocab.visited] if scenario.goals.visit else [])
    missing = [p for p in needed if p not in domain.predicates]
    if missing:
        fail("key 'domain': %s lacks predicate(s) %s that this world's problem needs (name the "
             "domain's own in `vocabulary:`)" % (scenario.domain_path, ", ".join(missing)))
    for robot in scenario.robots.values():
        admitted = operators_for_robot(domain, robot.type, vocab.robot_key)
        if not admitted:
            fail("robots.%s.type: no operator of domain %s has a robot parameter ?%s that a %s "
                 "may fill (the drive %s's is a %s)" % (robot.name, domain.name, vocab.robot_key,
                                                       robot.type, vocab.drive, vocab.robot_type))
        if not robot.capabilities_given:
            robot.capabilities = tuple(admitted)     # by default: all its type admits
        for cap in robot.capabilities:
            if cap not in domain.actions:
                fail("robots.%s.capabilities: unknown action %r (domain %s has %s)"
                     % (robot.name, cap, domain.name, ", ".join(sorted(domain.actions))))
    scenario.vocabulary = vocab
    return domain


def _check_names(scenario: Scenario, domain: Domain, fail: Fail) -> None:
    """Waypoints, robots and doors become PDDL objects of one problem: each a lower-case PDDL name
    (the knowledge base lower-cases names, so 'Robot1' would no longer match its ROS namespace),
    no two alike, none a constant of the domain."""
    taken: Dict[str, str] = {}
    groups = (("waypoints", scenario.world.waypoints), ("robots", scenario.robots),
              ("doors", scenario.world.doors))
    for key, names in groups:
        for name in sorted(names):
            what = "%s.%s" % (key, name)
            if not NAME_RE.fullmatch(name):
                fail("%s: %r is not a lower-case PDDL name (a letter, then letters, digits, '_' or '-')"
                     % (what, name))
            if name in taken:
                fail("%s: %s has this name too (waypoints, robots and doors share one namespace)"
                     % (what, taken[name]))
            if name in domain.constants:
                fail("%s: %s is a constant of domain %s" % (what, name, domain.name))
            taken[name] = what
    for name, what in _object_keys(scenario).items():
        if not NAME_RE.fullmatch(name):
            fail("%s: %r is not a lower-case PDDL name (a letter, then letters, digits, '_' or '-')"
                 % (what, name))
        if name in taken:
            fail("%s: %s clashes with %s (objects share one namespace with the waypoints, robots "
                 "and doors)" % (what, name, taken[name]))
        if name in domain.constants:
            fail("%s: %s is a constant of domain %s" % (what, name, domain.name))


def _object_keys(scenario: Scenario) -> Dict[str, str]:
    """The user's objects -> their scenario key, objects.<type>[i]."""
    index: Dict[str, int] = {}
    keys = {}
    for name, otype in scenario.objects.items():
        keys[name] = "objects.%s[%d]" % (otype, index.get(otype, 0))
        index[otype] = index.get(otype, 0) + 1
    return keys


def _check_objects(scenario: Scenario, domain: Domain, fail: Fail) -> None:
    """Each object's type is one of the domain's, and none of the types the tool makes objects
    of from the map and the robots (an extra robot would have no interfaces, an extra waypoint
    no place on the map)."""
    vocab = scenario.vocabulary
    declared = sorted(t for t in domain.types if t != "object")
    reserved = [(vocab.robot_type, "robots", "robots:"), (vocab.waypoint_type, "waypoints", "waypoints:"),
                (vocab.door_type, "doors", "the world's doors")]
    for name, what in _object_keys(scenario).items():
        otype = scenario.objects[name]
        if otype != "object" and otype not in domain.types:
            fail("%s: type %r of %s is not a type of domain %s (its types: %s)"
                 % (what, otype, name, domain.name, ", ".join(declared) or "none"))
        for rtype, kind, where in reserved:
            # an untyped domain's parts are all objects: nothing to tell them apart by
            if rtype != "object" and domain.is_subtype(otype, rtype):
                fail("%s: %s would be one of the %s (type %s is a %s); declare it under %s"
                     % (what, name, kind, otype, rtype, where))


def _generated_names(vocab: Vocabulary) -> Dict[str, str]:
    """The predicates and the function the tool writes from the map and the robots -> the key
    of the scenario that sets their facts."""
    names = {vocab.at: "robots.<name>.start", vocab.connected: "the world's map",
             vocab.door_open: "doors", vocab.door_closed: "doors",
             vocab.unlock: "the world's doors (operated_from)", vocab.lock: "the world's doors (operated_from)",
             vocab.distance: "the world's map"}
    return {n: where for n, where in names.items() if n}


def _check_facts(scenario: Scenario, domain: Domain, fail: Fail) -> None:
    """`init` and `goals.facts` read against the domain over every object of the problem; sets
    scenario.init_state and scenario.goals.fact_atoms."""
    vocab = scenario.vocabulary
    objects = problem_objects(scenario)
    generated = _generated_names(vocab)
    state = State()
    for i, text in enumerate(scenario.init):
        what = "init[%d]" % i
        try:
            fact = parse_fact(text, domain, objects, numeric=True, filename=what)
        except PddlError as e:
            fail("%s: %s (in %s)" % (what, e.message, clip(text)))
        key: AtomKey = fact.atom if isinstance(fact, Atom) else fact[0]
        if key[0] in generated:
            fail("%s: %s facts are written by the scenario tool (from %s), not given in init: %s"
                 % (what, key[0], generated[key[0]], clip(text)))
        if isinstance(fact, Atom):
            state.facts.add(fact.atom)
        else:
            if key in state.fluents:
                fail("%s: the value of %s is set twice" % (what, " ".join(key)))
            state.fluents[key] = fact[1]
    goals: List[AtomKey] = []
    for i, text in enumerate(scenario.goals.facts):
        what = "goals.facts[%d]" % i
        try:
            fact = parse_fact(text, domain, objects, numeric=False, filename=what)
        except PddlError as e:
            fail("%s: %s (in %s)" % (what, e.message, clip(text)))
        assert isinstance(fact, Atom)
        goals.append(fact.atom)
    scenario.init_state = state
    scenario.goals.fact_atoms = goals


def reachable_waypoints(scenario: Scenario) -> Dict[str, Set[str]]:
    """For each robot, the waypoints it can get to, opening every door the team can open."""
    world = scenario.world
    vocab = scenario.vocabulary
    opened = set(scenario.open_doors)
    while True:
        regions = world.regions(opened)
        reach = {}
        for robot in scenario.robots.values():
            if vocab.drive not in robot.capabilities:
                reach[robot.name] = {robot.start}
                continue
            reach[robot.name] = next(g for g in regions if robot.start in g)
        openable = {d.name for d in world.doors.values() if d.name not in opened and any(
            vocab.open_door in r.capabilities and set(d.operated_from) & reach[r.name]
            for r in scenario.robots.values())}
        if not openable:
            return reach
        opened |= openable


def _check_reachability(scenario: Scenario, fail: Fail) -> None:
    reach = reachable_waypoints(scenario)
    world = scenario.world

    def why() -> str:
        closed = [d for d in sorted(world.doors) if not scenario.doors_open[d]]
        return (" (closed doors: %s; a door opens only if a robot with %s reaches one of "
                "its operated_from waypoints)" % (", ".join(closed), scenario.vocabulary.open_door
                                                  or "a door-opening operator")) if closed else ""

    for robot, wp in scenario.goals.robots.items():
        if wp not in reach[robot]:
            start = scenario.robots[robot].start
            fail("goals.robots.%s: %s is unreachable on the map from %s's start %s%s"
                 % (robot, wp, robot, start, why()))
    for i, wp in enumerate(scenario.goals.visit):
        if not any(wp in r for r in reach.values()):
            fail("goals.visit[%d]: no robot can reach %s on the map%s" % (i, wp, why()))
    for door_name, want_open in scenario.goals.doors.items():
        if scenario.doors_open[door_name] == want_open:
            continue
        action = scenario.vocabulary.open_door if want_open else scenario.vocabulary.close_door
        door = world.doors[door_name]
        if not action or not any(action in r.capabilities and set(door.operated_from) & reach[r.name]
                   for r in scenario.robots.values()):
            fail("goals.doors.%s: no robot able to run %s can reach its switch (%s)"
                 % (door_name, action or "a door operator", ", ".join(door.operated_from)))
