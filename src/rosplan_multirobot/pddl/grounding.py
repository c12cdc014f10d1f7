"""Ground actions: an operator with objects bound, ready to evaluate and apply on a State."""
from .errors import did_you_mean
from .model import TRUE, Add, Delete, NumericEffect, UndefinedFluent
from .state import atom_text


class GroundActionError(ValueError):
    """A ground action cannot be built (unknown name, wrong arity, wrong types) or applied."""


class GroundAction:
    def __init__(self, action, args):
        self.action = action
        self.name = action.name
        self.args = tuple(args)
        self.durative = action.durative
        binding = {"?" + p: a for (p, _), a in zip(action.parameters, self.args, strict=True)}
        self.conditions = {w: action.conditions.get(w, TRUE).ground(binding)
                           for w in ("at_start", "over_all", "at_end")}
        self.effects = {w: [e.ground(binding) for e in action.effects.get(w, [])]
                        for w in ("at_start", "at_end")}
        self.duration_constraints = [(op, e.ground(binding)) for op, e in action.duration_constraints]

    def __repr__(self):
        return "(%s)" % " ".join((self.name,) + self.args)

    def duration(self, state):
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

    def duration_ok(self, state, duration, tolerance=1e-4):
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

    def _when(self, when, kinds):
        if when not in kinds:
            raise GroundActionError("unknown time specifier %r (expected one of %s)" % (when, ", ".join(kinds)))

    def holds(self, when, state, duration=None):
        self._when(when, ("at_start", "over_all", "at_end"))
        return self.conditions[when].holds(state, duration)

    def unsatisfied(self, when, state, duration=None):
        self._when(when, ("at_start", "over_all", "at_end"))
        return self.conditions[when].unsatisfied(state, duration)

    def apply(self, when, state, duration=None):
        """Apply the at_start or at_end effect in place: numeric values are all computed from the
        state before the effect, then deletes, then adds, then the new values."""
        self._when(when, ("at_start", "at_end"))
        effects = self.effects[when]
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
            if type(e) is Delete:
                state.facts.discard(e.atom.atom)
        for e in effects:
            if type(e) is Add:
                state.facts.add(e.atom.atom)
        for key, value in values:
            state.fluents[key] = value

    def condition_literals(self, when):
        self._when(when, ("at_start", "over_all", "at_end"))
        return self.conditions[when].literals()

    def condition_fluents(self, when):
        self._when(when, ("at_start", "over_all", "at_end"))
        return self.conditions[when].fluents()

    def effect_literals(self, when):
        self._when(when, ("at_start", "at_end"))
        return {(type(e) is Add, e.atom.atom) for e in self.effects[when] if type(e) in (Add, Delete)}

    def effect_fluents(self, when):
        self._when(when, ("at_start", "at_end"))
        return {e.fluent.key for e in self.effects[when] if isinstance(e, NumericEffect)}

    def additive_fluents(self, when):
        """Fluents changed only by increase/decrease effects that do not read them otherwise."""
        self._when(when, ("at_start", "at_end"))
        additive, other = set(), set()
        for e in self.effects[when]:
            if isinstance(e, NumericEffect):
                if e.op in ("increase", "decrease") and e.fluent.key not in e.expr.fluents():
                    additive.add(e.fluent.key)
                else:
                    other.add(e.fluent.key)
        return additive - other

    def effect_reads(self, when):
        """Fluents the numeric effects read (for interference checks)."""
        out = set()
        for e in self.effects[when]:
            if isinstance(e, NumericEffect):
                out |= e.expr.fluents()
                if e.op not in ("assign", "increase", "decrease"):
                    out.add(e.fluent.key)
        return out


def ground_action(domain, problem, name, args):
    """Bind an operator of domain to objects of problem; GroundActionError (a ValueError) says why not."""
    key = str(name).lower()
    if key not in domain.actions:
        raise GroundActionError("unknown action '%s'%s" % (name, did_you_mean(key, domain.actions)))
    action = domain.actions[key]
    args = tuple(str(a).lower() for a in args)
    if len(args) != len(action.parameters):
        raise GroundActionError("action '%s' takes %d arguments (%s), got %d: %s"
                                % (key, len(action.parameters),
                                   " ".join("?" + p for p, _ in action.parameters), len(args),
                                   atom_text((key,) + args)))
    objects = problem.objects
    for (param, ptype), arg in zip(action.parameters, args, strict=True):
        if arg not in objects:
            raise GroundActionError("%s: unknown object '%s'%s"
                                    % (atom_text((key,) + args), arg, did_you_mean(arg, objects)))
        if not domain.is_subtype(objects[arg], ptype):
            raise GroundActionError("%s: '%s' is a %s, but ?%s needs a %s"
                                    % (atom_text((key,) + args), arg, objects[arg], param, ptype))
    return GroundAction(action, args)
