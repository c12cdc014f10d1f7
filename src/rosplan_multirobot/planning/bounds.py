"""A lower bound on the makespan of every valid plan of a problem, read off the lifted domain.

The bound counts work that robots (or any objects) must do one piece after another. A
*token* is a predicate position ``(P, k)`` such that every action adding ``P`` is durative,
has ``P(..., ?v, ...)`` (``?v`` at position ``k``, a parameter) among its at-start conditions,
deletes that same atom at start and adds exactly one ``P`` atom with ``?v`` at position ``k``
at end. Then, when the initial state holds at most one ``P`` atom per object at position ``k``,
no object ever holds two, and such an action keeps its object's token from its start to its end:
the token actions of one object never overlap in time (``goto_waypoint`` and ``robot_at ?v``
in the doors domain: a robot drives to one waypoint at a time).

If every action that adds goal atoms of some predicates is a token action of the same token,
the ``n`` goal atoms of those predicates that are false initially need at least
``ceil(n / m)`` such actions (``m``: the most of those atoms one action adds), shared among the
``R`` objects that hold the token initially (no other object can ever start one), so one object
does at least ``q = ceil(ceil(n / m) / R)`` of them in a row, each at least ``d`` long (the
shortest duration they can have): every plan lasts at least ``q * d``. The bound is the largest
such product over the tokens (0 when no token covers any goal).

Planners separate dependent happenings by a small epsilon (0.0001 to 0.001 s), so a plan of
``q`` actions in a row lasts ``q * d`` plus up to ``q`` separations; ``MakespanBound.reached``
allows for that.
"""
import math
from dataclasses import dataclass
from typing import Dict, FrozenSet, List, Optional, Set, Tuple

from rosplan_multirobot.pddl import Domain, Problem
from rosplan_multirobot.pddl.model import (
    Action,
    Add,
    And,
    Atom,
    Condition,
    Delete,
    Expr,
    FluentExpr,
    Num,
    NumericEffect,
    When,
)

# The largest separation of dependent happenings among the planners the project runs (s).
SEPARATION = 0.001

# (predicate, argument position of the object that holds the token)
Token = Tuple[str, int]


@dataclass(frozen=True)
class MakespanBound:
    """No valid plan of the problem is shorter than ``value`` seconds; ``in_a_row`` is how many
    actions one object must do one after another to get there (0 with no bound)."""
    value: float = 0.0
    in_a_row: int = 0

    def reached(self, makespan: float) -> bool:
        """Whether a plan of this makespan is as short as any plan can be, up to the
        separations between its ``in_a_row`` actions (never with a bound of 0)."""
        return self.value > 0 and makespan <= self.value + SEPARATION * self.in_a_row + 1e-9


NO_BOUND = MakespanBound()


def makespan_lower_bound(domain: Domain, problem: Problem) -> MakespanBound:
    """The largest token bound of the problem (module docstring); NO_BOUND when none applies."""
    tokens = _tokens(domain, problem)
    if not tokens:
        return NO_BOUND
    goal_atoms = [atom for atom in _positive_conjuncts(problem.goal)
                  if atom not in problem.init.facts]
    adders: Dict[str, List[Action]] = {}
    for action in domain.actions.values():
        for effects in action.effects.values():
            for effect in effects:
                if isinstance(effect, Add) and action not in adders.setdefault(effect.atom.pred, []):
                    adders[effect.atom.pred].append(action)
    best = NO_BOUND
    for token, owners in tokens.items():
        predicates = {atom[0] for atom in goal_atoms
                      if adders.get(atom[0])
                      and all(_holds_token(action, token) for action in adders[atom[0]])}
        if not predicates or owners == 0:
            continue
        needed = sum(1 for atom in goal_atoms if atom[0] in predicates)
        achievers = {id(a): a for p in predicates for a in adders[p]}.values()
        per_action = max(sum(1 for effects in a.effects.values() for e in effects
                             if isinstance(e, Add) and e.atom.pred in predicates)
                         for a in achievers)
        shortest = min(_shortest_duration(a, domain, problem) for a in achievers)
        in_a_row = math.ceil(math.ceil(needed / per_action) / owners)
        if in_a_row * shortest > best.value:
            best = MakespanBound(in_a_row * shortest, in_a_row)
    return best


def _tokens(domain: Domain, problem: Problem) -> Dict[Token, int]:
    """Every token of the domain that the initial state respects, with the number of objects
    holding it initially."""
    adding = [a for a in domain.actions.values()
              if any(isinstance(e, Add) for effects in a.effects.values() for e in effects)]
    predicates_added = {e.atom.pred for a in adding for effects in a.effects.values()
                        for e in effects if isinstance(e, Add)}
    tokens: Dict[Token, int] = {}
    for predicate in predicates_added:
        arity = len(domain.predicates.get(predicate, []))
        for position in range(arity):
            token = (predicate, position)
            if not all(_holds_token(a, token) for a in adding
                       if any(isinstance(e, Add) and e.atom.pred == predicate
                              for effects in a.effects.values() for e in effects)):
                continue
            held = [atom[1 + position] for atom in problem.init.facts
                    if atom[0] == predicate and len(atom) == arity + 1]
            if len(held) != len(set(held)):
                continue            # an object holds two: the token is not exclusive here
            tokens[token] = len(held)
    return tokens


def _holds_token(action: Action, token: Token) -> bool:
    """Whether ``action`` takes the token of one of its parameters at start and gives it back
    (exactly once) at end."""
    predicate, position = token
    if not action.durative:
        return False
    parameters = {name if name.startswith("?") else "?" + name for name, _type in action.parameters}
    starts = _positive_conjuncts(action.conditions.get(When.AT_START))
    deleted_at_start = {e.atom.atom for e in action.effects.get(When.AT_START, [])
                        if isinstance(e, Delete)}
    if any(isinstance(e, Add) and e.atom.pred == predicate
           for e in action.effects.get(When.AT_START, [])):
        return False
    added_at_end = [e.atom.args for e in action.effects.get(When.AT_END, [])
                    if isinstance(e, Add) and e.atom.pred == predicate]
    if len(added_at_end) != 1:
        return False
    for atom in starts:
        if atom[0] != predicate or len(atom) <= 1 + position:
            continue
        owner = atom[1 + position]
        if (owner in parameters and atom in deleted_at_start
                and added_at_end[0][position] == owner):
            return True
    return False


def _positive_conjuncts(condition: Optional[Condition]) -> FrozenSet[Tuple[str, ...]]:
    """The atoms a condition requires true as plain conjuncts (nested ``and`` included)."""
    if isinstance(condition, Atom):
        return frozenset([condition.atom])
    if isinstance(condition, And):
        out: Set[Tuple[str, ...]] = set()
        for part in condition.parts:
            out |= _positive_conjuncts(part)
        return frozenset(out)
    return frozenset()


def _shortest_duration(action: Action, domain: Domain, problem: Problem) -> float:
    """A duration no execution of ``action`` is shorter than (0 when none can be shown)."""
    lowest = 0.0
    for op, expr in action.duration_constraints:
        if op in ("=", ">="):
            lowest = max(lowest, _lowest_value(expr, domain, problem))
    return lowest


def _lowest_value(expr: Expr, domain: Domain, problem: Problem) -> float:
    """A value ``expr`` never goes below: a number, or the smallest initial value of a function
    no action changes; 0 otherwise."""
    if isinstance(expr, Num):
        return max(0.0, expr.v)
    if isinstance(expr, FluentExpr) and not _changed(expr.name, domain):
        values = [v for key, v in problem.init.fluents.items() if key[0] == expr.name]
        return max(0.0, min(values)) if values else 0.0
    return 0.0


def _changed(function: str, domain: Domain) -> bool:
    return any(isinstance(e, NumericEffect) and e.fluent.name == function
               for action in domain.actions.values() for effects in action.effects.values()
               for e in effects)
