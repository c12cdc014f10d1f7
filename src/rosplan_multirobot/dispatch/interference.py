"""The multirobot mode's interference check: does a candidate's effect negate a condition of an
action still running? A candidate that would break one waits until that action has ended."""
from typing import Optional, Set, Tuple

from rosplan_multirobot.pddl import GroundAction
from rosplan_multirobot.pddl.model import Literal
from rosplan_multirobot.pddl.state import AtomKey

WHENS = ("at_start", "over_all", "at_end")


def protected_whens(started: bool) -> Tuple[str, ...]:
    """Conditions of an active action that later actions must not break.

    An action that has been dispatched but not yet accepted (no ACTION_ENABLED) still needs its
    at-start conditions; once it has started they are consumed, and only over-all and at-end
    conditions remain to protect. This is what lets sim1's robot1 open the door and leave the
    door cell at the same time (actions 3 and 4) while action 6 must wait for action 5.
    """
    return ("over_all", "at_end") if started else WHENS


def effects_of(action: GroundAction) -> Tuple[Set[Literal], Set[AtomKey]]:
    lits: Set[Literal] = set()
    fluents: Set[AtomKey] = set()
    for when in ("at_start", "at_end"):
        lits |= action.effect_literals(when)
        fluents |= action.effect_fluents(when)
    return lits, fluents


def conditions_of(action: GroundAction, whens: Tuple[str, ...]) -> Tuple[Set[Literal], Set[AtomKey]]:
    lits: Set[Literal] = set()
    fluents: Set[AtomKey] = set()
    for when in whens:
        lits |= action.condition_literals(when)
        fluents |= action.condition_fluents(when)
    return lits, fluents


Effects = Tuple[Set[Literal], Set[AtomKey]]       # literals (add, atom) and fluents changed
Conditions = Tuple[Set[Literal], Set[AtomKey]]    # literals needed and fluents read


def negated_condition(candidate: GroundAction, active: GroundAction, started: bool) -> Optional[str]:
    """Text of the first condition of `active` that an effect of `candidate` negates, or None.

    A delete negates a positive condition, an add negates a negative one, and any numeric effect
    on a fluent the condition reads counts as a possible negation (checked conservatively: the
    value that would result depends on timing we do not know).
    """
    return first_negation(effects_of(candidate), conditions_of(active, protected_whens(started)))


def first_negation(effects: Effects, conditions: Conditions) -> Optional[str]:
    """negated_condition on effects and conditions already collected (the dispatcher keeps
    them per action: a fleet's every dispatch checks against every running action)."""
    eff_lits, eff_fluents = effects
    cond_lits, cond_fluents = conditions
    broken = [(add, atom) for add, atom in eff_lits if (not add, atom) in cond_lits]
    if broken:
        add, atom = min(broken)
        effect = "(%s)" % " ".join(atom)
        return "effect %s breaks condition %s" % (
            effect if add else "(not %s)" % effect, effect if add is False else "(not %s)" % effect)
    if eff_fluents.isdisjoint(cond_fluents):
        return None
    return "effect on (%s) may break a condition on it" % " ".join(min(eff_fluents & cond_fluents))
