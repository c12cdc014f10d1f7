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


def write_problem_as_rosplan(domain: Domain, problem_name: str, objects: Mapping[str, str], state: State,
                             goal: Iterable[Tuple[bool, AtomKey]], metric: Optional[Tuple[str, str]] = None,
                             fact_order: Iterable[AtomKey] = ()) -> str:
    """The problem in the layout of ROSPlan master's PDDLProblemGenerator (the problem interface
    writes it, so a generated problem reads as upstream's and its ProblemInterfaceTests compare
    it byte for byte): the objects by type in the domain's type order, each type's in the order
    given; the facts by predicate in name order, each predicate's in `fact_order` (the order the
    knowledge base added them; facts it does not list come after, by name), a blank line after
    every predicate's and every function's group; the goal's literals one per line."""
    lines = ["(define (problem %s)" % problem_name, "(:domain %s)" % domain.name, "(:objects"]
    types = [t for t in domain.types if t != "object"] + ["object"]
    for t in types:
        names = [o for o, ot in objects.items() if ot == t and domain.constants.get(o) != t]
        if names:
            lines.append("    %s - %s" % (" ".join(names), t))
    lines.append(")")
    lines.append("(:init")
    position = {atom: i for i, atom in enumerate(fact_order)}
    last = len(position)
    for predicate in sorted(domain.predicates):
        facts = sorted((f for f in state.facts if f[0] == predicate), key=lambda f: (position.get(f, last), f))
        lines.extend("    " + atom_text(f) for f in facts)
        lines.append("")
    for function in sorted(domain.functions):
        lines.extend("    (= %s %s)" % (atom_text(k), number_text(v))
                     for k, v in state.fluents.items() if k[0] == function)
        lines.append("")
    lines.append(")")
    lines.append("(:goal (and")
    lines.extend("    %s" % (atom_text(atom) if positive else "(not %s)" % atom_text(atom)) for positive, atom in goal)
    lines.append("))")
    if metric:
        lines.append("(:metric %s %s)" % (metric[0], metric[1]))
    lines.append(")")
    return "\n".join(lines) + "\n"
