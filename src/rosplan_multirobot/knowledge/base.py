"""The knowledge base: what is known now (instances, facts, function values), goals and metric.

Every update is checked against the domain before anything changes: known predicate or
function, arity, known objects of the right types, PDDL-safe instance names, finite values.
`apply_all` is all-or-nothing: each call keeps its own undo journal and holds the knowledge
base's lock, so concurrent callers (rospy serves each service call on its own thread) are
serialised and a refused call leaves nothing behind.

Arguments come as (key, value) pairs (ROSPlan's KnowledgeItem.values). When every key names a
parameter of the predicate or function they bind by name, in any order; otherwise (all-empty
keys, or keys that are not parameter names, as upstream's action interfaces write) they bind by
position, the count and each object's type still checked; when no key at all names a parameter
(a likely typo or another domain's labels; upstream's "TODO THE LABEL" aside) the knowledge
base's `warn` hook is told (the node logs it, rate limited). REMOVE with trailing parameters
missing removes every match.

Removing an instance removes the facts, function values and goal literals that name it; an
instance the metric or a non-literal goal part names is refused (remove or change those first),
so nothing left behind refers to an object that no longer exists.
"""
import math
import threading
from dataclasses import dataclass, field
from enum import Enum
from typing import (
    Any,
    Callable,
    Dict,
    FrozenSet,
    Iterable,
    List,
    Mapping,
    MutableMapping,
    Optional,
    Sequence,
    Set,
    Tuple,
    Type,
    TypeVar,
    Union,
    cast,
)

from ..pddl import Domain, PddlError, Problem, State, atom_text, write_problem
from ..pddl.errors import clip, did_you_mean
from ..pddl.model import (
    And,
    AssignOp,
    Atom,
    BinOp,
    Compare,
    Condition,
    Equals,
    Expr,
    FluentExpr,
    Imply,
    Junction,
    Neg,
    Not,
    Optimization,
    Signature,
)
from ..pddl.parser import NAME_RE, parse_expression
from ..pddl.state import AtomKey

# The longest instance name accepted: longer ones are refused, not copied into problems and logs.
MAX_NAME_LENGTH = 200
# The key upstream's ActionInterfaceManager writes for every value ("TODO THE LABEL", lowered):
# a known convention for positional values, so it is read by position without a warning.
UPSTREAM_LABEL = "todo the label"


class UpdateOp(str, Enum):
    """What an update does (ROSPlan's KnowledgeUpdateService update_type)."""
    ADD_KNOWLEDGE = "add_knowledge"
    ADD_GOAL = "add_goal"
    REMOVE_KNOWLEDGE = "remove_knowledge"
    REMOVE_GOAL = "remove_goal"
    ADD_METRIC = "add_metric"
    REMOVE_METRIC = "remove_metric"


class KnowledgeKind(str, Enum):
    """What an update or query is about (ROSPlan's KnowledgeItem knowledge_type)."""
    INSTANCE = "instance"
    FACT = "fact"
    FUNCTION = "function"
    EXPRESSION = "expression"
    INEQUALITY = "inequality"


OPS = tuple(o.value for o in UpdateOp)
KINDS = tuple(k.value for k in KnowledgeKind)
ASSIGN = tuple(a.value for a in AssignOp)


class KnowledgeError(ValueError):
    """An update or query the knowledge base cannot accept; nothing was changed."""


# A ground atom with None for each argument left open: what REMOVE and queries match.
Pattern = Tuple[Optional[str], ...]
# A goal literal: (positive?, atom).
GoalLiteral = Tuple[bool, AtomKey]


@dataclass
class Update:
    """One change to the knowledge base. The enum fields also accept their text ('add_knowledge'):
    apply_all checks every field, as it does for a message's."""
    op: Union[UpdateOp, str]
    kind: Union[KnowledgeKind, str] = KnowledgeKind.FACT
    name: str = ""               # predicate or function (KnowledgeItem.attribute_name)
    values: List[Tuple[str, str]] = field(default_factory=list)
    instance_type: str = ""
    instance_name: str = ""
    is_negative: bool = False
    function_value: float = 0.0
    assign_op: Union[AssignOp, str] = AssignOp.ASSIGN
    optimization: Union[Optimization, str] = ""   # metric direction; "" unless op is ADD_METRIC
    expression: str = ""         # metric expression text


@dataclass
class Query:
    """One question to the knowledge base: does a fact hold, has a function this value, is there
    an instance."""
    kind: Union[KnowledgeKind, str] = KnowledgeKind.FACT
    name: str = ""
    values: List[Tuple[str, str]] = field(default_factory=list)
    is_negative: bool = False
    function_value: float = 0.0
    instance_name: str = ""
    instance_type: str = ""


def fact_update(op: UpdateOp, atom: AtomKey, keys: Sequence[str] = ()) -> Update:
    """Update of one ground fact, its values keyed by the predicate's parameter names (by
    position when `keys` does not name every argument)."""
    return Update(op=op, kind=KnowledgeKind.FACT, name=atom[0], values=keyed_values(atom[1:], keys))


def function_update(key: AtomKey, value: float, keys: Sequence[str] = ()) -> Update:
    """Update that assigns `value` to one ground function."""
    return Update(op=UpdateOp.ADD_KNOWLEDGE, kind=KnowledgeKind.FUNCTION, name=key[0],
                  values=keyed_values(key[1:], keys), function_value=value)


def keyed_values(args: Sequence[str], keys: Sequence[str]) -> List[Tuple[str, str]]:
    """(key, value) pairs of a ground atom's arguments: the parameter names when there is one
    per argument, else empty keys (bound by position)."""
    names = list(keys) if len(keys) == len(args) else [""] * len(args)
    return list(zip(names, args, strict=True))


E = TypeVar("E", bound=Enum)


def _enum(kind: Type[E], value: object, what: str) -> E:
    try:
        return kind(value)
    except ValueError as e:
        raise KnowledgeError("unknown %s %s" % (what, clip(repr(value)))) from e


class _Journal:
    """The undo records of one apply_all call: every change goes through it, so the call can be
    rolled back exactly. One per call, never shared between calls."""

    def __init__(self) -> None:
        self.undo: List[Callable[[], None]] = []

    def set_attr(self, obj: object, attr: str, value: object) -> None:
        old = getattr(obj, attr)
        self.undo.append(lambda: setattr(obj, attr, old))
        setattr(obj, attr, value)

    def add(self, items: Set[AtomKey], item: AtomKey) -> None:
        if item not in items:
            items.add(item)
            self.undo.append(lambda: items.discard(item))

    def discard(self, items: Set[AtomKey], item: AtomKey) -> None:
        if item in items:
            items.discard(item)
            self.undo.append(lambda: items.add(item))

    def set_item(self, table: MutableMapping[Any, Any], key: object, value: object) -> None:
        if key in table:
            old = table[key]
            self.undo.append(lambda: table.__setitem__(key, old))
        else:
            self.undo.append(lambda: table.pop(key, None))
        table[key] = value

    def pop_item(self, table: MutableMapping[Any, Any], key: object) -> None:
        old = table.pop(key)
        self.undo.append(lambda: table.__setitem__(key, old))

    def rollback(self) -> None:
        for undo in reversed(self.undo):
            undo()
        self.undo = []


def mentioned_objects(node: object) -> Set[str]:
    """The object names a ground condition or numeric expression mentions."""
    out: Set[str] = set()
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, Atom):
            out.update(n.args)
        elif isinstance(n, FluentExpr):
            out.update(n.args)
        elif isinstance(n, Equals):
            out.update((n.a, n.b))
        elif isinstance(n, Not):
            stack.append(n.part)
        elif isinstance(n, Junction):     # And, Or
            stack.extend(n.parts)
        elif isinstance(n, (Imply, BinOp)):
            stack.extend((n.a, n.b))
        elif isinstance(n, Neg):
            stack.append(n.a)
        elif isinstance(n, Compare):
            stack.extend((n.lhs, n.rhs))
    return {o for o in out if not o.startswith("?")}


class KnowledgeBase:
    """Instances, facts, function values, goals and metric of one domain, checked and changed
    atomically (see the module's docstring)."""
    instances: Dict[str, str]
    current: State                # the facts and values now (change them through apply_all only)
    goals: List[GoalLiteral]
    goal_extra: List[Condition]   # goal parts that are not literals (or, comparisons), kept as given
    _goal_extra_objects: FrozenSet[str]
    _metric_spec: Optional[Tuple[Optimization, str]]
    _metric_objects: FrozenSet[str]

    def __init__(self, domain: Domain, problem: Optional[Problem] = None) -> None:
        self.domain = domain
        # told (text) when values are read on a guess: keys of which none names a parameter
        # (upstream's placeholder label aside); the node logs it, rate limited
        self.warn: Callable[[str], None] = lambda text: None
        self.problem_name = problem.name if problem else "%s_problem" % domain.name
        # Held by every update and query; the ROS node holds it around each service call.
        self.lock = threading.RLock()
        # predicate -> whether a sensing action establishes it (upstream's is_sensed): about the
        # domain, so kept by clear()
        self.sensed: Dict[str, bool] = {}
        self.clear()
        if problem is not None:
            self.instances = dict(problem.objects)
            self.current = problem.init.copy()
            for atom in problem.init_order:
                self._note_fact(atom)
            self._set_goal(problem.goal)
            self._metric_spec = problem.metric
            self._metric_objects = self._objects_of_metric(problem.metric)

    def clear(self) -> None:
        """Forget everything but the domain (its constants stay)."""
        with self.lock:
            self.instances = dict(self.domain.constants)
            self.current = State()
            # fact -> when it was added: facts() answers in that order, as upstream's list of
            # facts does (entries of facts since removed are dropped now and then: _note_fact)
            self._fact_order: Dict[AtomKey, int] = {}
            self._fact_seq = 0
            self.goals = []
            self.goal_extra = []
            self._goal_extra_objects = frozenset()
            self._metric_spec = None
            self._metric_objects = frozenset()
            # groups of ground facts of which exactly one holds (upstream's one-of constraints,
            # for contingent planners; the PDDL problem this base writes does not use them)
            self.one_of: List[Tuple[AtomKey, ...]] = []

    def set_sensed(self, predicate: str, value: bool) -> None:
        """Mark `predicate` as sensed or not; KnowledgeError for one the domain lacks."""
        with self.lock:
            name, _ = self._lookup(self.domain.predicates, predicate, "predicate")
            self.sensed[name] = bool(value)

    def is_sensed(self, predicate: str) -> bool:
        return self.sensed.get(str(predicate).strip().lower(), False)

    def add_one_of(self, items: List[Query]) -> int:
        """Record that exactly one of these ground facts holds; how many hold now (more than
        one: the caller warns, as upstream does). Nothing is recorded when an item is not a
        ground fact of the domain (KnowledgeError)."""
        with self.lock:
            atoms = []
            for q in items:
                kind = _enum(KnowledgeKind, q.kind, "knowledge type")
                if kind is not KnowledgeKind.FACT:
                    raise KnowledgeError("a one-of constraint holds facts only, got %s"
                                         % kind.value)
                name, sig = self._lookup(self.domain.predicates, q.name, "predicate")
                atoms.append(_ground(self.bind(name, sig, q.values, "predicate", partial=False)))
            if not atoms:
                raise KnowledgeError("a one-of constraint needs at least one fact")
            self.one_of.append(tuple(atoms))
            return sum(a in self.current.facts for a in atoms)

    def _set_goal(self, goal: Condition) -> None:
        parts: List[Condition] = [goal]
        while parts:
            p = parts.pop(0)
            if isinstance(p, And):
                parts[:0] = p.parts
            elif isinstance(p, Atom):
                self.goals.append((True, p.atom))
            elif isinstance(p, Not) and isinstance(p.part, Atom):
                self.goals.append((False, p.part.atom))
            else:
                self.goal_extra.append(p)
        self._goal_extra_objects = frozenset(o for p in self.goal_extra for o in mentioned_objects(p))

    def _objects_of_metric(self, metric: Optional[Tuple[str, str]]) -> FrozenSet[str]:
        if not metric:
            return frozenset()
        return frozenset(mentioned_objects(parse_expression(metric[1], self.domain, self.instances)))

    # ------------------------------------------------------------ reading
    def state(self) -> State:
        """A copy of the facts and function values now."""
        with self.lock:
            return self.current.copy()

    def literals_hold(self, literals: Sequence[GoalLiteral]) -> List[bool]:
        """Whether each (positive, atom) literal holds now, in order."""
        with self.lock:
            return [(atom in self.current.facts) == positive for positive, atom in literals]

    def metric(self) -> Optional[Tuple[str, str]]:
        """(direction, expression text) of the metric, or None."""
        with self.lock:
            return self._metric_spec

    def goal(self) -> And:
        with self.lock:
            parts: List[Condition] = [Atom(a[0], a[1:]) if pos else Not(Atom(a[0], a[1:])) for pos, a in self.goals]
            return And(parts + list(self.goal_extra))

    def goal_literals(self, predicate: str = "") -> List[GoalLiteral]:
        with self.lock:
            return [(p, a) for p, a in self.goals if not predicate or a[0] == predicate]

    def facts(self, predicate: str = "") -> List[AtomKey]:
        with self.lock:
            if predicate and predicate not in self.domain.predicates:
                raise KnowledgeError("unknown predicate '%s'%s"
                                     % (clip(predicate), did_you_mean(predicate, self.domain.predicates)))
            # in the order added (facts of unknown age, if any, after them by name)
            order, last = self._fact_order, self._fact_seq + 1
            return sorted((f for f in self.current.facts if not predicate or f[0] == predicate),
                          key=lambda f: (order.get(f, last), f))

    def _note_fact(self, atom: AtomKey) -> None:
        """Record that `atom` is added now (when it is not already true: a fact added again
        keeps its place, as upstream's does)."""
        if atom in self.current.facts and atom in self._fact_order:
            return
        self._fact_seq += 1
        self._fact_order[atom] = self._fact_seq
        if len(self._fact_order) > 2 * len(self.current.facts) + 1024:
            self._fact_order = {f: n for f, n in self._fact_order.items() if f in self.current.facts}

    def function_values(self, name: str = "") -> List[Tuple[AtomKey, float]]:
        with self.lock:
            if name and name not in self.domain.functions:
                raise KnowledgeError("unknown function '%s'%s"
                                     % (clip(name), did_you_mean(name, self.domain.functions)))
            return sorted((k, v) for k, v in self.current.fluents.items() if not name or k[0] == name)

    def instances_of(self, type_name: str = "", include_subtypes: bool = True,
                     include_constants: bool = True) -> List[str]:
        """The instances of a type (every one when empty), as upstream's state/instances answers:
        its subtypes' too with include_subtypes, the domain's constants with include_constants."""
        with self.lock:
            if type_name and type_name != "object" and type_name not in self.domain.types:
                raise KnowledgeError("unknown type '%s'%s"
                                     % (clip(type_name), did_you_mean(type_name, self.domain.types)))
            # in the order they were declared or added
            return [o for o, t in self.instances.items()
                    if (not type_name or self.domain.is_subtype(t, type_name))
                    and (include_constants or o not in self.domain.constants)
                    and (not type_name or include_subtypes or t == type_name)]

    def metric_expression(self) -> Optional[Tuple[Optimization, Expr]]:
        """(direction, parsed expression) of the metric, or None."""
        with self.lock:
            if not self._metric_spec:
                return None
            return self._metric_spec[0], parse_expression(self._metric_spec[1], self.domain, self.instances)

    def problem_text(self, name: Optional[str] = None) -> str:
        with self.lock:
            return write_problem(self.domain, name or self.problem_name, self.instances, self.current,
                                 self.goal(), self._metric_spec)

    # ------------------------------------------------------------ updates
    def apply(self, update: Update) -> None:
        """Apply one update, or raise KnowledgeError and change nothing."""
        self.apply_all([update])

    def apply_all(self, updates: Sequence[Update]) -> None:
        """Apply every update in order, or none of them (KnowledgeError names the failing one)."""
        with self.lock:
            # an undo journal instead of a copy of the state: a small update to a large knowledge
            # base must not cost a copy of every fact
            journal = _Journal()
            # instances removed so far: the facts, values and goals naming them are dropped in
            # one pass at the end, not one pass per removal. Until then nothing can name them
            # (every update checks its objects exist), unless an instance of that name is added
            # again: then the pass runs first.
            removed: Set[str] = set()
            try:
                for i, u in enumerate(updates):
                    try:
                        if removed and _adds_instance(u, removed):
                            self._purge(removed, journal)
                            removed = set()
                        self._apply(u, journal, removed)
                    except KnowledgeError as e:
                        if len(updates) > 1:
                            raise KnowledgeError("update %d of %d: %s (no update applied)"
                                                 % (i + 1, len(updates), e)) from e
                        raise
                if removed:
                    self._purge(removed, journal)
            except BaseException:
                journal.rollback()
                raise

    def _apply(self, u: Update, journal: _Journal, removed: Set[str]) -> None:
        op = _enum(UpdateOp, u.op, "update type")
        kind = _enum(KnowledgeKind, u.kind, "knowledge type")
        if op in (UpdateOp.ADD_METRIC, UpdateOp.REMOVE_METRIC):
            return self._metric(u, op, journal)
        if kind is KnowledgeKind.INSTANCE:
            return self._instance(u, op, journal, removed)
        if kind is KnowledgeKind.FACT:
            return self._fact(u, op, journal)
        if kind is KnowledgeKind.FUNCTION:
            return self._function(u, op, journal)
        raise KnowledgeError("%s updates are not supported (use FACT, FUNCTION or INSTANCE)" % kind.value)

    def _metric(self, u: Update, op: UpdateOp, journal: _Journal) -> None:
        if op is UpdateOp.REMOVE_METRIC:
            journal.set_attr(self, "_metric_spec", None)
            journal.set_attr(self, "_metric_objects", frozenset())
            return
        try:
            direction = Optimization(str(u.optimization).strip().lower())
        except ValueError as e:
            raise KnowledgeError("metric optimization must be 'minimize' or 'maximize', got %s"
                                 % clip(repr(u.optimization))) from e
        try:
            expr = parse_expression(u.expression, self.domain, self.instances, "<metric>")
        except PddlError as e:
            raise KnowledgeError("bad metric expression %s: %s" % (clip(repr(u.expression)), e.message)) from e
        journal.set_attr(self, "_metric_spec", (direction, expr.to_pddl()))
        journal.set_attr(self, "_metric_objects", frozenset(mentioned_objects(expr)))

    def _instance(self, u: Update, op: UpdateOp, journal: _Journal, removed: Set[str]) -> None:
        name, t = str(u.instance_name).strip().lower(), str(u.instance_type).strip().lower()
        if op in (UpdateOp.ADD_GOAL, UpdateOp.REMOVE_GOAL):
            raise KnowledgeError("an instance cannot be a goal")
        if op is UpdateOp.ADD_KNOWLEDGE:
            check_name(name, "instance_name")
            if t != "object" and t not in self.domain.types:
                raise KnowledgeError("unknown type '%s' for instance '%s'%s"
                                     % (clip(t), name, did_you_mean(t, self.domain.types)))
            if name in self.instances and self.instances[name] != t:
                raise KnowledgeError("instance '%s' already exists as a %s" % (name, self.instances[name]))
            journal.set_item(self.instances, name, t)
            return
        # remove: by name, or every instance of the type
        if name:
            if name not in self.instances:
                raise KnowledgeError("unknown instance '%s'%s" % (clip(name), did_you_mean(name, self.instances)))
            if name in self.domain.constants:
                raise KnowledgeError("'%s' is a domain constant and cannot be removed" % name)
            doomed = [name]
        elif t:
            doomed = [o for o in self.instances_of(t) if o not in self.domain.constants]
        else:
            raise KnowledgeError("removing an instance needs instance_name or instance_type")
        for o in doomed:
            if o in self._metric_objects and self._metric_spec is not None:
                raise KnowledgeError("instance '%s' is used by the metric (%s %s): remove or change the "
                                     "metric first" % (o, self._metric_spec[0], clip(self._metric_spec[1])))
            if o in self._goal_extra_objects:
                raise KnowledgeError("instance '%s' is used by a goal condition that is not a literal: "
                                     "it cannot be removed while that goal stands" % o)
        for o in doomed:
            journal.pop_item(self.instances, o)
        removed.update(doomed)

    def _purge(self, doomed: Set[str], journal: _Journal) -> None:
        """Drop the facts, function values and goal literals that name a removed instance."""
        def keep(atom: Pattern) -> bool:
            return doomed.isdisjoint(atom[1:])
        if any(not keep(f) for f in self.current.facts):
            journal.set_attr(self.current, "facts", {f for f in self.current.facts if keep(f)})
        if any(not keep(k) for k in self.current.fluents):
            journal.set_attr(self.current, "fluents", {k: v for k, v in self.current.fluents.items() if keep(k)})
        if any(not keep(a) for _, a in self.goals):
            journal.set_attr(self, "goals", [(p, a) for p, a in self.goals if keep(a)])

    def bind(self, name: str, signature: Signature, pairs: Iterable[Tuple[str, str]],
             what: str, partial: bool) -> Pattern:
        """Ground arguments (None for a missing one when partial) from (key, value) pairs."""
        values = [(str(k).strip().lower(), str(v).strip().lower()) for k, v in pairs]
        params = [p for p, _ in signature]
        keys = [k for k, _ in values]
        if values and all(k in params for k in keys):
            by_key: Dict[str, str] = {}
            for k, v in values:
                if k in by_key:
                    raise KnowledgeError("parameter '%s' of %s '%s' given twice" % (k, what, name))
                by_key[k] = v
        elif values:
            # by position: empty keys, or keys that are not parameter names (upstream's labels)
            strangers = sorted({k for k in keys if k and k not in params})
            why = (" (key%s %s name%s no parameter of it, so the values are read by position)"
                   % ("s" if len(strangers) > 1 else "", ", ".join("'%s'" % clip(k, 40) for k in strangers[:3]),
                      "" if len(strangers) > 1 else "s") if strangers else "")
            if len(values) > len(params) or (len(values) < len(params) and not partial):
                raise KnowledgeError("%s '%s' takes %d argument%s, got %d%s"
                                     % (what, name, len(params), "" if len(params) == 1 else "s",
                                        len(values), why))
            if all(keys) and not any(k in params for k in keys) and set(keys) != {UPSTREAM_LABEL}:
                self.warn("%s '%s': no key of %s names a parameter of it (%s): the values are "
                          "read by position" % (what, name, ", ".join("'%s'" % clip(k, 40)
                                                                     for k in keys[:4]),
                                                ", ".join(params)))
            for i, k in enumerate(keys):
                if k in params and params.index(k) != i:
                    raise KnowledgeError("value %d of %s '%s' is keyed '%s', which is parameter %d: read by "
                                         "position (some keys are not parameter names), that is ambiguous"
                                         % (i + 1, what, name, k, params.index(k) + 1))
            by_key = dict(zip(params, (v for _, v in values), strict=False))  # partial: trailing ones missing
        else:
            by_key = {}
        args: List[Optional[str]] = []
        for p, t in signature:
            given = by_key.get(p)
            if given is None:
                if not partial:
                    raise KnowledgeError("%s '%s' is missing parameter '%s' (needs %s)"
                                         % (what, name, p, ", ".join(params)))
                args.append(None)
                continue
            if given not in self.instances:
                raise KnowledgeError("unknown object '%s' for parameter '%s' of %s '%s'%s"
                                     % (clip(given), p, what, name, did_you_mean(given, self.instances)))
            if not self.domain.is_subtype(self.instances[given], t):
                raise KnowledgeError("object '%s' is a %s, but parameter '%s' of %s '%s' needs a %s"
                                     % (given, self.instances[given], p, what, name, t))
            args.append(given)
        return (name,) + tuple(args)

    def _lookup(self, table: Mapping[str, Signature], name: str, what: str) -> Tuple[str, Signature]:
        name = str(name).strip().lower()
        if name not in table:
            raise KnowledgeError("unknown %s '%s'%s" % (what, clip(name), did_you_mean(name, table)))
        return name, table[name]

    def _fact(self, u: Update, op: UpdateOp, journal: _Journal) -> None:
        name, sig = self._lookup(self.domain.predicates, u.name, "predicate")
        removing = op in (UpdateOp.REMOVE_KNOWLEDGE, UpdateOp.REMOVE_GOAL)
        pattern = self.bind(name, sig, u.values, "predicate", partial=removing)
        if op is UpdateOp.ADD_KNOWLEDGE:
            atom = _ground(pattern)
            if u.is_negative:
                journal.discard(self.current.facts, atom)
            else:
                if atom not in self.current.facts:
                    self._note_fact(atom)
                journal.add(self.current.facts, atom)
        elif op is UpdateOp.REMOVE_KNOWLEDGE:
            if None in pattern:
                journal.set_attr(self.current, "facts", {f for f in self.current.facts if not _matches(pattern, f)})
            else:
                journal.discard(self.current.facts, _ground(pattern))
        elif op is UpdateOp.ADD_GOAL:
            lit = (not u.is_negative, _ground(pattern))
            if lit not in self.goals:
                journal.set_attr(self, "goals", self.goals + [lit])
        else:
            journal.set_attr(self, "goals", [(p, a) for p, a in self.goals if not _matches(pattern, a)])

    def _function(self, u: Update, op: UpdateOp, journal: _Journal) -> None:
        name, sig = self._lookup(self.domain.functions, u.name, "function")
        if op in (UpdateOp.ADD_GOAL, UpdateOp.REMOVE_GOAL):
            raise KnowledgeError("function values cannot be goals here (only facts)")
        if op is UpdateOp.REMOVE_KNOWLEDGE:
            pattern = self.bind(name, sig, u.values, "function", partial=True)
            journal.set_attr(self.current, "fluents",
                             {k: v for k, v in self.current.fluents.items() if not _matches(pattern, k)})
            return
        key = _ground(self.bind(name, sig, u.values, "function", partial=False))
        try:
            value = float(u.function_value)
        except (TypeError, ValueError) as err:
            raise KnowledgeError("function_value %s is not a number" % clip(repr(u.function_value))) from err
        if not math.isfinite(value):
            raise KnowledgeError("function_value must be finite, got %r" % value)
        assign = _enum(AssignOp, u.assign_op, "assign operation")
        if assign is not AssignOp.ASSIGN:
            if key not in self.current.fluents:
                raise KnowledgeError("cannot %s %s: it has no value yet" % (assign.value, atom_text(key)))
            old = self.current.fluents[key]
            if assign is AssignOp.SCALE_DOWN and value == 0:
                raise KnowledgeError("cannot scale-down %s by 0" % atom_text(key))
            try:
                new = {AssignOp.INCREASE: lambda: old + value, AssignOp.DECREASE: lambda: old - value,
                       AssignOp.SCALE_UP: lambda: old * value, AssignOp.SCALE_DOWN: lambda: old / value}[assign]()
            except OverflowError:
                new = math.inf
            if not math.isfinite(new):
                raise KnowledgeError("%s %s = %r by %r overflows (the result must be a finite number)"
                                     % (assign.value, atom_text(key), old, value))
            value = new
        journal.set_item(self.current.fluents, key, value)

    # ------------------------------------------------------------ queries
    def query(self, items: List[Query]) -> List[Tuple[bool, str]]:
        """[(true?, why-not)] per item, in order; KnowledgeError for a malformed item."""
        with self.lock:
            return [self._query_one(q) for q in items]

    def _query_one(self, q: Query) -> Tuple[bool, str]:
        kind = _enum(KnowledgeKind, q.kind, "knowledge type")
        if kind is KnowledgeKind.FACT:
            name, sig = self._lookup(self.domain.predicates, q.name, "predicate")
            pattern = self.bind(name, sig, q.values, "predicate", partial=True)
            if None in pattern:
                present = any(_matches(pattern, f) for f in self.current.facts if f[0] == name)
            else:
                present = pattern in self.current.facts
            ok = present != bool(q.is_negative)
            text = atom_text(tuple(a or "?" for a in pattern))
            return ok, "" if ok else ("(not %s)" % text if q.is_negative else text)
        if kind is KnowledgeKind.FUNCTION:
            name, sig = self._lookup(self.domain.functions, q.name, "function")
            key = _ground(self.bind(name, sig, q.values, "function", partial=False))
            value = self.current.fluents.get(key)
            try:
                wanted = float(q.function_value)
            except (TypeError, ValueError) as err:
                raise KnowledgeError("function_value %s is not a number" % clip(repr(q.function_value))) from err
            ok = value is not None and abs(value - wanted) <= 1e-9
            return ok, "" if ok else "%s = %s, not %s" % (atom_text(key), value, wanted)
        if kind is KnowledgeKind.INSTANCE:
            name = str(q.instance_name).strip().lower()
            ok = name in self.instances and (not q.instance_type or
                                             self.domain.is_subtype(self.instances[name], q.instance_type.lower()))
            return ok, "" if ok else "no instance '%s'" % clip(name)
        raise KnowledgeError("%s queries are not supported (use FACT, FUNCTION or INSTANCE)" % kind.value)


def check_name(name: str, what: str) -> None:
    """KnowledgeError unless name is a PDDL name (a letter, then letters, digits, '_' or '-')."""
    if not name:
        raise KnowledgeError("%s is empty" % what)
    if len(name) > MAX_NAME_LENGTH:
        raise KnowledgeError("%s is %d characters long (at most %d): %s"
                             % (what, len(name), MAX_NAME_LENGTH, clip(name)))
    if not NAME_RE.fullmatch(name):
        raise KnowledgeError("%s %s is not a PDDL name (a letter, then letters, digits, '_' or '-')"
                             % (what, clip(repr(name))))


def _adds_instance(u: Update, names: Set[str]) -> bool:
    return (u.kind == KnowledgeKind.INSTANCE.value and u.op == UpdateOp.ADD_KNOWLEDGE.value
            and str(u.instance_name).strip().lower() in names)


def _ground(pattern: Pattern) -> AtomKey:
    """A pattern bound with partial=False: every argument is there."""
    return cast(AtomKey, pattern)


def _matches(pattern: Pattern, atom: AtomKey) -> bool:
    if len(pattern) != len(atom) or pattern[0] != atom[0]:
        return False
    return all(p is None or p == a for p, a in zip(pattern[1:], atom[1:], strict=True))
