"""The names a mission gives the parts of its domain: the one place that knows them.

Every generator and node that must recognise a drive, a robot's place, a connection or a door
asks a Vocabulary instead of spelling `goto_waypoint`, `robot_at`, `connected` or `v` itself, so a
user's own domain (type `bot`, robot parameter `?r`, drive `move`, predicates of their own) runs
with nothing hand-written. DEFAULT holds the doors domain's names (domains/doors/domain.pddl);
`resolve` makes the vocabulary of a given domain from the names a scenario states
(its `vocabulary:` section) and what it can read from the operators:

- drive: the operator that moves a robot: its effects delete (P ?r ?a) and add (P ?r ?b) for a
  parameter ?r of a robot type; robot_key: that parameter; at: that predicate P; from_key and
  to_key: ?a and ?b; connected: the drive's two-argument condition on (?a ?b); distance: the
  two-argument function of its duration (none: no distance facts are written);
- open_door / close_door: the operator that adds / deletes `connected`; door_key: its parameter
  the door predicates name; door_open / door_closed: the one-argument predicate it adds / requires;
  unlock / lock: its four-argument condition (door, switch waypoint, from, to);
- waypoint_type / door_type / robot_type: the types of the drive's and the door operator's
  parameters.
A name the scenario gives wins; a default name the domain has comes next; inference last. What
can be neither found nor inferred is an error naming the scenario key that would fix it.

Pure: no ROS, no files (the domain comes parsed).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Set, Tuple

from .model import Action, Domain, When

# What a scenario's `vocabulary:` section may name: operators, predicates, a function and the
# robot parameter (without '?').
SCENARIO_KEYS = ("robot_key", "drive", "at", "connected", "distance", "visited", "open_door",
                 "close_door", "door_open", "door_closed", "unlock", "lock")
OPERATOR_KEYS = ("drive", "open_door", "close_door")
PREDICATE_KEYS = ("at", "connected", "visited", "door_open", "door_closed", "unlock", "lock")


class VocabularyError(ValueError):
    """The domain does not fit the vocabulary; the message starts with the scenario key at fault
    (vocabulary.<key>) and names the fix."""


@dataclass(frozen=True)
class Vocabulary:
    robot_key: str = "v"                 # the operators' parameter naming the robot
    drive: str = "goto_waypoint"         # the operator the goto interface serves
    at: str = "robot_at"                 # (at ?robot ?waypoint)
    connected: str = "connected"         # (connected ?from ?to)
    distance: str = "distance"           # (distance ?from ?to); '' when the domain has none
    visited: str = "visited"             # (visited ?waypoint), for goals.visit
    open_door: str = "open_door"         # '' when the domain cannot open doors
    close_door: str = "close_door"       # '' when it cannot close them
    door_open: str = "open"              # (open ?door)
    door_closed: str = "close"           # (close ?door)
    unlock: str = "unlock"               # (unlock ?door ?switch ?from ?to)
    lock: str = "lock"                   # (lock ?door ?switch ?from ?to)
    from_key: str = "from"               # the drive's parameters, without '?'
    to_key: str = "to"
    door_key: str = "d"                  # the door operators' door parameter
    waypoint_type: str = "waypoint"
    door_type: str = "door"
    robot_type: str = "robot"            # the type of the drive's robot parameter
    given: Tuple[str, ...] = field(default=(), compare=False)   # keys the scenario named

    @property
    def door_operators(self) -> Tuple[str, ...]:
        return tuple(n for n in (self.open_door, self.close_door) if n)

    @property
    def default_operators(self) -> Tuple[str, ...]:
        """What a robot of the doors domain runs: the drive and the door operators."""
        return (self.drive,) + self.door_operators

    def role(self, operator: str) -> str:
        """'drive', 'door' or 'act' (any other operator)."""
        if operator == self.drive:
            return "drive"
        return "door" if operator in self.door_operators else "act"

    def as_dict(self) -> Dict[str, str]:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "given"}


DEFAULT = Vocabulary()


def _var(name: str) -> str:
    return name.lstrip("?")


def _effects(action: Action, positive: bool) -> List[Tuple[str, ...]]:
    """The atoms (variables without '?') the action adds (positive) or deletes, any time."""
    out = []
    for when in (When.AT_START, When.AT_END):
        for eff in action.effects.get(when, []):
            atom = getattr(eff, "atom", None)
            if atom is not None and getattr(eff, "positive", None) is positive:
                out.append((atom.pred,) + tuple(_var(a) for a in atom.args))
    return out


def _conditions(action: Action, positive: bool = True) -> List[Tuple[str, ...]]:
    out = []
    for cond in action.conditions.values():
        for pos, atom in cond.literals():
            if pos is positive:
                out.append((atom[0],) + tuple(_var(a) for a in atom[1:]))
    return out


def _param_types(action: Action) -> Dict[str, str]:
    return {_var(n): t for n, t in action.parameters}


def _robot_params(domain: Domain, action: Action, robot_types: Sequence[str]) -> List[str]:
    """Parameters of action that a robot of one of robot_types may fill."""
    return [_var(n) for n, t in action.parameters
            if isinstance(t, str) and any(domain.is_subtype(rt, t) for rt in robot_types)]


def _moves(domain: Domain, action: Action, robot_types: Sequence[str]) -> List[Tuple[str, str, str, str]]:
    """(robot param, predicate, from param, to param) for each (P ?r ?a) deleted and (P ?r ?b)
    added by action, ?r a robot parameter."""
    robots = set(_robot_params(domain, action, robot_types))
    adds, deletes = _effects(action, True), _effects(action, False)
    out = []
    for a in adds:
        for d in deletes:
            if (len(a) == 3 and len(d) == 3 and a[0] == d[0] and a[1] == d[1] and a[1] in robots
                    and a[2] != d[2]):
                out.append((a[1], a[0], d[2], a[2]))
    return out


def _names(items: Iterable[str]) -> str:
    return ", ".join(sorted(items)) or "none"


def _pick(key: str, candidates: Sequence[str], what: str, fix: str) -> str:
    unique = sorted(set(candidates))
    if len(unique) == 1:
        return unique[0]
    if not unique:
        raise VocabularyError("vocabulary.%s: %s; %s" % (key, what, fix))
    raise VocabularyError("vocabulary.%s: %s is ambiguous (%s); %s"
                          % (key, what, ", ".join(unique), fix))


def resolve(domain: Domain, given: Optional[Mapping[str, str]] = None,
            robot_types: Sequence[str] = ("robot",), doors: bool = True) -> Vocabulary:
    """The vocabulary of domain for robots of robot_types (each a type of the domain), with the
    names in `given` (scenario keys, see SCENARIO_KEYS); doors: whether the world has doors (the
    door names are then required). VocabularyError names the scenario key to set."""
    given = dict(given or {})
    _check_given(domain, given)
    # -- the drive, its robot parameter and the location predicate
    drive = _resolve_drive(domain, given, robot_types)
    action = domain.actions[drive]
    types = _param_types(action)
    moves = _moves(domain, action, robot_types)
    key = _resolve_robot_key(domain, given, drive, robot_types, moves)
    mine = [m for m in moves if m[0] == key]
    at = _resolve_at(domain, given, drive, key, mine)
    steps = [m for m in mine if m[1] == at]
    if not steps:
        raise VocabularyError("vocabulary.at: %s never deletes (%s ?%s ?from) and adds (%s ?%s ?to): "
                              "it is not the location predicate the drive %s changes"
                              % (drive, at, key, at, key, drive))
    from_key, to_key = steps[0][2], steps[0][3]
    waypoint_type = types.get(to_key, DEFAULT.waypoint_type)
    # -- connections and distances
    connected = _resolve_connected(domain, given, drive, from_key, to_key)
    vocab = Vocabulary(robot_key=key, drive=drive, at=at, connected=connected,
                       distance=_resolve_distance(domain, given, action),
                       visited=given.get("visited", DEFAULT.visited), from_key=from_key,
                       to_key=to_key, waypoint_type=waypoint_type, robot_type=types[key],
                       given=tuple(sorted(given)))
    return _resolve_doors(domain, vocab, given, robot_types, doors)


def _check_given(domain: Domain, given: Mapping[str, str]) -> None:
    """Every given key is a scenario key, and every name it gives is the domain's."""
    unknown = set(given) - set(SCENARIO_KEYS)
    if unknown:
        raise VocabularyError("vocabulary: unknown key(s) %s (known: %s)"
                              % (_names(unknown), ", ".join(SCENARIO_KEYS)))
    for key in OPERATOR_KEYS:
        if key in given and given[key] not in domain.actions:
            raise VocabularyError("vocabulary.%s: domain %s has no operator %r (its operators: %s)"
                                  % (key, domain.name, given[key], _names(domain.actions)))
    for key in PREDICATE_KEYS:
        if key in given and given[key] not in domain.predicates:
            raise VocabularyError("vocabulary.%s: domain %s has no predicate %r (its predicates: %s)"
                                  % (key, domain.name, given[key], _names(domain.predicates)))
    if "distance" in given and given["distance"] not in domain.functions:
        raise VocabularyError("vocabulary.distance: domain %s has no function %r (its functions: %s)"
                              % (domain.name, given["distance"], _names(domain.functions)))


def _resolve_drive(domain: Domain, given: Mapping[str, str], robot_types: Sequence[str]) -> str:
    if "drive" in given:
        return given["drive"]
    if DEFAULT.drive in domain.actions:
        return DEFAULT.drive
    return _pick("drive", [n for n, a in domain.actions.items() if _moves(domain, a, robot_types)],
                 "no operator of domain %s moves a robot of type %s (deletes (P ?r ?from), "
                 "adds (P ?r ?to))" % (domain.name, "/".join(robot_types)),
                 "name it: vocabulary: {drive: OPERATOR}")


def _resolve_robot_key(domain: Domain, given: Mapping[str, str], drive: str,
                       robot_types: Sequence[str], moves: Sequence[Tuple[str, str, str, str]]) -> str:
    """The drive's robot parameter (without '?')."""
    action = domain.actions[drive]
    types = _param_types(action)
    robots = _robot_params(domain, action, robot_types)
    if "robot_key" in given:
        key = _var(given["robot_key"])
        if key not in types:
            raise VocabularyError("vocabulary.robot_key: the drive %s has no parameter ?%s (its "
                                  "parameters: %s)" % (drive, key, _names("?" + p for p in types)))
        if key not in robots:
            raise VocabularyError("vocabulary.robot_key: ?%s of %s is a %s, which no robot of the "
                                  "scenario (%s) is" % (key, drive, types[key], "/".join(robot_types)))
        return key
    if DEFAULT.robot_key in robots:
        return DEFAULT.robot_key
    moved = [m[0] for m in moves]
    return _pick("robot_key", moved or robots,
                 "the robot parameter of %s (a parameter of a robot type: %s)"
                 % (drive, "/".join(robot_types)), "name it: vocabulary: {robot_key: r}")


def _resolve_at(domain: Domain, given: Mapping[str, str], drive: str, key: str,
                mine: Sequence[Tuple[str, str, str, str]]) -> str:
    """The location predicate the drive changes for its robot ?key (`mine`: those moves)."""
    if "at" in given:
        return given["at"]
    if DEFAULT.at in domain.predicates and any(m[1] == DEFAULT.at for m in mine):
        return DEFAULT.at
    return _pick("at", [m[1] for m in mine],
                 "%s does not move ?%s (delete (P ?%s ?from), add (P ?%s ?to))"
                 % (drive, key, key, key), "name the location predicate: vocabulary: {at: P}")


def _resolve_connected(domain: Domain, given: Mapping[str, str], drive: str, from_key: str,
                       to_key: str) -> str:
    if "connected" in given:
        connected = given["connected"]
    elif DEFAULT.connected in domain.predicates:
        connected = DEFAULT.connected
    else:
        connected = _pick("connected", [c[0] for c in _conditions(domain.actions[drive])
                                        if c[1:] == (from_key, to_key)],
                          "%s has no condition (P ?%s ?%s)" % (drive, from_key, to_key),
                          "name the connectivity predicate: vocabulary: {connected: P}")
    if len(domain.predicates[connected]) != 2:
        raise VocabularyError("vocabulary.connected: %s takes %d arguments, the connectivity "
                              "predicate two (from, to)" % (connected, len(domain.predicates[connected])))
    return connected


def _resolve_distance(domain: Domain, given: Mapping[str, str], action: Action) -> str:
    """The distance function: given, the default, else the one two-argument function of the
    drive's duration ('' when there is none or several)."""
    if "distance" in given:
        return given["distance"]
    if DEFAULT.distance in domain.functions:
        return DEFAULT.distance
    used: Set[str] = set()
    for _, expr in action.duration_constraints:
        used |= {f[0] for f in expr.fluents() if len(f) == 3}
    two = sorted(n for n in used if len(domain.functions.get(n, [])) == 2)
    return two[0] if len(two) == 1 else ""


def _door_operator(domain: Domain, key: str, given: Mapping[str, str], connected: str,
                   positive: bool, doors: bool) -> str:
    if key in given:
        return given[key]
    default = str(getattr(DEFAULT, key))
    if default in domain.actions:
        return default
    found = [n for n, a in domain.actions.items()
             if any(e[0] == connected for e in _effects(a, positive))]
    if len(set(found)) == 1 or doors:
        return _pick(key, found, "no operator of domain %s %s %s" % (
            domain.name, "adds" if positive else "deletes", connected),
            "name it: vocabulary: {%s: OPERATOR}" % key)
    return ""


def _resolve_doors(domain: Domain, vocab: Vocabulary, given: Mapping[str, str],
                   robot_types: Sequence[str], doors: bool) -> Vocabulary:
    opener = _door_operator(domain, "open_door", given, vocab.connected, True, doors)
    closer = _door_operator(domain, "close_door", given, vocab.connected, False, doors)
    names: Dict[str, str] = {}
    door_key, door_type = DEFAULT.door_key, DEFAULT.door_type
    if opener:
        act = domain.actions[opener]
        adds1 = [e for e in _effects(act, True) if len(e) == 2]
        cond1 = [c for c in _conditions(act) if len(c) == 2]
        cond4 = [c for c in _conditions(act) if len(c) == 5]
        names["door_open"] = _door_name(domain, "door_open", given, [e[0] for e in adds1],
                                        "%s adds no one-argument predicate (P ?door)" % opener)
        opened = [e for e in adds1 if e[0] == names["door_open"]]
        door_key = opened[0][1] if opened else door_key
        names["door_closed"] = _door_name(domain, "door_closed", given,
                                          [c[0] for c in cond1 if c[1] == door_key
                                           and c[0] != names["door_open"]],
                                          "%s requires no (P ?%s) besides %s" % (opener, door_key,
                                                                                 names["door_open"]))
        names["unlock"] = _door_name(domain, "unlock", given,
                                     [c[0] for c in cond4 if c[1] == door_key],
                                     "%s requires no (P ?%s ?switch ?from ?to)" % (opener, door_key))
        door_type = _param_types(act).get(door_key, door_type)
    if closer:
        act = domain.actions[closer]
        cond4 = [c for c in _conditions(act) if len(c) == 5]
        names["lock"] = _door_name(domain, "lock", given,
                                   [c[0] for c in cond4 if c[1] == door_key],
                                   "%s requires no (P ?%s ?switch ?from ?to)" % (closer, door_key))
    out = replace(vocab, open_door=opener, close_door=closer, door_key=door_key,
                  door_type=door_type,
                  door_open=names.get("door_open", vocab.door_open),
                  door_closed=names.get("door_closed", vocab.door_closed),
                  unlock=names.get("unlock", vocab.unlock), lock=names.get("lock", vocab.lock))
    if doors:
        for key in ("door_open", "door_closed", "unlock", "lock"):
            name = getattr(out, key)
            want = 1 if key in ("door_open", "door_closed") else 4
            if name not in domain.predicates:
                raise VocabularyError("vocabulary.%s: domain %s has no predicate %r, which this "
                                      "world's doors need; name it: vocabulary: {%s: P}"
                                      % (key, domain.name, name, key))
            if len(domain.predicates[name]) != want:
                raise VocabularyError("vocabulary.%s: %s takes %d arguments; the world's door facts "
                                      "give it %d (%s)" % (key, name, len(domain.predicates[name]), want,
                                                           "door" if want == 1 else "door switch from to"))
    return out


def _door_name(domain: Domain, key: str, given: Mapping[str, str], found: Sequence[str],
               what: str) -> str:
    if key in given:
        return given[key]
    default = str(getattr(DEFAULT, key))
    if default in domain.predicates:
        return default
    unique = sorted(set(found))
    return unique[0] if len(unique) == 1 else default


def robot_key_problems(domain: Domain, robot_key: str) -> Tuple[List[str], List[str]]:
    """What is wrong with robot_key for domain: (errors, warnings). An error when no operator has
    a parameter ?robot_key; a warning for each operator that has none while it has a parameter of
    a type that ?robot_key has elsewhere (a misspelt robot parameter: its actions would belong to
    no robot)."""
    key = _var(robot_key)
    robot_types = {t for a in domain.actions.values() for n, t in a.parameters if _var(n) == key}
    if not robot_types:
        params = sorted({"?%s - %s" % (_var(n), t) for a in domain.actions.values()
                         for n, t in a.parameters})
        return (["no operator of domain %s has a parameter ?%s (the robot key); its parameters: %s"
                 % (domain.name, key, ", ".join(params) or "none")], [])
    warnings = []
    for name, action in domain.actions.items():
        if any(_var(n) == key for n, _ in action.parameters):
            continue
        look = [_var(n) for n, t in action.parameters
                if isinstance(t, str) and any(domain.is_subtype(t, rt) or domain.is_subtype(rt, t)
                                              for rt in robot_types)]
        if look:
            warnings.append("operator %s has no parameter ?%s but ?%s is of a robot type (%s): "
                            "misspelt? its actions belong to no robot"
                            % (name, key, ", ?".join(look), "/".join(sorted(robot_types))))
    return [], warnings
