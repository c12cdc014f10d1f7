"""A ground action's effects as a Change a KnowledgeStore applies, and what of an action's
at-start effects to undo when its interface died: the effects the dispatcher writes itself
(dispatch/effects.py) go through the same KnowledgeStore.apply / revert as an interface's
(lifecycle.py), so both apply and roll back alike."""
from __future__ import annotations

from typing import Callable, List, Optional, Set

from rosplan_multirobot.pddl import Domain, GroundAction, State

from .lifecycle import Applied, Change, KnowledgeStore, Literal, orphaned_start


def effect_change(action: GroundAction, when: str, state: State,
                  duration: Optional[float] = None) -> Change:
    """What action's `when` effects ('at_start', 'at_end') change in state, numeric effects
    computed from it (GroundActionError, a ValueError, when one reads an undefined value)."""
    after = state.copy()
    action.apply(when, after, duration)
    return Change(adds=frozenset(after.facts - state.facts),
                  deletes=frozenset(state.facts - after.facts),
                  fluents={k: v for k, v in after.fluents.items() if state.fluents.get(k) != v})


def start_literals(action: GroundAction) -> Change:
    """The action's literal at-start effects (no values: those of a dead interface stay)."""
    start = action.effect_literals("at_start")
    return Change(adds=frozenset(a for add, a in start if add),
                  deletes=frozenset(a for add, a in start if not add))


def held_at_start(action: GroundAction) -> Set[Literal]:
    """The literals the action's start required: its at-start and over-all conditions."""
    return set(action.condition_literals("at_start") | action.condition_literals("over_all"))


def undo_orphaned_start(action: GroundAction, store: KnowledgeStore) -> Applied:
    """Put back what the at-start effects of an action whose interface died visibly changed
    (lifecycle.orphaned_start says what); returns what was undone (empty: nothing to do).
    StoreError when the store cannot be read or refuses."""
    stale = orphaned_start(start_literals(action), held_at_start(action), store)
    if stale:
        store.revert(stale)
    return stale


def domain_keys(domain: Domain) -> Callable[[str], List[str]]:
    """name -> the parameter names of the domain's predicate or function of that name (the keys
    of the updates a KnowledgeStore writes; empty for a name the domain lacks)."""
    def keys(name: str) -> List[str]:
        signature = domain.predicates.get(name) or domain.functions.get(name) or []
        return [p for p, _ in signature]
    return keys
