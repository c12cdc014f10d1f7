"""The one interface to a knowledge base, whoever holds it.

Three things implement `KnowledgeBase`: the core knowledge base (knowledge/base.py, in the
knowledge-base node's process), the ROS client (ros/adapters/kb_client.py, every other node, over
the knowledge base's services) and `StateKnowledge` (here: a bare State, the offline executor's
and simulator's world). The dispatcher core, the action lifecycle's store and the planning nodes
read and write through it, so they run unchanged against any of the three.
test/unit/test_knowledge_protocol.py checks that each implementation has every method with the
protocol's parameters.

Errors: an implementation that cannot read or write now (a knowledge base that does not answer)
raises KnowledgeUnavailable; one that refuses an update raises KnowledgeError (the core) or a
KnowledgeUnavailable subclass naming the refusal (the client) and changes nothing.
"""
from __future__ import annotations

from typing import Dict, List, Mapping, Optional, Protocol, Sequence, Tuple, runtime_checkable

from ..pddl import State
from ..pddl.model import And, AssignOp, Atom, Condition, Not
from ..pddl.state import AtomKey
from .base import GoalLiteral, KnowledgeError, KnowledgeKind, Update, UpdateOp


class KnowledgeUnavailable(RuntimeError):
    """The knowledge cannot be read or written now (the knowledge base does not answer)."""


@runtime_checkable
class KnowledgeBase(Protocol):
    """Instances, facts, function values, goals and metric: read, and changed all or nothing."""

    def state(self) -> State:
        """The facts and function values now."""
        ...

    def facts(self, predicate: str = "") -> List[AtomKey]:
        """The true facts (of one predicate, or all), sorted."""
        ...

    def function_values(self, name: str = "") -> List[Tuple[AtomKey, float]]:
        """The functions' values (of one function, or all), sorted."""
        ...

    def goal_literals(self, predicate: str = "") -> List[GoalLiteral]:
        """The goal's (positive, atom) literals (of one predicate, or all)."""
        ...

    def goal(self) -> And:
        """The goal as a conjunction."""
        ...

    def instances_of(self, type_name: str = "", include_subtypes: bool = True,
                     include_constants: bool = True) -> List[str]:
        """The instances of a type (every one when empty), in declaration order: its subtypes'
        too with include_subtypes, the domain's constants with include_constants."""
        ...

    def metric(self) -> Optional[Tuple[str, str]]:
        """(direction, expression text) of the metric, or None."""
        ...

    def literals_hold(self, literals: Sequence[GoalLiteral]) -> List[bool]:
        """Whether each (positive, atom) literal holds now, in order."""
        ...

    def apply_all(self, updates: Sequence[Update]) -> None:
        """Apply every update, in order, or none of them."""
        ...


class StateKnowledge:
    """A KnowledgeBase over a State that its owner (the offline executor, the simulator) also
    changes directly: reads see the State itself, not a copy. Updates of facts and function
    values only (ADD_KNOWLEDGE, REMOVE_KNOWLEDGE); the goal, instances and metric are given."""

    def __init__(self, state: State, goal: Sequence[GoalLiteral] = (),
                 instances: Optional[Mapping[str, str]] = None,
                 metric: Optional[Tuple[str, str]] = None) -> None:
        self._state = state
        self._goal = list(goal)
        self._instances: Dict[str, str] = dict(instances or {})
        self._metric = metric

    def state(self) -> State:
        return self._state

    def facts(self, predicate: str = "") -> List[AtomKey]:
        return sorted(f for f in self._state.facts if not predicate or f[0] == predicate)

    def function_values(self, name: str = "") -> List[Tuple[AtomKey, float]]:
        return sorted((k, v) for k, v in self._state.fluents.items() if not name or k[0] == name)

    def goal_literals(self, predicate: str = "") -> List[GoalLiteral]:
        return [(p, a) for p, a in self._goal if not predicate or a[0] == predicate]

    def goal(self) -> And:
        parts: List[Condition] = [Atom(a[0], a[1:]) if p else Not(Atom(a[0], a[1:])) for p, a in self._goal]
        return And(parts)

    def instances_of(self, type_name: str = "", include_subtypes: bool = True,
                     include_constants: bool = True) -> List[str]:
        """Instances given with exactly this type: without a domain there is no type hierarchy
        and no constants, so the two flags change nothing."""
        return [o for o, t in self._instances.items() if not type_name or t == type_name]

    def metric(self) -> Optional[Tuple[str, str]]:
        return self._metric

    def literals_hold(self, literals: Sequence[GoalLiteral]) -> List[bool]:
        return [(atom in self._state.facts) == positive for positive, atom in literals]

    def apply_all(self, updates: Sequence[Update]) -> None:
        """Facts added or removed, function values assigned, in order; KnowledgeError (and
        nothing changed) for any other update."""
        for u in updates:
            if UpdateOp(u.op) not in (UpdateOp.ADD_KNOWLEDGE, UpdateOp.REMOVE_KNOWLEDGE) or \
                    KnowledgeKind(u.kind) not in (KnowledgeKind.FACT, KnowledgeKind.FUNCTION) or \
                    (KnowledgeKind(u.kind) is KnowledgeKind.FUNCTION and
                     (UpdateOp(u.op) is UpdateOp.REMOVE_KNOWLEDGE or AssignOp(u.assign_op) is not AssignOp.ASSIGN)):
                raise KnowledgeError("a State's knowledge takes facts added or removed and function "
                                     "values assigned, not %s of %s %s" % (u.op, u.kind, u.name))
        for u in updates:
            key = (u.name,) + tuple(value for _, value in u.values)
            if KnowledgeKind(u.kind) is KnowledgeKind.FUNCTION:
                self._state.fluents[key] = float(u.function_value)
            elif UpdateOp(u.op) is UpdateOp.ADD_KNOWLEDGE:
                self._state.facts.add(key)
            else:
                self._state.facts.discard(key)
