"""The knowledge base: what is known now (instances, facts, function values), goals and metric.

Every update is checked against the domain before anything changes: known predicate or
function, arity, known objects of the right types. `apply_all` is all-or-nothing. Arguments come
as (key, value) pairs keyed by the predicate's parameter names (ROSPlan's KnowledgeItem.values);
all-empty keys mean positional. REMOVE with some parameters missing removes every match.
"""
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

from ..pddl import PddlError, State, atom_text, write_problem
from ..pddl.errors import did_you_mean
from ..pddl.model import And, Atom, Not
from ..pddl.parser import parse_expression

OPS = ("add_knowledge", "add_goal", "remove_knowledge", "remove_goal", "add_metric", "remove_metric")
KINDS = ("instance", "fact", "function", "expression", "inequality")
ASSIGN = ("assign", "increase", "decrease", "scale-up", "scale-down")


class KnowledgeError(ValueError):
    """An update or query the knowledge base cannot accept; nothing was changed."""


@dataclass
class Update:
    op: str                      # one of OPS
    kind: str = "fact"           # one of KINDS
    name: str = ""               # predicate or function (KnowledgeItem.attribute_name)
    values: List[Tuple[str, str]] = field(default_factory=list)
    instance_type: str = ""
    instance_name: str = ""
    is_negative: bool = False
    function_value: float = 0.0
    assign_op: str = "assign"
    optimization: str = ""       # metric direction
    expression: str = ""         # metric expression text


@dataclass
class Query:
    kind: str = "fact"
    name: str = ""
    values: List[Tuple[str, str]] = field(default_factory=list)
    is_negative: bool = False
    function_value: float = 0.0
    instance_name: str = ""
    instance_type: str = ""


class KnowledgeBase:
    def __init__(self, domain, problem=None):
        self.domain = domain
        self.problem_name = problem.name if problem else "%s_problem" % domain.name
        self.clear()
        if problem is not None:
            self.instances = dict(problem.objects)
            self.state = problem.init.copy()
            self._set_goal(problem.goal)
            self.metric = problem.metric

    def clear(self):
        """Forget everything but the domain (its constants stay)."""
        self.instances = dict(self.domain.constants)
        self.state = State()
        self.goals: List[Tuple[bool, tuple]] = []
        self.goal_extra = []    # goal parts that are not literals (or, comparisons), kept as given
        self.metric: Optional[Tuple[str, str]] = None

    def _set_goal(self, goal):
        parts = goal.parts if isinstance(goal, And) and type(goal) is And else [goal]
        for p in parts:
            if isinstance(p, Atom):
                self.goals.append((True, p.atom))
            elif isinstance(p, Not) and isinstance(p.part, Atom):
                self.goals.append((False, p.part.atom))
            elif isinstance(p, And) and type(p) is And:
                self._set_goal(p)
            else:
                self.goal_extra.append(p)

    # ------------------------------------------------------------ reading
    def goal(self):
        parts = [Atom(a[0], a[1:]) if pos else Not(Atom(a[0], a[1:])) for pos, a in self.goals]
        return And(parts + list(self.goal_extra))

    def facts(self, predicate=""):
        if predicate and predicate not in self.domain.predicates:
            raise KnowledgeError("unknown predicate '%s'%s" % (predicate, did_you_mean(predicate, self.domain.predicates)))
        return sorted(f for f in self.state.facts if not predicate or f[0] == predicate)

    def function_values(self, name=""):
        if name and name not in self.domain.functions:
            raise KnowledgeError("unknown function '%s'%s" % (name, did_you_mean(name, self.domain.functions)))
        return sorted((k, v) for k, v in self.state.fluents.items() if not name or k[0] == name)

    def instances_of(self, type_name=""):
        if type_name and type_name != "object" and type_name not in self.domain.types:
            raise KnowledgeError("unknown type '%s'%s" % (type_name, did_you_mean(type_name, self.domain.types)))
        return sorted(o for o, t in self.instances.items()
                      if not type_name or self.domain.is_subtype(t, type_name))

    def problem_text(self, name=None):
        return write_problem(self.domain, name or self.problem_name, self.instances, self.state,
                             self.goal(), self.metric)

    # ------------------------------------------------------------ updates
    def apply(self, update):
        """Apply one update, or raise KnowledgeError and change nothing."""
        self.apply_all([update])

    def apply_all(self, updates):
        """Apply every update in order, or none of them (KnowledgeError names the failing one)."""
        # an undo journal instead of a copy of the state: a small update to a large knowledge
        # base must not cost a copy of every fact
        self._journal = []
        try:
            for i, u in enumerate(updates):
                try:
                    self._apply(u)
                except KnowledgeError as e:
                    if len(updates) > 1:
                        raise KnowledgeError("update %d of %d: %s (no update applied)" % (i + 1, len(updates), e)) from e
                    raise
        except KnowledgeError:
            for undo in reversed(self._journal):
                undo()
            raise
        finally:
            self._journal = None

    # every change goes through these, so apply_all can undo it
    def _set_attr(self, obj, attr, value):
        old = getattr(obj, attr)
        self._journal.append(lambda: setattr(obj, attr, old))
        setattr(obj, attr, value)

    def _add_fact(self, atom):
        if atom not in self.state.facts:
            facts = self.state.facts
            facts.add(atom)
            self._journal.append(lambda: facts.discard(atom))

    def _discard_fact(self, atom):
        if atom in self.state.facts:
            facts = self.state.facts
            facts.discard(atom)
            self._journal.append(lambda: facts.add(atom))

    def _set_item(self, table, key, value):
        if key in table:
            old = table[key]
            self._journal.append(lambda: table.__setitem__(key, old))
        else:
            self._journal.append(lambda: table.pop(key, None))
        table[key] = value

    def _apply(self, u):
        if u.op not in OPS:
            raise KnowledgeError("unknown update type %r" % (u.op,))
        if u.kind not in KINDS:
            raise KnowledgeError("unknown knowledge type %r" % (u.kind,))
        if u.op in ("add_metric", "remove_metric"):
            return self._metric(u)
        if u.kind == "instance":
            return self._instance(u)
        if u.kind == "fact":
            return self._fact(u)
        if u.kind == "function":
            return self._function(u)
        raise KnowledgeError("%s updates are not supported (use FACT, FUNCTION or INSTANCE)" % u.kind)

    def _metric(self, u):
        if u.op == "remove_metric":
            self._set_attr(self, "metric", None)
            return
        direction = u.optimization.strip().lower()
        if direction not in ("minimize", "maximize"):
            raise KnowledgeError("metric optimization must be 'minimize' or 'maximize', got %r" % u.optimization)
        try:
            expr = parse_expression(u.expression, self.domain, self.instances, "<metric>")
        except PddlError as e:
            raise KnowledgeError("bad metric expression %r: %s" % (u.expression, e.message)) from e
        self._set_attr(self, "metric", (direction, expr.to_pddl()))

    def _instance(self, u):
        name, t = u.instance_name.strip().lower(), u.instance_type.strip().lower()
        if u.op in ("add_goal", "remove_goal"):
            raise KnowledgeError("an instance cannot be a goal")
        if u.op == "add_knowledge":
            if not name:
                raise KnowledgeError("instance_name is empty")
            if t != "object" and t not in self.domain.types:
                raise KnowledgeError("unknown type '%s' for instance '%s'%s"
                                     % (t, name, did_you_mean(t, self.domain.types)))
            if name in self.instances and self.instances[name] != t:
                raise KnowledgeError("instance '%s' already exists as a %s" % (name, self.instances[name]))
            self._set_item(self.instances, name, t)
            return
        # remove: by name, or every instance of the type; facts, values and goals naming it go too
        if name:
            if name not in self.instances:
                raise KnowledgeError("unknown instance '%s'%s" % (name, did_you_mean(name, self.instances)))
            if name in self.domain.constants:
                raise KnowledgeError("'%s' is a domain constant and cannot be removed" % name)
            doomed = {name}
        elif t:
            doomed = set(self.instances_of(t)) - set(self.domain.constants)
        else:
            raise KnowledgeError("removing an instance needs instance_name or instance_type")
        self._set_attr(self, "instances", {o: ty for o, ty in self.instances.items() if o not in doomed})
        self._set_attr(self.state, "facts", {f for f in self.state.facts if doomed.isdisjoint(f[1:])})
        self._set_attr(self.state, "fluents",
                       {k: v for k, v in self.state.fluents.items() if doomed.isdisjoint(k[1:])})
        self._set_attr(self, "goals", [(p, a) for p, a in self.goals if doomed.isdisjoint(a[1:])])

    def bind(self, name, signature, values, what, partial):
        """Ground arguments (None for a missing one when partial) from (key, value) pairs."""
        values = [(str(k).strip().lower(), str(v).strip().lower()) for k, v in values]
        params = [p for p, _ in signature]
        if values and all(k == "" for k, _ in values):
            if len(values) != len(params) and not partial:
                raise KnowledgeError("%s '%s' takes %d arguments, got %d" % (what, name, len(params), len(values)))
            if len(values) > len(params):
                raise KnowledgeError("%s '%s' takes %d arguments, got %d" % (what, name, len(params), len(values)))
            by_key = dict(zip(params, (v for _, v in values), strict=False))  # partial: trailing ones missing
        else:
            by_key = {}
            for k, v in values:
                if k not in params:
                    raise KnowledgeError("%s '%s' has no parameter '%s' (parameters: %s)"
                                         % (what, name, k, ", ".join(params) or "none"))
                if k in by_key:
                    raise KnowledgeError("parameter '%s' of %s '%s' given twice" % (k, what, name))
                by_key[k] = v
        args = []
        for p, t in signature:
            v = by_key.get(p)
            if v is None:
                if not partial:
                    raise KnowledgeError("%s '%s' is missing parameter '%s' (needs %s)"
                                         % (what, name, p, ", ".join(params)))
                args.append(None)
                continue
            if v not in self.instances:
                raise KnowledgeError("unknown object '%s' for parameter '%s' of %s '%s'%s"
                                     % (v, p, what, name, did_you_mean(v, self.instances)))
            if not self.domain.is_subtype(self.instances[v], t):
                raise KnowledgeError("object '%s' is a %s, but parameter '%s' of %s '%s' needs a %s"
                                     % (v, self.instances[v], p, what, name, t))
            args.append(v)
        return (name,) + tuple(args)

    def _lookup(self, table, name, what):
        name = name.strip().lower()
        if name not in table:
            raise KnowledgeError("unknown %s '%s'%s" % (what, name, did_you_mean(name, table)))
        return name, table[name]

    def _fact(self, u):
        name, sig = self._lookup(self.domain.predicates, u.name, "predicate")
        removing = u.op in ("remove_knowledge", "remove_goal")
        pattern = self.bind(name, sig, u.values, "predicate", partial=removing)
        if u.op == "add_knowledge":
            if u.is_negative:
                self._discard_fact(pattern)
            else:
                self._add_fact(pattern)
        elif u.op == "remove_knowledge":
            if None in pattern:
                self._set_attr(self.state, "facts", {f for f in self.state.facts if not _matches(pattern, f)})
            else:
                self._discard_fact(pattern)
        elif u.op == "add_goal":
            lit = (not u.is_negative, pattern)
            if lit not in self.goals:
                self._set_attr(self, "goals", self.goals + [lit])
        else:
            self._set_attr(self, "goals", [(p, a) for p, a in self.goals if not _matches(pattern, a)])

    def _function(self, u):
        name, sig = self._lookup(self.domain.functions, u.name, "function")
        if u.op in ("add_goal", "remove_goal"):
            raise KnowledgeError("function values cannot be goals here (only facts)")
        if u.op == "remove_knowledge":
            pattern = self.bind(name, sig, u.values, "function", partial=True)
            self._set_attr(self.state, "fluents",
                           {k: v for k, v in self.state.fluents.items() if not _matches(pattern, k)})
            return
        key = self.bind(name, sig, u.values, "function", partial=False)
        try:
            value = float(u.function_value)
        except (TypeError, ValueError) as err:
            raise KnowledgeError("function_value %r is not a number" % (u.function_value,)) from err
        if value != value or value in (float("inf"), float("-inf")):
            raise KnowledgeError("function_value must be finite, got %r" % value)
        op = u.assign_op
        if op not in ASSIGN:
            raise KnowledgeError("unknown assign operation %r" % (op,))
        if op != "assign":
            if key not in self.state.fluents:
                raise KnowledgeError("cannot %s %s: it has no value yet" % (op, atom_text(key)))
            old = self.state.fluents[key]
            if op == "scale-down" and value == 0:
                raise KnowledgeError("cannot scale-down %s by 0" % atom_text(key))
            value = {"increase": old + value, "decrease": old - value, "scale-up": old * value,
                     "scale-down": old / value if value else old}[op]
        self._set_item(self.state.fluents, key, value)

    # ------------------------------------------------------------ queries
    def query(self, items):
        """[(true?, why-not)] per item, in order; KnowledgeError for a malformed item."""
        out = []
        for q in items:
            if q.kind == "fact":
                name, sig = self._lookup(self.domain.predicates, q.name, "predicate")
                pattern = self.bind(name, sig, q.values, "predicate", partial=True)
                if None in pattern:
                    present = any(_matches(pattern, f) for f in self.state.facts if f[0] == name)
                else:
                    present = pattern in self.state.facts
                ok = present != bool(q.is_negative)
                out.append((ok, "" if ok else ("%s%s" % ("(not %s)" if q.is_negative else "%s",
                                                          "") % atom_text(tuple(a or "?" for a in pattern)))))
            elif q.kind == "function":
                name, sig = self._lookup(self.domain.functions, q.name, "function")
                key = self.bind(name, sig, q.values, "function", partial=False)
                value = self.state.fluents.get(key)
                ok = value is not None and abs(value - float(q.function_value)) <= 1e-9
                out.append((ok, "" if ok else "%s = %s, not %s" % (atom_text(key), value, q.function_value)))
            elif q.kind == "instance":
                name = q.instance_name.strip().lower()
                ok = name in self.instances and (not q.instance_type or
                                                 self.domain.is_subtype(self.instances[name], q.instance_type.lower()))
                out.append((ok, "" if ok else "no instance '%s'" % name))
            else:
                raise KnowledgeError("%s queries are not supported (use FACT, FUNCTION or INSTANCE)" % q.kind)
        return out

    def holds(self, condition):
        """Evaluate a ground pddl Condition (e.g. a GroundAction's) against the current state."""
        return condition.holds(self.state)


def _matches(pattern, atom):
    if len(pattern) != len(atom) or pattern[0] != atom[0]:
        return False
    return all(p is None or p == a for p, a in zip(pattern[1:], atom[1:], strict=True))
