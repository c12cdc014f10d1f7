"""Ground actions: an operator with objects bound, ready to evaluate and apply on a State."""
from typing import Dict, Iterable, List, Mapping, Optional, Protocol, Sequence, Set, Tuple

from .errors import did_you_mean
from .model import (
    CONDITION_WHENS,
    EFFECT_WHENS,
    TRUE,
    Action,
    Add,
    AssignOp,
    AtomEffect,
    Condition,
    Delete,
    Domain,
    Effect,
    Expr,
    Literal,
    NumericEffect,
    UndefinedFluent,
    When,
)
from .state import AtomKey, State, atom_text


class HasObjects(Protocol):
    """What grounding needs of a problem: its objects and their types (a Problem, or a dispatcher's
    view of the plan's objects)."""

    @property
    def objects(self) -> Mapping[str, str]: ...


class GroundActionError(ValueError):
    """A ground action cannot be built (unknown name, wrong arity, wrong types) or applied."""


def _when(when: str, allowed: Sequence[When]) -> When:
    """The time specifier `when` names (a When or its text), if it is one of `allowed`."""
    for w in allowed:
        if when == w:
            return w
    raise GroundActionError("unknown time specifier %r (expected one of %s)"
                            % (when, ", ".join(w.value for w in allowed)))


class GroundAction:
    def __init__(self, action: Action, args: Iterable[str]) -> None:
        self.action = action
        self.name = action.name
        self.args: Tuple[str, ...] = tuple(args)
        self.durative = action.durative
        binding = {"?" + p: a for (p, _), a in zip(action.parameters, self.args, strict=True)}
        self.conditions: Dict[When, Condition] = {
            w: action.conditions.get(w, TRUE).ground(binding) for w in CONDITION_WHENS}
        self.effects: Dict[When, List[Effect]] = {
            w: [e.ground(binding) for e in action.effects.get(w, [])] for w in EFFECT_WHENS}
        self.duration_constraints: List[Tuple[str, Expr]] = [
            (op, e.ground(binding)) for op, e in action.duration_constraints]

    def __repr__(self) -> str:
        return "(%s)" % " ".join((self.name,) + self.args)

    def duration(self, state: State) -> float:
        """The duration `(= ?duration expr)` gives; for inequalities the lower bound if any, else the
        upper; 0 for instantaneous actions. Raises GroundActionError if it reads an undefined fluent."""
        if not self.durative:
            return 0.0
        try:
            by_op = {op: e.value(state) for op, e in self.duration_constraints}
        except UndefinedFluent as e:
            raise GroundActionError("duration of %r reads %s, which is undefined" % (self, e)) from e
        for op in ("=", ">=", "<="):
            if op in by_op:
                value = float(by_op[op])
                if value < 0:
                    raise GroundActionError("duration of %r is %g: a duration cannot be negative" % (self, value))
                return value
        return 0.0

    def duration_ok(self, state: State, duration: float, tolerance: float = 1e-4) -> str:
        """'' if duration satisfies the duration constraints in state, else why not."""
        if not self.durative:
            return ""
        if duration < 0:
            return "duration %g is negative" % duration
        for op, expr in self.duration_constraints:
            try:
                bound = expr.value(state)
            except UndefinedFluent as e:
                return "its duration reads %s, which is undefined" % e
            if (op == "=" and abs(duration - bound) > tolerance) or \
                    (op == "<=" and duration > bound + tolerance) or \
                    (op == ">=" and duration < bound - tolerance):
                return "duration %g violates (%s ?duration %s) = %g" % (duration, op, expr.to_pddl(), bound)
        return ""

    def holds(self, when: str, state: State, duration: Optional[float] = None) -> bool:
        return self.conditions[_when(when, CONDITION_WHENS)].holds(state, duration)

    def unsatisfied(self, when: str, state: State, duration: Optional[float] = None) -> List[str]:
        return self.conditions[_when(when, CONDITION_WHENS)].unsatisfied(state, duration)

    def apply(self, when: str, state: State, duration: Optional[float] = None) -> None:
        """Apply the at_start or at_end effect in place: numeric values are all computed from the
        state before the effect, then deletes, then adds, then the new values."""
        effects = self.effects[_when(when, EFFECT_WHENS)]
        if duration is None:
            duration = self.duration(state)
        values = []
        for e in effects:
            if isinstance(e, NumericEffect):
                try:
                    values.append((e.fluent.key, e.new_value(state, duration)))
                except UndefinedFluent as u:
                    raise GroundActionError("%s of %r reads %s, which is undefined"
                                            % (e.to_pddl(), self, u)) from u
        for e in effects:
            if isinstance(e, Delete):
                state.facts.discard(e.atom.atom)
        for e in effects:
            if isinstance(e, Add):
                state.facts.add(e.atom.atom)
        for key, value in values:
            state.fluents[key] = value

    def condition_literals(self, when: str) -> Set[Literal]:
        return self.conditions[_when(when, CONDITION_WHENS)].literals()

    def condition_fluents(self, when: str) -> Set[AtomKey]:
        return self.conditions[_when(when, CONDITION_WHENS)].fluents()

    def effect_literals(self, when: str) -> Set[Literal]:
        return {e.literal() for e in self.effects[_when(when, EFFECT_WHENS)] if isinstance(e, AtomEffect)}

    def effect_fluents(self, when: str) -> Set[AtomKey]:
        return {e.fluent.key for e in self.effects[_when(when, EFFECT_WHENS)] if isinstance(e, NumericEffect)}

    def additive_fluents(self, when: str) -> Set[AtomKey]:
        """Fluents changed only by increase/decrease effects that do not read them otherwise."""
        additive: Set[AtomKey] = set()
        other: Set[AtomKey] = set()
        for e in self.effects[_when(when, EFFECT_WHENS)]:
            if isinstance(e, NumericEffect):
                if e.op in (AssignOp.INCREASE, AssignOp.DECREASE) and e.fluent.key not in e.expr.fluents():
                    additive.add(e.fluent.key)
                else:
                    other.add(e.fluent.key)
        return additive - other

    def effect_reads(self, when: str) -> Set[AtomKey]:
        """Fluents the numeric effects read (for interference checks)."""
        out: Set[AtomKey] = set()
        for e in self.effects[_when(when, EFFECT_WHENS)]:
            if isinstance(e, NumericEffect):
                out |= e.expr.fluents()
                if e.op not in (AssignOp.ASSIGN, AssignOp.INCREASE, AssignOp.DECREASE):
                    out.add(e.fluent.key)
        return out


def ground_action(domain: Domain, problem: HasObjects, name: str, args: Iterable[str]) -> GroundAction:
    """Bind an operator of domain to objects of problem; GroundActionError (a ValueError) says why not."""
    key = str(name).lower()
    if key not in domain.actions:
        raise GroundActionError("unknown action '%s'%s" % (name, did_you_mean(key, domain.actions)))
    action = domain.actions[key]
    bound = tuple(str(a).lower() for a in args)
    if len(bound) != len(action.parameters):
        raise GroundActionError("action '%s' takes %d arguments (%s), got %d: %s"
                                % (key, len(action.parameters),
                                   " ".join("?" + p for p, _ in action.parameters), len(bound),
                                   atom_text((key,) + bound)))
    objects = problem.objects
    for (param, ptype), arg in zip(action.parameters, bound, strict=True):
        if arg not in objects:
            raise GroundActionError("%s: unknown object '%s'%s"
                                    % (atom_text((key,) + bound), arg, did_you_mean(arg, objects)))
        if not domain.is_subtype(objects[arg], ptype):
            raise GroundActionError("%s: '%s' is a %s, but ?%s needs a %s"
                                    % (atom_text((key,) + bound), arg, objects[arg], param, ptype))
    return GroundAction(action, bound)
