"""Which dispatches a per-robot action interface executes, as a pure function.

A node serving one PDDL action for one robot executes a dispatched message only if
(1) the action name is its own, (2) the robot parameter (key `v` by default) names its robot and
(3) every parameter of the operator is present exactly once. Upstream ROSPlan checks only (1)
(and aborts silently on a missing key), so every goto_waypoint node took every goto_waypoint;
here every refusal carries the reason so the node can log it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY

KeyValues = Iterable[Tuple[str, str]]


@dataclass(frozen=True)
class Match:
    accepted: bool
    reason: str = ""
    bindings: Dict[str, str] = field(default_factory=dict)   # operator parameter -> object

    def __bool__(self) -> bool:
        return self.accepted


def match_dispatch(action_name: str, parameters: KeyValues, *, robot_name: str,
                   pddl_action_name: str, operator_parameters: Optional[Sequence[str]],
                   robot_param_key: str = DEFAULT_VOCABULARY.robot_key) -> Match:
    """Decide whether the node (robot_name, pddl_action_name) executes this dispatch.

    operator_parameters: the operator's parameter names without '?', in order, from the
    knowledge base's domain/operator_details; None when they are not known yet, in which case
    only the robot key is required.
    """
    if action_name != pddl_action_name:
        return Match(False, "action '%s' is not '%s'" % (action_name, pddl_action_name))
    bindings: Dict[str, str] = {}
    for key, value in parameters:
        key = key.lstrip("?")
        if key in bindings and bindings[key] != value:
            return Match(False, "parameter '%s' given twice ('%s' and '%s')"
                         % (key, bindings[key], value))
        bindings[key] = value
    if robot_param_key not in bindings:
        return Match(False, "no robot parameter '%s' (parameters: %s)"
                     % (robot_param_key, ", ".join(sorted(bindings)) or "none"))
    if bindings[robot_param_key] != robot_name:
        return Match(False, "addressed to robot '%s', this node serves '%s'"
                     % (bindings[robot_param_key], robot_name))
    if operator_parameters is not None:
        missing = [p.lstrip("?") for p in operator_parameters if p.lstrip("?") not in bindings]
        if missing:
            return Match(False, "missing operator parameter(s) %s of %s"
                         % (", ".join(missing), pddl_action_name))
    return Match(True, "", bindings)


@dataclass(frozen=True)
class GroundFact:
    """One effect on a fact, ready for the knowledge base: add (True) or delete (False)."""
    add: bool
    predicate: str
    values: Tuple[Tuple[str, str], ...]     # (predicate parameter name, object)


def ground_effects(adds: Sequence[Tuple[str, Sequence[str]]],
                   deletes: Sequence[Tuple[str, Sequence[str]]],
                   bindings: Dict[str, str],
                   predicate_parameters: Optional[Mapping[str, Sequence[str]]] = None
                   ) -> List[GroundFact]:
    """Ground an operator's add and delete effects (each a predicate and the operator parameter
    names it takes) with the dispatch's bindings.

    The knowledge base keys a fact's values by the predicate's own parameter names (ROSPlan's
    convention), so those are used when predicate_parameters knows the predicate; otherwise the
    operator's parameter names are kept. Deletes come first: an action that deletes and re-adds
    the same fact at one instant must end with the fact true (PDDL 2.1 semantics).
    """
    out: List[GroundFact] = []
    for add, effects in ((False, deletes), (True, adds)):
        for predicate, params in effects:
            keys = list((predicate_parameters or {}).get(predicate) or [])
            values = []
            for i, p in enumerate(params):
                name = p.lstrip("?")
                # match_dispatch has checked every operator parameter is bound, so a name the
                # bindings lack is a domain constant written in the effect.
                obj = bindings.get(name, name)
                key = keys[i] if i < len(keys) else name
                values.append((key, obj))
            out.append(GroundFact(add, predicate, tuple(values)))
    return out

