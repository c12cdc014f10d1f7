"""PDDL problem text from objects, a state, goals and a metric (parses back to the same thing)."""
from typing import Dict, Iterable, List, Mapping, Optional, Tuple, Union

from .model import And, Atom, Condition, Domain, Not
from .state import AtomKey, State, atom_text, number_text

# A goal as callers give it: a Condition, or atoms and (positive, atom) literals.
Goal = Union[Condition, Iterable[Union[AtomKey, Tuple[bool, AtomKey]]]]


def goal_condition(goal: Goal) -> Condition:
    """A Condition from a Condition, or from an iterable of atoms / (positive, atom) literals."""
    if isinstance(goal, Condition):
        return goal
    parts: List[Condition] = []
    for item in goal:
        positive: bool = True
        atom: AtomKey
        if len(item) == 2 and isinstance(item[0], bool):
            positive, atom = item[0], tuple(item[1])
        else:
            atom = tuple(str(a) for a in item)
        a = Atom(atom[0], atom[1:])
        parts.append(a if positive else Not(a))
    return And(parts)


def write_problem(domain: Domain, problem_name: str, objects: Mapping[str, str], state: State, goal: Goal,
                  metric: Optional[Tuple[str, str]] = None) -> str:
    by_type: Dict[str, List[str]] = {}
    for name in sorted(objects):
        if domain.constants.get(name) == objects[name]:
            continue  # constants belong to the domain
        by_type.setdefault(objects[name], []).append(name)
    lines = ["(define (problem %s)" % problem_name, "  (:domain %s)" % domain.name, "  (:objects"]
    for t in sorted(by_type):
        lines.append("    %s - %s" % (" ".join(by_type[t]), t))
    lines.append("  )")
    lines.append("  (:init")
    for atom in sorted(state.facts):
        lines.append("    " + atom_text(atom))
    for key in sorted(state.fluents):
        lines.append("    (= %s %s)" % (atom_text(key), number_text(state.fluents[key])))
    lines.append("  )")
    lines.append("  (:goal %s)" % goal_condition(goal).to_pddl())
    if metric:
        lines.append("  (:metric %s %s)" % (metric[0], metric[1]))
    lines.append(")")
    return "\n".join(lines) + "\n"
