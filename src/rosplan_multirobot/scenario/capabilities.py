"""Capabilities are a planning fact (issue 27, item 4): the planner cannot give an action to a robot
that has no interface for it.

A scenario's robot lists the operators it has interfaces for (`capabilities`; the generated
launch starts exactly those nodes). Nothing in a user's domain says so: any robot the operator's
robot parameter (`?v`, the robot key) admits by type may be planned for it, and an action given
to a robot without its interface is refused by every interface until the dispatcher times it out,
replan after replan (a goto-only robot14 planned to open the dock door of the 16-robot warehouse).

The mechanism, generic for any domain:
- an operator is *restricted* when some robot of the scenario that its robot parameter admits by
  type does not list it in its capabilities; when no operator is restricted the user's domain is
  used as it is, and nothing of this module shows in the generated files;
- otherwise a copy of the domain is generated (OUT/domain.pddl; the user's file is never edited)
  in which each restricted operator gets one static predicate of the robot, named
  `can_<operator>` (a `_` is appended while that name is taken by a predicate or function), and
  one more condition, `(at start (can_<operator> ?v))` (a precondition for a non-durative
  operator), its other conditions unchanged;
- the problem's initial state says `(can_<operator> robot)` for each robot listing it.
No effect names these predicates, so a planner cannot make them true: an action of a restricted
operator is planned only for a robot with its interface. The knowledge base, the planner, the
parser and the dispatcher all load the copy (the launch's domain argument names it); the facts
stay in the knowledge base, so every replanning problem carries them.

Refusing such scenarios at `validate` instead was not chosen: most are fine (the planner has a
robot that can do it) and the only fix would be to edit the domain, which is what this does.
Per-robot PDDL types were not chosen either: robots with different sets of capabilities would need
a type per combination, and the domain's own type hierarchy would have to be rewritten around
them.

The copy is written from the parsed s-expressions (comments are not kept) and parsed back before
it is used, so a generated domain always loads.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, FrozenSet, Iterable, List, Optional, Sequence, Tuple

from ..dispatch.plan import DEFAULT_ROBOT_KEY
from ..pddl import Domain, load_domain, parse_domain
from ..pddl.sexpr import Node, SList, Sym, read_sexpr
from ..pddl.state import AtomKey
from ..textfile import read_text
from .model import Robot

PREFIX = "can_"
# A list whose one-line text is longer than this is written over several lines.
LINE_WIDTH = 96


@dataclass(frozen=True)
class Restriction:
    """A restricted operator: its robot parameter (name without '?', PDDL type), the predicate
    that says a robot may run it, and the robots of the scenario it admits that may not."""
    operator: str
    parameter: str
    parameter_type: str
    predicate: str
    lacking: Tuple[str, ...]


@dataclass(frozen=True)
class Capabilities:
    """What a scenario's capabilities add to its domain and problem."""
    domain: Domain                          # the domain problems are written and checked against
    restrictions: Dict[str, Restriction] = field(default_factory=dict)   # operator -> restriction
    facts: FrozenSet[AtomKey] = frozenset()  # (can_<operator>, robot) for the initial state
    domain_text: str = ""                   # the generated domain; '' when the user's is used

    @property
    def generated(self) -> bool:
        return bool(self.domain_text)


def robot_parameter(domain: Domain, operator: str,
                    robot_key: str = DEFAULT_ROBOT_KEY) -> Optional[Tuple[str, str]]:
    """(name, type) of the operator's parameter named robot_key, None when it has none (its
    actions belong to no robot and no robot's capabilities can restrict them)."""
    for name, ptype in domain.actions[operator].parameters:
        if name.lstrip("?") == robot_key and isinstance(ptype, str):
            return name.lstrip("?"), ptype
    return None


def predicate_name(domain: Domain, operator: str) -> str:
    """can_<operator>, with '_' appended while a predicate or function of the domain has it."""
    name = PREFIX + operator
    while name in domain.predicates or name in domain.functions:
        name += "_"
    return name


def restrictions(domain: Domain, robots: Iterable[Robot],
                 robot_key: str = DEFAULT_ROBOT_KEY) -> Dict[str, Restriction]:
    """The restricted operators, in the domain's order: those some robot its robot parameter
    admits by type does not list in its capabilities."""
    robots = list(robots)
    out: Dict[str, Restriction] = {}
    for operator in domain.actions:
        param = robot_parameter(domain, operator, robot_key)
        if param is None:
            continue
        admitted = [r for r in robots if domain.is_subtype(r.type, param[1])]
        lacking = tuple(r.name for r in admitted if operator not in r.capabilities)
        if lacking:
            out[operator] = Restriction(operator, param[0], param[1],
                                        predicate_name(domain, operator), lacking)
    return out


def capability_facts(domain: Domain, robots: Iterable[Robot],
                     restricted: Dict[str, Restriction]) -> FrozenSet[AtomKey]:
    """(can_<operator>, robot) for every robot that lists a restricted operator and that its
    robot parameter admits."""
    facts = set()
    for robot in robots:
        for operator in robot.capabilities:
            rule = restricted.get(operator)
            if rule is not None and domain.is_subtype(robot.type, rule.parameter_type):
                facts.add((rule.predicate, robot.name))
    return frozenset(facts)


# ---------------------------------------------------------------- the domain's copy
def _slist(items: Sequence[Node]) -> SList:
    out = SList()
    out.extend(items)
    return out


def _syms(*words: str) -> List[Node]:
    return [Sym(w) for w in words]


def _with_condition(old: Optional[Node], extra: SList) -> SList:
    """old conjoined with extra, extra first: (and extra old...) or extra alone for no/empty old."""
    if old is None or (isinstance(old, SList) and not old):
        return extra
    if isinstance(old, SList) and old[0] == "and":
        items: List[Node] = [Sym("and"), extra]
        items.extend(old[1:])
        return _slist(items)
    return _slist([Sym("and"), extra, old])


def _set_keyword(section: SList, key: str, make: Callable[[Optional[Node]], SList],
                 before: str = ":effect") -> None:
    """Replace the value of `key` in an action section by make(old value), or insert the key
    (before `before`, else at the end) with make(None)."""
    i = 2
    while i + 1 < len(section):
        if section[i] == key:
            section[i + 1] = make(section[i + 1])
            return
        i += 2
    at = next((j for j in range(2, len(section), 2) if section[j] == before), len(section))
    section[at:at] = [Sym(key), make(None)]


def _add_predicates(top: SList, declarations: List[SList]) -> None:
    for sec in top[2:]:
        if isinstance(sec, SList) and sec and sec[0] == ":predicates":
            sec.extend(declarations)
            return
    # no :predicates section: one after the sections PDDL puts before it
    at = 2
    for j, sec in enumerate(top[2:], start=2):
        if isinstance(sec, SList) and sec and sec[0] in (":requirements", ":types", ":constants"):
            at = j + 1
    section: List[Node] = [Sym(":predicates")]
    section.extend(declarations)
    top.insert(at, _slist(section))


def sexpr_text(node: Node, indent: int = 0) -> str:
    """PDDL text of a node: on one line when it fits LINE_WIDTH, else its leading symbols on the
    first line and each further item (a keyword with its value) on a line of its own."""
    if isinstance(node, Sym):
        return str(node)
    flat = "(" + " ".join(sexpr_text(c) for c in node) + ")"
    if indent + len(flat) <= LINE_WIDTH:
        return flat
    # the head symbol and the plain symbols after it: (:durative-action goto_waypoint, (at start
    head: List[str] = []
    i = 0
    while i < len(node) and isinstance(node[i], Sym) and (i == 0 or not str(node[i]).startswith(":")):
        head.append(str(node[i]))
        i += 1
    if head == ["define"] and i < len(node):     # (define (domain name)
        head.append(sexpr_text(node[i]))
        i += 1
    pad = " " * (indent + 2)
    lines = ["(" + " ".join(head)]
    while i < len(node):
        item = node[i]
        if isinstance(item, Sym) and str(item).startswith(":") and i + 1 < len(node):
            value = sexpr_text(node[i + 1], indent + 3 + len(item))
            lines.append(pad + str(item) + " " + value)
            i += 2
            continue
        lines.append(pad + sexpr_text(item, indent + 2))
        i += 1
    return "\n".join(lines) + ")"


def constrained_domain_text(text: str, filename: str, restricted: Dict[str, Restriction]) -> str:
    """The domain text with each restricted operator's predicate declared and required of its
    robot parameter at its start."""
    top = read_sexpr(text, filename)
    _add_predicates(top, [_slist(_syms(rule.predicate, "?" + rule.parameter, "-", rule.parameter_type))
                          for rule in restricted.values()])
    for sec in top[2:]:
        if not (isinstance(sec, SList) and len(sec) > 1 and sec[0] in (":action", ":durative-action")):
            continue
        rule = restricted.get(str(sec[1]))
        if rule is None:
            continue
        atom = _slist(_syms(rule.predicate, "?" + rule.parameter))
        durative = sec[0] == ":durative-action"
        extra = _slist(_syms("at", "start") + [atom]) if durative else atom

        def conjoin(old: Optional[Node], extra: SList = extra) -> SList:
            return _with_condition(old, extra)
        _set_keyword(sec, ":condition" if durative else ":precondition", conjoin)
    return sexpr_text(top) + "\n"


def scenario_capabilities(domain_path: str, robots: Iterable[Robot],
                          robot_key: str = DEFAULT_ROBOT_KEY, source: str = "") -> Capabilities:
    """What the robots' capabilities make of the domain at domain_path (see the module doc);
    PddlError when the domain does not load (or, never expected, its copy does not)."""
    domain = load_domain(domain_path)       # PddlError for an unreadable file, too
    text = read_text(domain_path, what="PDDL file")
    robots = list(robots)
    restricted = restrictions(domain, robots, robot_key)
    if not restricted:
        return Capabilities(domain)
    body = constrained_domain_text(text, domain_path, restricted)
    header = ("; Generated by `python -m rosplan_multirobot.scenario`%s from %s: the domain with\n"
              "; capability predicates (scenario/capabilities.py). An operator below whose robot\n"
              "; lacks the interface cannot be planned for it:\n"
              % ((" for " + source) if source else "", domain_path))
    header += "".join(";   %s needs (%s ?%s); not in: %s\n"
                      % (r.operator, r.predicate, r.parameter, " ".join(r.lacking))
                      for r in restricted.values())
    generated = header + body
    checked = parse_domain(generated, "%s (generated from %s)" % (source or "domain", domain_path))
    return Capabilities(checked, restricted, capability_facts(checked, robots, restricted), generated)
