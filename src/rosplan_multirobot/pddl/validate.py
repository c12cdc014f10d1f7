"""Temporal plan validation (PDDL 2.1 semantics, VAL-compatible on the domains in domains/).

A durative step is a start event and an end event. Events closer than epsilon / 10 form one
happening (as VAL does with `-t epsilon`): all its conditions are read in the state before it, and
no two of its events may interfere (one's effects touch what the other reads or writes). Over-all conditions must hold after
every happening strictly inside a step's interval; the goal must hold at the end.
"""
from dataclasses import dataclass
from enum import Enum
from functools import cached_property
from typing import Dict, List, Sequence, Set, Tuple, Union

from .grounding import GroundAction, GroundActionError, ground_action
from .model import Domain, Problem, When
from .state import AtomKey, State, atom_text, number_text

SAME_TIME = 1e-9


@dataclass(frozen=True)
class PlanStep:
    start: float
    name: str
    args: Tuple[str, ...]
    duration: float

    def text(self) -> str:
        return "%s: %s [%s]" % (number_text(round(self.start, 6)), atom_text((self.name,) + tuple(self.args)),
                                number_text(round(self.duration, 6)))


@dataclass
class ValidationResult:
    ok: bool
    reason: str
    final_state: State


class EventKind(Enum):
    """What a plan event is: a durative step's start or end, or an instantaneous step."""
    START = "start of"
    END = "end of"
    INSTANT = ""


@dataclass
class _Event:
    time: float
    kind: EventKind
    index: int
    step: PlanStep
    action: GroundAction

    @property
    def when(self) -> When:
        return When.AT_END if self.kind is EventKind.END else When.AT_START

    def describe(self) -> str:
        label = self.kind.value
        return ("%s step %d (%s)" % (label, self.index + 1, self.step.text())).strip()

    def reads(self) -> Tuple[Set[AtomKey], Set[AtomKey]]:
        lits = {a for _, a in self.action.condition_literals(self.when)}
        return lits, self.action.condition_fluents(self.when) | self.action.effect_reads(self.when)

    def writes(self) -> Tuple[Set[AtomKey], Set[AtomKey], Set[AtomKey]]:
        """(atoms changed, fluents changed, fluents changed only by increase/decrease)."""
        return ({a for _, a in self.action.effect_literals(self.when)},
                self.action.effect_fluents(self.when), self.action.additive_fluents(self.when))

    def adds(self) -> Set[AtomKey]:
        return {a for add, a in self.action.effect_literals(self.when) if add}

    def deletes(self) -> Set[AtomKey]:
        return {a for add, a in self.action.effect_literals(self.when) if not add}

    @cached_property
    def footprint(self) -> Tuple[Set[AtomKey], Set[AtomKey], Set[AtomKey], Set[AtomKey],
                                 Set[AtomKey], Set[AtomKey], Set[AtomKey]]:
        """(reads, fluents read, writes, fluents written, additive fluents, adds, deletes),
        computed once: a happening of n events compares n * (n - 1) / 2 pairs (100 robots
        ending their drives at the same time)."""
        (reads, fluents_read), (writes, fluents_written, additive) = self.reads(), self.writes()
        return (reads, fluents_read, writes, fluents_written, additive, self.adds(),
                self.deletes())


def _interfere(e1: _Event, e2: _Event) -> str:
    """The first atom or fluent through which two simultaneous events interfere, or ''."""
    r1, rf1, w1, wf1, add1, adds1, deletes1 = e1.footprint
    r2, rf2, w2, wf2, add2, adds2, deletes2 = e2.footprint
    clash = (w1 & r2) | (w2 & r1) | (adds1 & deletes2) | (adds2 & deletes1)
    if clash:
        return atom_text(sorted(clash)[0])
    # Two increase/decrease effects on one fluent commute; anything else on a shared fluent clashes.
    fclash = (wf1 & rf2) | (wf2 & rf1) | ((wf1 & wf2) - (add1 & add2))
    if fclash:
        return atom_text(sorted(fclash)[0])
    return ""


def validate_plan(domain: Domain, problem: Problem, steps: Sequence[PlanStep],
                  epsilon: float = 0.001) -> ValidationResult:
    state = problem.init.copy()

    def fail(reason: str) -> ValidationResult:
        return ValidationResult(False, reason, state)

    events = _events(domain, problem, steps)
    if isinstance(events, str):
        return fail(events)
    active: Dict[int, _Event] = {}
    merge = epsilon / 10.0
    i = 0
    while i < len(events):
        j = i + 1
        while j < len(events) and events[j].time - events[j - 1].time < merge:
            j += 1
        group = events[i:j]
        t = number_text(round(group[0].time, 6))
        # Simultaneous semantics: every condition is read in the state before the happening.
        why = (_false_condition(group, state, t) or _mutex(group, t, epsilon)
               or _apply(group, state, active, t))
        if why:
            return fail(why)
        i = j

    missing = problem.goal.unsatisfied(state)
    if missing:
        return fail("goal not reached at the end of the plan: %s" % ", ".join(missing))
    return ValidationResult(True, "plan valid (%d steps)" % len(steps), state)


def _events(domain: Domain, problem: Problem, steps: Sequence[PlanStep]) -> Union[List[_Event], str]:
    """The plan's happenings in time order (ends before starts at one time), or why a step
    cannot be one."""
    events: List[_Event] = []
    for i, step in enumerate(steps):
        try:
            action = ground_action(domain, problem, step.name, step.args)
        except GroundActionError as e:
            return "step %d (%s): %s" % (i + 1, step.text(), e)
        if step.start < -SAME_TIME:
            return "step %d (%s): negative start time" % (i + 1, step.text())
        if action.durative:
            if step.duration <= 0:
                return "step %d (%s): a durative action needs a positive duration" % (i + 1, step.text())
            events.append(_Event(step.start, EventKind.START, i, step, action))
            events.append(_Event(step.start + step.duration, EventKind.END, i, step, action))
        else:
            events.append(_Event(step.start, EventKind.INSTANT, i, step, action))
    events.sort(key=lambda e: (e.time, 0 if e.kind is EventKind.END else 1, e.index))
    return events


def _false_condition(group: Sequence[_Event], state: State, t: str) -> str:
    """The first condition of the happening `group` (at time text t) false in `state`, or ""."""
    for ev in group:
        if ev.kind is EventKind.START:
            why = ev.action.duration_ok(state, ev.step.duration)
            if why:
                return "%s at t=%s: %s" % (ev.describe(), t, why)
        false = ev.action.unsatisfied(ev.when, state, ev.step.duration)
        if false:
            return ("%s at t=%s: %s condition false: %s"
                    % (ev.describe(), t, ev.when.value.replace("_", " "), ", ".join(false)))
    return ""


def _mutex(group: Sequence[_Event], t: str, epsilon: float) -> str:
    """Two events of different steps in the happening that interfere, or ""."""
    for a, e1 in enumerate(group):
        for e2 in group[a + 1:]:
            what = _interfere(e1, e2) if e1.index != e2.index else ""
            if what:
                return ("mutex at t=%s: %s and %s interfere on %s (separate them by at least "
                        "epsilon=%s)" % (t, e1.describe(), e2.describe(), what, number_text(epsilon)))
    return ""


def _apply(group: Sequence[_Event], state: State, active: Dict[int, _Event], t: str) -> str:
    """Apply the happening to `state` and `active` (the durative steps running); an effect that
    fails, or a running step's over-all condition false after it, or ""."""
    # Non-interfering events commute, so applying them one by one is the simultaneous effect.
    for ev in group:
        try:
            ev.action.apply(ev.when, state, ev.step.duration)
        except GroundActionError as e:
            return "%s at t=%s: %s" % (ev.describe(), t, e)
        if ev.kind is EventKind.START:
            active[ev.index] = ev
        elif ev.kind is EventKind.END:
            active.pop(ev.index, None)
    for ev in active.values():
        false = ev.action.unsatisfied(When.OVER_ALL, state, ev.step.duration)
        if false:
            return ("over all condition of step %d (%s) false after t=%s: %s"
                    % (ev.index + 1, ev.step.text(), t, ", ".join(false)))
    return ""
