"""The typed PDDL 2.1 model: domains, actions, problems, conditions, expressions, effects.

Terms are strings: variables start with '?', everything else is an object name. Lifted trees are
grounded with `ground(binding)`; only ground trees are evaluated against a State.

Classes that look alike are siblings, never parent and child: `And` and `Or` are both a
`Junction`, `Add` and `Delete` are both an `AtomEffect`, so `isinstance(x, And)` is never true
for a disjunction and `isinstance(e, Add)` never for a delete.
"""
from dataclasses import dataclass, field
from enum import StrEnum
from typing import (
    TYPE_CHECKING,
    Callable,
    ClassVar,
    Dict,
    Iterable,
    List,
    Mapping,
    Optional,
    Set,
    Tuple,
)

from .state import AtomKey, atom_text, number_text

if TYPE_CHECKING:
    from .state import State

# A binding of variables ('?x') to object names, as a ground action makes it.
Binding = Mapping[str, str]
# (positive?, atom): a literal of a condition or an effect.
Literal = Tuple[bool, AtomKey]


class When(StrEnum):
    """The time specifier of a durative action's condition or effect (an instantaneous action has
    only AT_START)."""
    AT_START = "at_start"
    OVER_ALL = "over_all"
    AT_END = "at_end"


CONDITION_WHENS: Tuple[When, ...] = (When.AT_START, When.OVER_ALL, When.AT_END)
EFFECT_WHENS: Tuple[When, ...] = (When.AT_START, When.AT_END)
WHENS = CONDITION_WHENS


class AssignOp(StrEnum):
    """How a numeric effect or a knowledge-base function update changes a value."""
    ASSIGN = "assign"
    INCREASE = "increase"
    DECREASE = "decrease"
    SCALE_UP = "scale-up"
    SCALE_DOWN = "scale-down"


ASSIGN_OPS: Tuple[str, ...] = tuple(o.value for o in AssignOp)


class Optimization(StrEnum):
    """The direction of a problem's metric."""
    MINIMIZE = "minimize"
    MAXIMIZE = "maximize"


class UndefinedFluent(Exception):
    """A numeric expression read a fluent that has no value in the state."""

    def __init__(self, fluent: AtomKey) -> None:
        super().__init__(atom_text(fluent))
        self.fluent = fluent


def _sub(term: str, binding: Binding) -> str:
    return binding.get(term, term) if term[:1] == "?" else term


# ---------------------------------------------------------------- numeric expressions
class Expr:
    """A numeric expression."""

    def value(self, state: "State", duration: Optional[float] = None) -> float:
        raise NotImplementedError

    def ground(self, b: Binding) -> "Expr":
        raise NotImplementedError

    def to_pddl(self) -> str:
        raise NotImplementedError

    def fluents(self) -> Set[AtomKey]:
        return set()


class Num(Expr):
    def __init__(self, value: float) -> None:
        self.v = float(value)

    def value(self, state: "State", duration: Optional[float] = None) -> float:
        return self.v

    def ground(self, b: Binding) -> "Num":
        return self

    def to_pddl(self) -> str:
        return number_text(self.v)


class FluentExpr(Expr):
    def __init__(self, name: str, args: Iterable[str]) -> None:
        self.name, self.args = name, tuple(args)
        self.key: AtomKey = (name,) + self.args

    def value(self, state: "State", duration: Optional[float] = None) -> float:
        try:
            return state.fluents[self.key]
        except KeyError as err:
            raise UndefinedFluent(self.key) from err

    def ground(self, b: Binding) -> "FluentExpr":
        return FluentExpr(self.name, [_sub(a, b) for a in self.args])

    def fluents(self) -> Set[AtomKey]:
        return {self.key}

    def to_pddl(self) -> str:
        return atom_text(self.key)


class SpecialName(StrEnum):
    DURATION = "?duration"
    TOTAL_TIME = "total-time"


class Special(Expr):
    """?duration (in durative actions) or total-time (in metrics)."""

    def __init__(self, name: str) -> None:
        self.name = SpecialName(name)

    def value(self, state: "State", duration: Optional[float] = None) -> float:
        if self.name is SpecialName.DURATION and duration is not None:
            return float(duration)
        raise UndefinedFluent((self.name.value,))

    def ground(self, b: Binding) -> "Special":
        return self

    def to_pddl(self) -> str:
        return self.name.value if self.name is SpecialName.DURATION else "(%s)" % self.name.value


class BinOp(Expr):
    def __init__(self, op: str, a: Expr, b: Expr) -> None:
        self.op, self.a, self.b = op, a, b

    def value(self, state: "State", duration: Optional[float] = None) -> float:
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

    def ground(self, b: Binding) -> "BinOp":
        return BinOp(self.op, self.a.ground(b), self.b.ground(b))

    def fluents(self) -> Set[AtomKey]:
        return self.a.fluents() | self.b.fluents()

    def to_pddl(self) -> str:
        return "(%s %s %s)" % (self.op, self.a.to_pddl(), self.b.to_pddl())


class Neg(Expr):
    def __init__(self, a: Expr) -> None:
        self.a = a

    def value(self, state: "State", duration: Optional[float] = None) -> float:
        return -self.a.value(state, duration)

    def ground(self, b: Binding) -> "Neg":
        return Neg(self.a.ground(b))

    def fluents(self) -> Set[AtomKey]:
        return self.a.fluents()

    def to_pddl(self) -> str:
        return "(- %s)" % self.a.to_pddl()


# ---------------------------------------------------------------- conditions
class Condition:
    """A condition (precondition, goal): evaluated on a ground State."""

    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        raise NotImplementedError

    def ground(self, b: Binding) -> "Condition":
        raise NotImplementedError

    def to_pddl(self) -> str:
        raise NotImplementedError

    def unsatisfied(self, state: "State", duration: Optional[float] = None) -> List[str]:
        return [] if self.holds(state, duration) else [self.to_pddl()]

    def literals(self, positive: bool = True) -> Set[Literal]:
        return set()

    def fluents(self) -> Set[AtomKey]:
        return set()


class TrueCond(Condition):
    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        return True

    def ground(self, b: Binding) -> "TrueCond":
        return self

    def to_pddl(self) -> str:
        return "(and)"


TRUE = TrueCond()


class Atom(Condition):
    def __init__(self, pred: str, args: Iterable[str]) -> None:
        self.pred, self.args = pred, tuple(args)
        self.atom: AtomKey = (pred,) + self.args

    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        return self.atom in state.facts

    def ground(self, b: Binding) -> "Atom":
        return Atom(self.pred, [_sub(a, b) for a in self.args])

    def literals(self, positive: bool = True) -> Set[Literal]:
        return {(positive, self.atom)}

    def to_pddl(self) -> str:
        return atom_text(self.atom)


class Not(Condition):
    def __init__(self, part: Condition) -> None:
        self.part = part

    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        return not self.part.holds(state, duration)

    def ground(self, b: Binding) -> "Not":
        return Not(self.part.ground(b))

    def literals(self, positive: bool = True) -> Set[Literal]:
        return self.part.literals(not positive)

    def fluents(self) -> Set[AtomKey]:
        return self.part.fluents()

    def to_pddl(self) -> str:
        return "(not %s)" % self.part.to_pddl()


class Junction(Condition):
    """A list of conditions: what And and Or share (neither is a kind of the other)."""

    def __init__(self, parts: Iterable[Condition]) -> None:
        self.parts: List[Condition] = list(parts)

    def fluents(self) -> Set[AtomKey]:
        out: Set[AtomKey] = set()
        for p in self.parts:
            out |= p.fluents()
        return out


class And(Junction):
    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        return all(p.holds(state, duration) for p in self.parts)

    def unsatisfied(self, state: "State", duration: Optional[float] = None) -> List[str]:
        out: List[str] = []
        for p in self.parts:
            out.extend(p.unsatisfied(state, duration))
        return out

    def ground(self, b: Binding) -> "And":
        return And([p.ground(b) for p in self.parts])

    def literals(self, positive: bool = True) -> Set[Literal]:
        out: Set[Literal] = set()
        for p in self.parts:
            out |= p.literals(positive)
        return out

    def to_pddl(self) -> str:
        return "(and %s)" % " ".join(p.to_pddl() for p in self.parts) if self.parts else "(and)"


class Or(Junction):
    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        return any(p.holds(state, duration) for p in self.parts)

    def ground(self, b: Binding) -> "Or":
        return Or([p.ground(b) for p in self.parts])

    def literals(self, positive: bool = True) -> Set[Literal]:
        # Either polarity may matter inside a disjunction.
        out: Set[Literal] = set()
        for p in self.parts:
            out |= p.literals(positive) | p.literals(not positive)
        return out

    def to_pddl(self) -> str:
        return "(or %s)" % " ".join(p.to_pddl() for p in self.parts)


class Imply(Condition):
    def __init__(self, a: Condition, b: Condition) -> None:
        self.a, self.b = a, b

    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        return (not self.a.holds(state, duration)) or self.b.holds(state, duration)

    def ground(self, b: Binding) -> "Imply":
        return Imply(self.a.ground(b), self.b.ground(b))

    def literals(self, positive: bool = True) -> Set[Literal]:
        return (self.a.literals(True) | self.a.literals(False) | self.b.literals(positive)
                | self.b.literals(not positive))

    def fluents(self) -> Set[AtomKey]:
        return self.a.fluents() | self.b.fluents()

    def to_pddl(self) -> str:
        return "(imply %s %s)" % (self.a.to_pddl(), self.b.to_pddl())


class Equals(Condition):
    def __init__(self, a: str, b: str) -> None:
        self.a, self.b = a, b

    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        return self.a == self.b

    def ground(self, b: Binding) -> "Equals":
        return Equals(_sub(self.a, b), _sub(self.b, b))

    def to_pddl(self) -> str:
        return "(= %s %s)" % (self.a, self.b)


_COMPARE: Dict[str, Callable[[float, float], bool]] = {
    "<": lambda x, y: x < y, "<=": lambda x, y: x <= y, ">": lambda x, y: x > y,
    ">=": lambda x, y: x >= y, "=": lambda x, y: x == y,
}


class Compare(Condition):
    def __init__(self, op: str, lhs: Expr, rhs: Expr) -> None:
        self.op, self.lhs, self.rhs = op, lhs, rhs

    def holds(self, state: "State", duration: Optional[float] = None) -> bool:
        try:
            return _COMPARE[self.op](self.lhs.value(state, duration), self.rhs.value(state, duration))
        except UndefinedFluent:
            return False

    def unsatisfied(self, state: "State", duration: Optional[float] = None) -> List[str]:
        try:
            x, y = self.lhs.value(state, duration), self.rhs.value(state, duration)
        except UndefinedFluent as e:
            return ["%s (%s is undefined)" % (self.to_pddl(), e)]
        if _COMPARE[self.op](x, y):
            return []
        return ["%s (%s %s %s is false)" % (self.to_pddl(), number_text(x), self.op, number_text(y))]

    def ground(self, b: Binding) -> "Compare":
        return Compare(self.op, self.lhs.ground(b), self.rhs.ground(b))

    def fluents(self) -> Set[AtomKey]:
        return self.lhs.fluents() | self.rhs.fluents()

    def to_pddl(self) -> str:
        return "(%s %s %s)" % (self.op, self.lhs.to_pddl(), self.rhs.to_pddl())


# ---------------------------------------------------------------- effects
class Effect:
    """One effect of an action: an atom made true or false, or a numeric change."""

    def ground(self, b: Binding) -> "Effect":
        raise NotImplementedError

    def to_pddl(self) -> str:
        raise NotImplementedError


class AtomEffect(Effect):
    """What Add and Delete share: the atom they make true (positive) or false."""
    positive: ClassVar[bool]

    def __init__(self, atom: Atom) -> None:
        self.atom = atom

    def ground(self, b: Binding) -> "AtomEffect":
        return type(self)(self.atom.ground(b))

    def literal(self) -> Literal:
        return (self.positive, self.atom.atom)


class Add(AtomEffect):
    positive = True

    def to_pddl(self) -> str:
        return self.atom.to_pddl()


class Delete(AtomEffect):
    positive = False

    def to_pddl(self) -> str:
        return "(not %s)" % self.atom.to_pddl()


class NumericEffect(Effect):
    def __init__(self, op: str, fluent: FluentExpr, expr: Expr) -> None:
        self.op = AssignOp(op)
        self.fluent, self.expr = fluent, expr

    def ground(self, b: Binding) -> "NumericEffect":
        return NumericEffect(self.op, self.fluent.ground(b), self.expr.ground(b))

    def new_value(self, state: "State", duration: Optional[float]) -> float:
        rhs = self.expr.value(state, duration)
        if self.op is AssignOp.ASSIGN:
            return rhs
        old = self.fluent.value(state, duration)
        if self.op is AssignOp.INCREASE:
            return old + rhs
        if self.op is AssignOp.DECREASE:
            return old - rhs
        if self.op is AssignOp.SCALE_UP:
            return old * rhs
        return old / rhs if rhs else float("nan")

    def to_pddl(self) -> str:
        return "(%s %s %s)" % (self.op.value, self.fluent.to_pddl(), self.expr.to_pddl())


# ---------------------------------------------------------------- domain and problem
# [(name, type)]: the parameters of an action, a predicate or a function
Signature = List[Tuple[str, str]]


@dataclass
class Action:
    name: str
    parameters: Signature
    durative: bool
    conditions: Dict[When, Condition] = field(default_factory=dict)
    effects: Dict[When, List[Effect]] = field(default_factory=dict)    # AT_START / AT_END
    duration_constraints: List[Tuple[str, Expr]] = field(default_factory=list)  # (op, expr)


@dataclass
class Domain:
    name: str
    requirements: List[str]
    types: Dict[str, Optional[str]]
    constants: Dict[str, str]
    predicates: Dict[str, Signature]
    functions: Dict[str, Signature]
    actions: Dict[str, Action]
    filename: str = "<string>"
    # What loaded but deserves a word (e.g. a parent type never declared itself): "file:line:col: text"
    warnings: List[str] = field(default_factory=list)

    def is_subtype(self, sub: Optional[str], sup: str) -> bool:
        """True when type sub equals sup or descends from it ('object' is everything's root)."""
        if sup == "object":
            return True
        seen: Set[str] = set()
        while sub is not None and sub not in seen:
            if sub == sup:
                return True
            seen.add(sub)
            sub = self.types.get(sub)
        return False


@dataclass
class Problem:
    name: str
    domain_name: str
    objects: Dict[str, str]
    init: "State"
    goal: Condition
    metric: Optional[Tuple[Optimization, str]] = None
    filename: str = "<string>"
    # the facts of :init in the order written (init.facts is a set): the knowledge base keeps
    # it, as upstream's keeps its facts in a list, and its generated problem lists facts so
    init_order: Tuple[AtomKey, ...] = ()

