"""The lifecycle of a dispatched action at the robot, without ROS: one place for the rules.

Both the live action interface base (ros/adapters/action_interface.py, on the knowledge base through its
services) and the offline executor (dispatch/executor.py, on a State) run their actions through
ActionLifecycle, so the offline benchmark and a live run accept, check, apply and roll back alike:

1. ``on_dispatch``: the action name, then the robot, decide whether the dispatch is this
   interface's at all; only then may it supersede (a higher plan_id cancels this interface's
   actions of older plans), be refused as incomplete (a missing operator parameter is answered
   ACTION_FAILED with the reason), be a duplicate (the same plan and action id already runs) or
   be accepted. ``on_cancel`` handles ROSPlan's ``cancel_action``.
2. ``start``: the at-start and over-all conditions are checked against the store
   (ACTION_PRECONDITION_FALSE when one is false); when this interface owns the effects, the
   at-start effects are applied and exactly what they changed is recorded; then ACTION_ENABLED.
3. ``finish``: after the behaviour, the at-end and over-all conditions are checked, the at-end
   effects applied and ACTION_SUCCEEDED_TO_GOAL_STATE answered; a failure, a cancel or a false
   end condition answers ACTION_FAILED after undoing exactly what the start changed (a fact
   that was already true is not removed, a fact that was not true is never re-added).

Exactly one owner of effects per run: an interface built with ``owns_effects=False`` checks
conditions and reports, and the dispatcher writes the effects.
"""
from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from enum import Enum
from functools import partial
from typing import (
    Callable,
    Dict,
    FrozenSet,
    Iterable,
    List,
    Mapping,
    Optional,
    Sequence,
    Set,
    Tuple,
    TypeVar,
)

from rosplan_multirobot.knowledge.base import KnowledgeError, UpdateOp, fact_update, function_update
from rosplan_multirobot.knowledge.protocol import KnowledgeBase, KnowledgeUnavailable, StateKnowledge
from rosplan_multirobot.pddl import GroundAction, State
from rosplan_multirobot.pddl.model import NumericEffect, UndefinedFluent, When

from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from .feedback import Feedback
from .matching import match_dispatch

Atom = Tuple[str, ...]
Literal = Tuple[bool, Atom]          # (positive, atom)
FluentKey = Tuple[str, ...]
CANCEL_ACTION = "cancel_action"      # ROSPlan's name for "stop this action"
START_CONDITIONS = ("at_start", "over_all")
T = TypeVar("T")
END_CONDITIONS = ("at_end", "over_all")


class StoreError(RuntimeError):
    """The store could not be read or refused a change (nothing was changed)."""


@dataclass(frozen=True)
class Change:
    """Effects to apply at one instant: deletes, then adds (an atom in both ends up true), then
    the new fluent values."""
    adds: FrozenSet[Atom] = frozenset()
    deletes: FrozenSet[Atom] = frozenset()
    fluents: Mapping[FluentKey, float] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return bool(self.adds or self.deletes or self.fluents)


@dataclass(frozen=True)
class Applied:
    """What a Change really changed: atoms added that were false, atoms removed that were true,
    and the value each changed fluent had before (None: it had none)."""
    added: FrozenSet[Atom] = frozenset()
    removed: FrozenSet[Atom] = frozenset()
    fluents_before: Mapping[FluentKey, Optional[float]] = field(default_factory=dict)

    def undo(self) -> "Applied":
        """The exact inverse, as another Applied (what to remove, what to put back)."""
        return Applied(added=self.removed, removed=self.added, fluents_before=self.fluents_before)

    def __bool__(self) -> bool:
        return bool(self.added or self.removed or self.fluents_before)


class KnowledgeStore:
    """Where facts live, as the lifecycle reads and writes them: any KnowledgeBase
    (knowledge/protocol.py): the knowledge-base node through its client (live interfaces and the
    dispatcher), a State (offline: StateStore). `keys` names a predicate's or function's
    parameters, the keys of the updates written (empty: bound by position)."""

    def __init__(self, knowledge: KnowledgeBase,
                 keys: Callable[[str], Sequence[str]] = lambda name: ()) -> None:
        self.knowledge = knowledge
        self.keys = keys

    def false_literals(self, literals: Iterable[Literal]) -> List[Literal]:
        """The literals that do not hold now; StoreError when the store cannot be read."""
        literals = list(literals)
        if not literals:
            return []
        results = self._read(lambda: self.knowledge.literals_hold(literals))
        return [lit for lit, ok in zip(literals, results, strict=True) if not ok]

    def true_atoms(self, atoms: Iterable[Atom]) -> Set[Atom]:
        """Which of the atoms are true now; StoreError when the store cannot be read."""
        ordered = sorted(set(atoms))
        if not ordered:
            return set()
        results = self._read(lambda: self.knowledge.literals_hold([(True, a) for a in ordered]))
        return {a for a, ok in zip(ordered, results, strict=True) if ok}

    def fluent_values(self, keys: Iterable[FluentKey]) -> Dict[FluentKey, Optional[float]]:
        """Current values (None: undefined); StoreError when the store cannot be read."""
        wanted = list(keys)
        values: Dict[FluentKey, float] = {}
        for name in sorted({k[0] for k in wanted}):
            values.update(self._read(partial(self.knowledge.function_values, name)))
        return {k: values.get(k) for k in wanted}

    def write(self, applied: Applied, fluents: Mapping[FluentKey, float]) -> None:
        """Add applied.added, remove applied.removed and set the fluents, all or nothing;
        StoreError when refused."""
        updates = [fact_update(UpdateOp.REMOVE_KNOWLEDGE, a, self.keys(a[0])) for a in sorted(applied.removed)]
        updates += [fact_update(UpdateOp.ADD_KNOWLEDGE, a, self.keys(a[0])) for a in sorted(applied.added)]
        updates += [function_update(k, v, self.keys(k[0])) for k, v in sorted(fluents.items())]
        if updates:
            self._read(lambda: self.knowledge.apply_all(updates))

    @staticmethod
    def _read(call: Callable[[], T]) -> T:
        try:
            return call()
        except (KnowledgeUnavailable, KnowledgeError) as e:
            raise StoreError(str(e)) from e

    def apply(self, change: Change) -> Applied:
        """Apply change and return exactly what it changed."""
        true = self.true_atoms(change.adds | change.deletes)
        added = frozenset(a for a in change.adds if a not in true)
        removed = frozenset(a for a in change.deletes if a in true and a not in change.adds)
        before = self.fluent_values(change.fluents) if change.fluents else {}
        fluents_before = {k: v for k, v in before.items() if v != change.fluents[k]}
        applied = Applied(added, removed, fluents_before)
        if applied:
            self.write(applied, {k: change.fluents[k] for k in fluents_before})
        return applied

    def revert(self, applied: Applied) -> None:
        """Undo what apply() returned: remove what it added, put back what it removed, restore
        the fluents it changed (a fluent that had no value keeps the one it got: a knowledge
        base cannot forget a value)."""
        undo = applied.undo()
        restore = {k: v for k, v in applied.fluents_before.items() if v is not None}
        if undo.added or undo.removed or restore:
            self.write(Applied(undo.added, undo.removed), restore)


class StateStore(KnowledgeStore):
    """A State object (the offline executor's world), read and changed in place."""

    def __init__(self, state: State) -> None:
        super().__init__(StateKnowledge(state))
        self.state = state

    def false_literals(self, literals: Iterable[Literal]) -> List[Literal]:
        return [(pos, atom) for pos, atom in literals if (atom in self.state.facts) != pos]

    def true_atoms(self, atoms: Iterable[Atom]) -> Set[Atom]:
        return {a for a in atoms if a in self.state.facts}

    def fluent_values(self, keys: Iterable[FluentKey]) -> Dict[FluentKey, Optional[float]]:
        return {k: self.state.fluents.get(k) for k in keys}

    def write(self, applied: Applied, fluents: Mapping[FluentKey, float]) -> None:
        self.state.facts.difference_update(applied.removed)
        self.state.facts.update(applied.added)
        self.state.fluents.update(fluents)


class ActionModel(ABC):
    """One accepted action's conditions and effects, evaluated against a store."""

    @abstractmethod
    def unsatisfied(self, whens: Sequence[str], store: KnowledgeStore) -> List[str]:
        """Text of every condition of `whens` that is false in the store."""

    @abstractmethod
    def change(self, when: str, store: KnowledgeStore) -> Change:
        """The effects of `when` ('at_start' or 'at_end') as a Change."""


def literal_text(literal: Literal) -> str:
    positive, atom = literal
    text = "(%s)" % " ".join(atom)
    return text if positive else "(not %s)" % text


@dataclass
class OperatorModel(ActionModel):
    """An operator's literal conditions and effects, ground with the dispatch's objects (what a
    knowledge base's domain/operator_details describes). Numeric conditions and effects are not
    part of it: the dispatcher checks and applies those."""
    conditions: Dict[str, Set[Literal]]                  # when -> literals
    effects: Dict[str, Tuple[Set[Atom], Set[Atom]]]      # when -> (adds, deletes)

    def unsatisfied(self, whens: Sequence[str], store: KnowledgeStore) -> List[str]:
        wanted = sorted({lit for w in whens for lit in self.conditions.get(w, ())})
        return [literal_text(lit) for lit in store.false_literals(wanted)] if wanted else []

    def change(self, when: str, store: KnowledgeStore) -> Change:
        adds, deletes = self.effects.get(when, (set(), set()))
        return Change(frozenset(adds), frozenset(deletes))


@dataclass
class Goal:
    """One accepted action at this interface."""
    plan_id: int
    action_id: int
    name: str
    bindings: Dict[str, str]
    duration: float = 0.0
    dispatch_time: float = 0.0
    # set by a cancel_action or a newer plan; the behaviour polls it (or waits on it)
    cancelled: threading.Event = field(default_factory=threading.Event)
    started: bool = False
    applied_start: Optional[Applied] = None

    @property
    def key(self) -> Tuple[int, int]:
        return (self.plan_id, self.action_id)


class Verdict(Enum):
    OTHER_ACTION = "other action"     # not an action this interface serves: ignored
    OTHER_ROBOT = "other robot"       # addressed to another robot: ignored
    INCOMPLETE = "incomplete"         # addressed here but a parameter is missing: ACTION_FAILED
    DUPLICATE = "duplicate"           # the same (plan, action) already runs here: ignored
    ACCEPTED = "accepted"


@dataclass
class Decision:
    verdict: Verdict
    reason: str = ""
    goal: Optional[Goal] = None
    superseded: List[Goal] = field(default_factory=list)   # cancelled by this newer plan

    @property
    def answer(self) -> Optional[Feedback]:
        """The feedback this dispatch gets at once (None: none)."""
        return Feedback.FAILED if self.verdict == Verdict.INCOMPLETE else None

    @property
    def addressed_here(self) -> bool:
        return self.verdict not in (Verdict.OTHER_ACTION, Verdict.OTHER_ROBOT)


@dataclass(frozen=True)
class Outcome:
    status: Feedback
    reason: str = ""


@dataclass(frozen=True)
class Dispatch:
    """An ActionDispatch as the core sees it."""
    plan_id: int
    action_id: int
    name: str
    parameters: Tuple[Tuple[str, str], ...]
    duration: float = 0.0
    dispatch_time: float = 0.0


class ActionLifecycle:
    """The rules of one action interface: which dispatches are its own, and what accepting,
    starting, finishing, cancelling and superseding them does to the store.

    robot_name None serves every robot and action_names None every action (the offline
    executor stands for the whole fleet). Thread-safe: the bookkeeping is under a lock, store
    calls are made outside it.
    """

    def __init__(self, store: KnowledgeStore, *, robot_name: Optional[str] = None,
                 action_names: Optional[Iterable[str]] = None, robot_param_key: str = DEFAULT_VOCABULARY.robot_key,
                 owns_effects: bool = True, check_conditions: bool = True,
                 rollback_on_failure: bool = True,
                 goal_factory: Callable[..., Goal] = Goal):
        self.store = store
        self.robot_name = robot_name
        self.action_names = None if action_names is None else frozenset(action_names)
        self.robot_param_key = robot_param_key
        self.owns_effects = owns_effects
        self.check_conditions = check_conditions
        self.rollback_on_failure = rollback_on_failure
        self.goal_factory = goal_factory
        self._lock = threading.Lock()
        self._running: Dict[Tuple[int, int], Goal] = {}

    # ---------------------------------------------------------------- dispatches
    def serves(self, name: str) -> bool:
        return self.action_names is None or name in self.action_names

    def on_dispatch(self, dispatch: Dispatch,
                    operator_parameters: Optional[Sequence[str]]) -> Decision:
        """Decide about one dispatch (not a cancel_action); the goal of an accepted one is
        registered as running."""
        if not self.serves(dispatch.name):
            return Decision(Verdict.OTHER_ACTION, "action '%s' is not served here" % dispatch.name)
        if self.robot_name is not None:
            match = match_dispatch(dispatch.name, dispatch.parameters, robot_name=self.robot_name,
                                   pddl_action_name=dispatch.name, operator_parameters=None,
                                   robot_param_key=self.robot_param_key)
            if not match:
                return Decision(Verdict.OTHER_ROBOT, match.reason)
        # the dispatch is this interface's: only now may it supersede older plans
        with self._lock:
            superseded = self._supersede(dispatch.plan_id)
        full = match_dispatch(dispatch.name, dispatch.parameters,
                              robot_name=self.robot_name or "",
                              pddl_action_name=dispatch.name,
                              operator_parameters=operator_parameters,
                              robot_param_key=self.robot_param_key) if self.robot_name else None
        if full is not None and not full:
            return Decision(Verdict.INCOMPLETE, full.reason, superseded=superseded)
        if full is None:
            bindings, missing = _bind(dispatch.parameters, operator_parameters)
            if missing:
                return Decision(Verdict.INCOMPLETE, "missing operator parameter(s) %s of %s"
                                % (", ".join(missing), dispatch.name), superseded=superseded)
        else:
            bindings = full.bindings
        key = (dispatch.plan_id, dispatch.action_id)
        with self._lock:
            if key in self._running:
                return Decision(Verdict.DUPLICATE, "action %d of plan %d is already running"
                                % (dispatch.action_id, dispatch.plan_id), superseded=superseded)
            goal = self.goal_factory(plan_id=dispatch.plan_id, action_id=dispatch.action_id,
                                     name=dispatch.name, bindings=dict(bindings),
                                     duration=float(dispatch.duration),
                                     dispatch_time=float(dispatch.dispatch_time))
            self._running[key] = goal
        return Decision(Verdict.ACCEPTED, "", goal, superseded)

    def _supersede(self, plan_id: int) -> List[Goal]:
        """Goals of plans older than plan_id (a newer plan means the old one is over), marked
        cancelled. plan_id 0 (upstream interfaces and dispatchers that do not number plans)
        supersedes nothing."""
        if plan_id <= 0:
            return []
        old = [g for (plan, _), g in self._running.items()
               if 0 < plan < plan_id and not g.cancelled.is_set()]
        for g in old:
            g.cancelled.set()
        return old

    def on_cancel(self, plan_id: int, action_id: int) -> List[Goal]:
        """ROSPlan's cancel_action: the running goals with this action id (of this plan; plan_id
        0 matches any plan), marked cancelled."""
        with self._lock:
            goals = [g for (plan, aid), g in self._running.items()
                     if aid == action_id and plan_id in (0, plan) and not g.cancelled.is_set()]
            for g in goals:
                g.cancelled.set()
        return goals

    def running(self) -> List[Goal]:
        with self._lock:
            return list(self._running.values())

    def forget(self, goal: Goal) -> None:
        with self._lock:
            self._running.pop(goal.key, None)

    # ---------------------------------------------------------------- start and finish
    def start(self, goal: Goal, model: Optional[ActionModel]) -> Outcome:
        """Check the start conditions and apply the at-start effects. ENABLED, or
        PRECONDITION_FALSE / FAILED (the goal is then over and forgotten)."""
        if model is None and (self.owns_effects or self.check_conditions):
            self.forget(goal)
            return Outcome(Feedback.FAILED, "the operator's conditions and effects are unknown")
        try:
            if self.check_conditions:
                assert model is not None
                missing = model.unsatisfied(START_CONDITIONS, self.store)
                if missing:
                    self.forget(goal)
                    return Outcome(Feedback.PRECONDITION_FALSE,
                                   "false condition(s) at start: %s" % ", ".join(missing))
            if goal.cancelled.is_set():
                self.forget(goal)
                return Outcome(Feedback.FAILED, "cancelled before it started")
            if self.owns_effects:
                assert model is not None
                goal.applied_start = self.store.apply(model.change("at_start", self.store))
        except StoreError as e:
            self.forget(goal)
            return Outcome(Feedback.FAILED, "cannot apply the at-start effects: %s" % e)
        goal.started = True
        return Outcome(Feedback.ENABLED)

    def finish(self, goal: Goal, model: Optional[ActionModel], ok: bool,
               reason: str = "") -> Outcome:
        """End a started goal: SUCCEEDED after the at-end effects, or FAILED after undoing the
        at-start ones (when this interface owns the effects and rolls back)."""
        try:
            if ok and goal.cancelled.is_set():
                ok, reason = False, "cancelled"
            if ok and self.check_conditions and model is not None:
                missing = model.unsatisfied(END_CONDITIONS, self.store)
                if missing:
                    ok, reason = False, "false condition(s) at end: %s" % ", ".join(missing)
            if ok and self.owns_effects and model is not None:
                try:
                    self.store.apply(model.change("at_end", self.store))
                except StoreError as e:
                    ok, reason = False, "cannot apply the at-end effects: %s" % e
            if ok:
                return Outcome(Feedback.SUCCEEDED)
            undo = self.rollback(goal)
            return Outcome(Feedback.FAILED, reason + undo)
        finally:
            self.forget(goal)

    def rollback(self, goal: Goal) -> str:
        """Undo the goal's at-start effects (once); '' or a note on why it could not be done."""
        applied, goal.applied_start = goal.applied_start, None
        if not (self.owns_effects and self.rollback_on_failure and applied):
            return ""
        try:
            self.store.revert(applied)
        except StoreError as e:
            return " (its at-start effects could not be undone: %s)" % e
        return ""


def orphaned_start(start: Change, held_at_start: Iterable[Literal],
                   store: KnowledgeStore) -> Applied:
    """What is still visible in the store of the at-start effects of an action whose interface
    died before the action ended (kill -9 mid-drive): the interface cannot roll them back any
    more, and a goto's deleted robot_at(v, from) would leave the robot nowhere for good (every
    later problem fails). ``store.revert()`` of the result puts the robot back at its last known
    place.

    Exactly what the action's own start conditions prove it changed, nothing else: a delete of
    an atom they required true (robot_at(v, from)) that is false now, and an add of an atom
    they required false that is true now. An effect on an atom the conditions do not mention is
    left as it is (whether it held before the start is unknown). Fluents are not undone."""
    held = set(held_at_start)
    deleted = frozenset(a for a in start.deletes if (True, a) in held and a not in start.adds)
    added = frozenset(a for a in start.adds if (False, a) in held and a not in start.deletes)
    true = store.true_atoms(deleted | added)
    return Applied(added=frozenset(added & true), removed=frozenset(deleted - true))


def _bind(parameters: Sequence[Tuple[str, str]],
          operator_parameters: Optional[Sequence[str]]) -> Tuple[Dict[str, str], List[str]]:
    bindings = {key.lstrip("?"): value for key, value in parameters}
    missing = [p.lstrip("?") for p in operator_parameters or () if p.lstrip("?") not in bindings]
    return bindings, missing


class GroundActionModel(ActionModel):
    """A PDDL GroundAction on a StateStore, numeric conditions and effects included (the
    offline executor, which owns a State)."""

    def __init__(self, action: GroundAction, duration: Optional[float] = None) -> None:
        self.action = action
        self.duration = duration

    def unsatisfied(self, whens: Sequence[str], store: KnowledgeStore) -> List[str]:
        state = _state_of(store)
        out: List[str] = []
        for when in whens:
            out.extend(self.action.unsatisfied(when, state))
        return list(dict.fromkeys(out))

    def change(self, when: str, store: KnowledgeStore) -> Change:
        literals = self.action.effect_literals(when)
        fluents = {}
        for effect in self.action.effects[When(when)]:
            if isinstance(effect, NumericEffect):
                try:
                    fluents[effect.fluent.key] = effect.new_value(_state_of(store), self.duration)
                except UndefinedFluent as e:
                    raise StoreError("%s of %r reads %s, which is undefined"
                                     % (effect.to_pddl(), self.action, e)) from e
        return Change(adds=frozenset(a for add, a in literals if add),
                      deletes=frozenset(a for add, a in literals if not add), fluents=fluents)


def _state_of(store: KnowledgeStore) -> State:
    """The State behind a store (read whole: a GroundActionModel is for the offline executor)."""
    return store.state if isinstance(store, StateStore) else store._read(store.knowledge.state)
