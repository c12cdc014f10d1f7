"""The typed PDDL 2.1 model: domains, actions, problems, conditions, expressions, effects.

Terms are strings: variables start with '?', everything else is an object name. Lifted trees are
grounded with `ground(binding)`; only ground trees are evaluated against a State.
"""
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Dict, List, Optional, Tuple

from .state import atom_text, number_text

if TYPE_CHECKING:
    from .state import State


class UndefinedFluent(Exception):
    """A numeric expression read a fluent that has no value in the state."""

    def __init__(self, fluent):
        super().__init__(atom_text(fluent))
        self.fluent = fluent


def _sub(term, binding):
    return binding.get(term, term) if term[:1] == "?" else term


# ---------------------------------------------------------------- numeric expressions
class Expr:
    def fluents(self):
        return set()


class Num(Expr):
    def __init__(self, value):
        self.v = float(value)

    def value(self, state, duration=None):
        return self.v

    def ground(self, b):
        return self

    def to_pddl(self):
        return number_text(self.v)


class FluentExpr(Expr):
    def __init__(self, name, args):
        self.name, self.args = name, tuple(args)
        self.key = (name,) + self.args

    def value(self, state, duration=None):
        try:
            return state.fluents[self.key]
        except KeyError as err:
            raise UndefinedFluent(self.key) from err

    def ground(self, b):
        return FluentExpr(self.name, [_sub(a, b) for a in self.args])

    def fluents(self):
        return {self.key}

    def to_pddl(self):
        return atom_text(self.key)


class Special(Expr):
    """?duration (in durative actions) or total-time (in metrics)."""

    def __init__(self, name):
        self.name = name

    def value(self, state, duration=None):
        if self.name == "?duration" and duration is not None:
            return float(duration)
        raise UndefinedFluent((self.name,))

    def ground(self, b):
        return self

    def to_pddl(self):
        return self.name if self.name == "?duration" else "(%s)" % self.name


class BinOp(Expr):
    def __init__(self, op, a, b):
        self.op, self.a, self.b = op, a, b

    def value(self, state, duration=None):
        x, y = self.a.value(state, duration), self.b.value(state, duration)
        if self.op == "+":
            return x + y
        if self.op == "-":
            return x - y
        if self.op == "*":
            return x * y
        if y == 0:
            raise UndefinedFluent(("division by zero in " + self.to_pddl(),))
        return x / y

    def ground(self, b):
        return BinOp(self.op, self.a.ground(b), self.b.ground(b))

    def fluents(self):
        return self.a.fluents() | self.b.fluents()

    def to_pddl(self):
        return "(%s %s %s)" % (self.op, self.a.to_pddl(), self.b.to_pddl())


class Neg(Expr):
    def __init__(self, a):
        self.a = a

    def value(self, state, duration=None):
        return -self.a.value(state, duration)

    def ground(self, b):
        return Neg(self.a.ground(b))

    def fluents(self):
        return self.a.fluents()

    def to_pddl(self):
        return "(- %s)" % self.a.to_pddl()


# ---------------------------------------------------------------- conditions
class Condition:
    def holds(self, state, duration=None):
        raise NotImplementedError

    def unsatisfied(self, state, duration=None):
        return [] if self.holds(state, duration) else [self.to_pddl()]

    def literals(self, positive=True):
        return set()

    def fluents(self):
        return set()


class TrueCond(Condition):
    def holds(self, state, duration=None):
        return True

    def ground(self, b):
        return self

    def to_pddl(self):
        return "(and)"


TRUE = TrueCond()


class Atom(Condition):
    def __init__(self, pred, args):
        self.pred, self.args = pred, tuple(args)
        self.atom = (pred,) + self.args

    def holds(self, state, duration=None):
        return self.atom in state.facts

    def ground(self, b):
        return Atom(self.pred, [_sub(a, b) for a in self.args])

    def literals(self, positive=True):
        return {(positive, self.atom)}

    def to_pddl(self):
        return atom_text(self.atom)


class Not(Condition):
    def __init__(self, part):
        self.part = part

    def holds(self, state, duration=None):
        return not self.part.holds(state, duration)

    def ground(self, b):
        return Not(self.part.ground(b))

    def literals(self, positive=True):
        return self.part.literals(not positive)

    def fluents(self):
        return self.part.fluents()

    def to_pddl(self):
        return "(not %s)" % self.part.to_pddl()


class And(Condition):
    def __init__(self, parts):
        self.parts = list(parts)

    def holds(self, state, duration=None):
        return all(p.holds(state, duration) for p in self.parts)

    def unsatisfied(self, state, duration=None):
        out = []
        for p in self.parts:
            out.extend(p.unsatisfied(state, duration))
        return out

    def ground(self, b):
        return And([p.ground(b) for p in self.parts])

    def literals(self, positive=True):
        out = set()
        for p in self.parts:
            out |= p.literals(positive)
        return out

    def fluents(self):
        out = set()
        for p in self.parts:
            out |= p.fluents()
        return out

    def to_pddl(self):
        return "(and %s)" % " ".join(p.to_pddl() for p in self.parts) if self.parts else "(and)"


class Or(And):
    def holds(self, state, duration=None):
        return any(p.holds(state, duration) for p in self.parts)

    def unsatisfied(self, state, duration=None):
        return [] if self.holds(state, duration) else [self.to_pddl()]

    def ground(self, b):
        return Or([p.ground(b) for p in self.parts])

    def literals(self, positive=True):
        # Either polarity may matter inside a disjunction.
        out = set()
        for p in self.parts:
            out |= p.literals(positive) | p.literals(not positive)
        return out

    def to_pddl(self):
        return "(or %s)" % " ".join(p.to_pddl() for p in self.parts)


class Imply(Condition):
    def __init__(self, a, b):
        self.a, self.b = a, b

    def holds(self, state, duration=None):
        return (not self.a.holds(state, duration)) or self.b.holds(state, duration)

    def ground(self, b):
        return Imply(self.a.ground(b), self.b.ground(b))

    def literals(self, positive=True):
        return (self.a.literals(True) | self.a.literals(False) | self.b.literals(positive)
                | self.b.literals(not positive))

    def fluents(self):
        return self.a.fluents() | self.b.fluents()

    def to_pddl(self):
        return "(imply %s %s)" % (self.a.to_pddl(), self.b.to_pddl())


class Equals(Condition):
    def __init__(self, a, b):
        self.a, self.b = a, b

    def holds(self, state, duration=None):
        return self.a == self.b

    def ground(self, b):
        return Equals(_sub(self.a, b), _sub(self.b, b))

    def to_pddl(self):
        return "(= %s %s)" % (self.a, self.b)


_COMPARE = {
    "<": lambda x, y: x < y, "<=": lambda x, y: x <= y, ">": lambda x, y: x > y,
    ">=": lambda x, y: x >= y, "=": lambda x, y: x == y,
}


class Compare(Condition):
    def __init__(self, op, lhs, rhs):
        self.op, self.lhs, self.rhs = op, lhs, rhs

    def holds(self, state, duration=None):
        try:
            return _COMPARE[self.op](self.lhs.value(state, duration), self.rhs.value(state, duration))
        except UndefinedFluent:
            return False

    def unsatisfied(self, state, duration=None):
        try:
            x, y = self.lhs.value(state, duration), self.rhs.value(state, duration)
        except UndefinedFluent as e:
            return ["%s (%s is undefined)" % (self.to_pddl(), e)]
        if _COMPARE[self.op](x, y):
            return []
        return ["%s (%s %s %s is false)" % (self.to_pddl(), number_text(x), self.op, number_text(y))]

    def ground(self, b):
        return Compare(self.op, self.lhs.ground(b), self.rhs.ground(b))

    def fluents(self):
        return self.lhs.fluents() | self.rhs.fluents()

    def to_pddl(self):
        return "(%s %s %s)" % (self.op, self.lhs.to_pddl(), self.rhs.to_pddl())


# ---------------------------------------------------------------- effects
class Add:
    def __init__(self, atom):
        self.atom = atom  # an Atom

    def ground(self, b):
        return Add(self.atom.ground(b))

    def to_pddl(self):
        return self.atom.to_pddl()


class Delete(Add):
    def ground(self, b):
        return Delete(self.atom.ground(b))

    def to_pddl(self):
        return "(not %s)" % self.atom.to_pddl()


ASSIGN_OPS = ("assign", "increase", "decrease", "scale-up", "scale-down")


class NumericEffect:
    def __init__(self, op, fluent, expr):
        self.op, self.fluent, self.expr = op, fluent, expr  # fluent: FluentExpr

    def ground(self, b):
        return NumericEffect(self.op, self.fluent.ground(b), self.expr.ground(b))

    def new_value(self, state, duration):
        rhs = self.expr.value(state, duration)
        if self.op == "assign":
            return rhs
        old = self.fluent.value(state, duration)
        if self.op == "increase":
            return old + rhs
        if self.op == "decrease":
            return old - rhs
        if self.op == "scale-up":
            return old * rhs
        return old / rhs if rhs else float("nan")

    def to_pddl(self):
        return "(%s %s %s)" % (self.op, self.fluent.to_pddl(), self.expr.to_pddl())


# ---------------------------------------------------------------- domain and problem
WHENS = ("at_start", "over_all", "at_end")


@dataclass
class Action:
    name: str
    parameters: List[Tuple[str, str]]
    durative: bool
    conditions: Dict[str, Condition] = field(default_factory=dict)   # by WHENS
    effects: Dict[str, list] = field(default_factory=dict)           # 'at_start' / 'at_end'
    duration_constraints: List[Tuple[str, Expr]] = field(default_factory=list)  # (op, expr)


@dataclass
class Domain:
    name: str
    requirements: List[str]
    types: Dict[str, Optional[str]]
    constants: Dict[str, str]
    predicates: Dict[str, List[Tuple[str, str]]]
    functions: Dict[str, List[Tuple[str, str]]]
    actions: Dict[str, Action]
    filename: str = "<string>"
    # What loaded but deserves a word (e.g. a parent type never declared itself): "file:line:col: text"
    warnings: List[str] = field(default_factory=list)

    def is_subtype(self, sub, sup):
        """True when type sub equals sup or descends from it ('object' is everything's root)."""
        if sup == "object":
            return True
        seen = set()
        while sub is not None and sub not in seen:
            if sub == sup:
                return True
            seen.add(sub)
            sub = self.types.get(sub)
        return False

    def subtypes(self, t):
        return [x for x in list(self.types) + ["object"] if self.is_subtype(x, t)]


@dataclass
class Problem:
    name: str
    domain_name: str
    objects: Dict[str, str]
    init: "State"
    goal: Condition
    metric: Optional[Tuple[str, str]] = None
    filename: str = "<string>"
