"""PDDL 2.1 domain and problem parser: text -> typed model, with every name checked at load time.

Supported: :strips :typing (hierarchies) constants, negative / disjunctive preconditions,
equality, numeric fluents, durative actions (at start / over all / at end, =, <=, >= duration
constraints, ?duration in effects), instantaneous actions, problems with goals and a metric.
Sections may come in any order PDDL allows. Quantifiers, conditional effects, derived
predicates and timed initial literals are rejected with a specific error.
"""
import re
from typing import Container, Dict, List, Mapping, NoReturn, Optional, Sequence, Tuple, Union

from ..textfile import TextFileError, read_text
from .errors import PddlError, did_you_mean
from .model import (
    ASSIGN_OPS,
    TRUE,
    Action,
    Add,
    And,
    Atom,
    BinOp,
    Compare,
    Condition,
    Delete,
    Domain,
    Effect,
    Equals,
    Expr,
    FluentExpr,
    Imply,
    Neg,
    Not,
    Num,
    NumericEffect,
    Optimization,
    Or,
    Problem,
    Signature,
    Special,
    UndefinedFluent,
    When,
)
from .sexpr import Node, SList, Sym, read_sexpr
from .state import AtomKey, State

REQUIREMENTS = {
    ":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
    ":existential-preconditions", ":universal-preconditions", ":quantified-preconditions",
    ":conditional-effects", ":fluents", ":numeric-fluents", ":durative-actions",
    ":duration-inequalities", ":adl", ":action-costs", ":timed-initial-literals",
    ":continuous-effects",
}
DOMAIN_SECTIONS = (":requirements", ":types", ":constants", ":predicates", ":functions",
                   ":action", ":durative-action")
PROBLEM_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")
UNSUPPORTED = {
    "forall": "universal quantifiers (forall) are not supported",
    "exists": "existential quantifiers (exists) are not supported",
    "when": "conditional effects (when) are not supported",
    ":derived": "derived predicates (:derived) are not supported",
}
NAME_RE = re.compile(r"^[a-z][a-z0-9_\-]*$")
NUMBER_START_RE = re.compile(r"^[-+]?\.?[0-9]")
COMPARISONS = ("<", "<=", ">", ">=", "=")

# Variables in scope ('?x') and their types.
Scope = Mapping[str, str]
# The sections of a domain or problem by keyword (':action' may repeat).
Sections = Dict[str, List[SList]]


def _position(node: object) -> Tuple[int, int]:
    """(line, column) where a node starts, (0, 0) for anything that does not know."""
    return getattr(node, "line", 0), getattr(node, "column", 0)


class _Reader:
    """Shared checks for domain and problem parsing; `objects` maps known object names to types."""

    def __init__(self, filename: str, domain: Optional[Domain] = None) -> None:
        self.filename = filename
        self._domain = domain
        self.objects: Dict[str, str] = dict(domain.constants) if domain else {}

    @property
    def domain(self) -> Domain:
        """The domain names are checked against (set before any atom is read)."""
        if self._domain is None:
            raise RuntimeError("no domain to check names against yet")
        return self._domain

    @domain.setter
    def domain(self, domain: Domain) -> None:
        self._domain = domain

    def fail(self, node: object, message: str) -> NoReturn:
        raise PddlError(message, self.filename, *_position(node))

    # --- basic shapes
    def sym(self, node: Node, what: str) -> Sym:
        if not isinstance(node, Sym):
            self.fail(node, "expected %s, got a list" % what)
        return node

    def name(self, node: Node, what: str) -> Sym:
        s = self.sym(node, what)
        if not NAME_RE.match(s):
            self.fail(s, "expected %s, got '%s' (names start with a letter)" % (what, s))
        return s

    def slist(self, node: Node, what: str) -> SList:
        if not isinstance(node, SList):
            self.fail(node, "expected %s in parentheses, got '%s'" % (what, node))
        return node

    def head(self, node: Node, what: str) -> Sym:
        lst = self.slist(node, what)
        if not lst:
            self.fail(lst, "expected %s, got '()'" % what)
        first = lst[0]
        if not isinstance(first, Sym):
            self.fail(first, "expected %s to start with a name, got a list" % what)
        return first

    def number(self, node: Node) -> float:
        s = self.sym(node, "a number")
        try:
            value = float(s)
        except ValueError as e:
            raise PddlError("bad number '%s'" % s, self.filename, s.line, s.column) from e
        if value != value or value in (float("inf"), float("-inf")):
            self.fail(s, "bad number '%s' (must be finite)" % s)
        return value

    def is_number(self, node: Node) -> bool:
        return isinstance(node, Sym) and bool(NUMBER_START_RE.match(node))

    def known_type(self, node: Sym, types: Container[str]) -> str:
        if node != "object" and node not in types:
            self.fail(node, "undefined type '%s'%s" % (node, did_you_mean(node, [*_names(types), "object"])))
        return str(node)

    def typed_list(self, items: Sequence[Node], what: str, variables: bool,
                   types: Container[str]) -> List[Tuple[Sym, str]]:
        """[(name, type)] from 'a b - t c' ('object' when untyped)."""
        out: List[Tuple[Sym, str]] = []
        pending: List[Sym] = []
        i = 0
        while i < len(items):
            item = items[i]
            if isinstance(item, Sym) and item == "-":
                if i + 1 >= len(items):
                    self.fail(item, "'-' at the end of a list: expected a type after it")
                t = items[i + 1]
                if isinstance(t, SList):
                    if t and t[0] == "either":
                        self.fail(t, "'either' types are not supported")
                    self.fail(t, "expected a type name after '-', got a list")
                if not pending:
                    self.fail(item, "'-' with no %s before it" % what)
                tname = self.known_type(t, types)
                out.extend((p, tname) for p in pending)
                pending = []
                i += 2
                continue
            s = self.sym(item, what)
            if variables:
                if not s.startswith("?") or not NAME_RE.match(s[1:]):
                    self.fail(s, "expected a variable like '?x', got '%s'" % s)
            else:
                self.name(s, what)
            pending.append(s)
            i += 1
        out.extend((p, "object") for p in pending)
        return out

    # --- terms and atoms
    def term(self, node: Node, scope: Scope, owner: str, param: str, ptype: str) -> str:
        s = self.sym(node, "a variable or object name")
        if s.startswith("?"):
            if s not in scope:
                self.fail(s, "unknown variable '%s'%s" % (s, did_you_mean(s, scope)))
            t = scope[s]
            kind = "variable"
        else:
            if s not in self.objects:
                self.fail(s, "unknown object '%s'%s" % (s, did_you_mean(s, self.objects)))
            t = self.objects[s]
            kind = "object"
        if not self.domain.is_subtype(t, ptype):
            self.fail(s, "type mismatch: %s '%s' is a %s, but parameter ?%s of '%s' needs a %s"
                      % (kind, s, t, param, owner, ptype))
        return str(s)

    def args(self, node: SList, signature: Signature, scope: Scope, owner: str, what: str) -> List[str]:
        actual = node[1:]
        if len(actual) != len(signature):
            self.fail(node[0], "%s '%s' takes %d argument%s, got %d"
                      % (what, owner, len(signature), "" if len(signature) == 1 else "s", len(actual)))
        return [self.term(a, scope, owner, p, t) for a, (p, t) in zip(actual, signature, strict=True)]

    def atom(self, node: Node, scope: Scope) -> Atom:
        head = self.head(node, "an atom")
        assert isinstance(node, SList)
        preds = self.domain.predicates
        if head not in preds:
            self.fail(head, "unknown predicate '%s'%s" % (head, did_you_mean(head, preds)))
        return Atom(str(head), self.args(node, preds[head], scope, head, "predicate"))

    def fluent(self, node: Node, scope: Scope) -> FluentExpr:
        head = self.head(node, "a function")
        assert isinstance(node, SList)
        funcs = self.domain.functions
        if head not in funcs:
            self.fail(head, "unknown function '%s'%s" % (head, did_you_mean(head, funcs)))
        return FluentExpr(str(head), self.args(node, funcs[head], scope, head, "function"))

    # --- expressions, conditions, effects
    def expr(self, node: Node, scope: Scope, allow_duration: bool = False,
             allow_total_time: bool = False) -> Expr:
        if isinstance(node, Sym):
            if node == "?duration" and allow_duration:
                return Special("?duration")
            if self.is_number(node):
                return Num(self.number(node))
            if node == "?duration":
                self.fail(node, "?duration is only allowed inside a durative action")
            self.fail(node, "expected a number or a numeric expression, got '%s'" % node)
        head = self.head(node, "a numeric expression")
        assert isinstance(node, SList)
        if head in ("+", "-", "*", "/"):
            parts = [self.expr(a, scope, allow_duration, allow_total_time) for a in node[1:]]
            if head == "-" and len(parts) == 1:
                return Neg(parts[0])
            if len(parts) < 2 or (head in ("-", "/") and len(parts) != 2):
                self.fail(head, "'%s' needs %s operands, got %d"
                          % (head, "2" if head in ("-", "/") else "at least 2", len(parts)))
            if head in ("+", "*"):
                return _balanced(str(head), parts)
            return BinOp(str(head), parts[0], parts[1])
        if head == "total-time":
            if not allow_total_time:
                self.fail(head, "total-time is only allowed in the :metric")
            if len(node) != 1:
                self.fail(head, "total-time takes no arguments")
            return Special("total-time")
        return self.fluent(node, scope)

    def condition(self, node: Node, scope: Scope, allow_duration: bool = False) -> Condition:
        if isinstance(node, Sym):
            self.fail(node, "expected a condition in parentheses, got '%s'" % node)
        if not node:
            return TRUE
        head = self.head(node, "a condition")
        rest = node[1:]
        if head == "and":
            return And([self.condition(c, scope, allow_duration) for c in rest])
        if head == "or":
            return Or([self.condition(c, scope, allow_duration) for c in rest])
        if head == "not":
            if len(rest) != 1:
                self.fail(head, "'not' takes exactly 1 condition, got %d" % len(rest))
            return Not(self.condition(rest[0], scope, allow_duration))
        if head == "imply":
            if len(rest) != 2:
                self.fail(head, "'imply' takes exactly 2 conditions, got %d" % len(rest))
            return Imply(self.condition(rest[0], scope, allow_duration),
                         self.condition(rest[1], scope, allow_duration))
        if head in UNSUPPORTED:
            self.fail(head, UNSUPPORTED[head])
        if head in ("at", "over") and len(rest) >= 1 and isinstance(rest[0], Sym) \
                and rest[0] in ("start", "end", "all") and head + " " + rest[0] in ("at start", "at end", "over all"):
            self.fail(head, "'%s %s' is only allowed at the top of a durative action's condition"
                      % (head, rest[0]))
        if head in COMPARISONS:
            if len(rest) != 2:
                self.fail(head, "'%s' takes exactly 2 operands, got %d" % (head, len(rest)))
            if head == "=" and all(isinstance(a, Sym) and not self.is_number(a) and a != "?duration"
                                   for a in rest):
                a, b = (self.term(x, scope, "=", "x", "object") for x in rest)
                return Equals(a, b)
            return Compare(str(head), self.expr(rest[0], scope, allow_duration),
                           self.expr(rest[1], scope, allow_duration))
        return self.atom(node, scope)

    def effect(self, node: Node, scope: Scope, allow_duration: bool = False) -> List[Effect]:
        if isinstance(node, Sym):
            self.fail(node, "expected an effect in parentheses, got '%s'" % node)
        if not node:
            return []
        head = self.head(node, "an effect")
        rest = node[1:]
        if head == "and":
            out: List[Effect] = []
            for e in rest:
                out.extend(self.effect(e, scope, allow_duration))
            return out
        if head == "not":
            if len(rest) != 1:
                self.fail(head, "'not' takes exactly 1 atom, got %d" % len(rest))
            return [Delete(self.atom(rest[0], scope))]
        if head in ASSIGN_OPS:
            if len(rest) != 2:
                self.fail(head, "'%s' takes a function and a value, got %d operands" % (head, len(rest)))
            if not isinstance(rest[0], SList):
                self.fail(rest[0], "'%s' must change a function like '(f ?x)', got '%s'" % (head, rest[0]))
            if rest[1] == "#t" or (isinstance(rest[1], SList) and "#t" in rest[1]):
                self.fail(rest[1], "continuous effects (#t) are not supported")
            return [NumericEffect(str(head), self.fluent(rest[0], scope),
                                  self.expr(rest[1], scope, allow_duration))]
        if head in UNSUPPORTED:
            self.fail(head, UNSUPPORTED[head])
        if head in COMPARISONS:
            self.fail(head, "a comparison '%s' is not an effect (use assign/increase/decrease)" % head)
        return [Add(self.atom(node, scope))]


def _balanced(op: str, parts: Sequence[Expr]) -> Expr:
    """An associative n-ary sum or product as a balanced tree of binary nodes: a long operand list
    gives a shallow tree, which evaluates and prints without deep recursion."""
    level: List[Expr] = list(parts)
    while len(level) > 1:
        nxt: List[Expr] = [BinOp(op, level[i], level[i + 1]) for i in range(0, len(level) - 1, 2)]
        if len(level) % 2:
            nxt.append(level[-1])
        level = nxt
    return level[0]


# ---------------------------------------------------------------- domain
def load_domain(path: str) -> Domain:
    return parse_domain(_read(path), path)


def load_problem(path: str, domain: Domain) -> Problem:
    return parse_problem(_read(path), domain, path)


def _read(path: str) -> str:
    try:
        return read_text(path, what="PDDL file")
    except TextFileError as e:
        raise PddlError(e.reason, path, e.line, e.column) from e


def _sections(r: _Reader, top: SList, kind: str, allowed: Sequence[str]) -> Tuple[str, Sections]:
    if not isinstance(top, SList) or not top or top[0] != "define":
        r.fail(top, "expected '(define (%s NAME) ...)'" % kind)
    header = top[1] if len(top) > 1 else None
    if not isinstance(header, SList) or len(header) != 2 or header[0] != kind:
        r.fail(header if header is not None else top, "expected '(%s NAME)' after 'define'" % kind)
    name = r.name(header[1], "a %s name" % kind)
    sections: Sections = {}
    for sec in top[2:]:
        key = r.head(sec, "a section like '(:%s ...)'" % allowed[0][1:])
        if key in UNSUPPORTED:
            r.fail(key, UNSUPPORTED[key])
        if key not in allowed:
            r.fail(key, "unknown section '%s' in a %s%s" % (key, kind, did_you_mean(key, allowed)))
        if key in sections and key not in (":action", ":durative-action"):
            r.fail(key, "duplicate section '%s'" % key)
        sections.setdefault(key, []).append(r.slist(sec, "a section"))
    return str(name), sections


def parse_domain(text: str, filename: str = "<string>") -> Domain:
    r = _Reader(filename)
    name, sections = _sections(r, read_sexpr(text, filename), "domain", DOMAIN_SECTIONS)
    dom = Domain(name, [], {}, {}, {}, {}, {}, filename)
    r.domain = dom
    _domain_requirements(r, dom, sections)
    _domain_types(r, dom, sections)
    _domain_constants(r, dom, sections)
    _domain_predicates(r, dom, sections)
    _domain_functions(r, dom, sections)
    _domain_actions(r, dom, sections)
    return dom


def _domain_requirements(r: _Reader, dom: Domain, sections: Sections) -> None:
    """The :requirements, each one this parser knows."""
    for sec in sections.get(":requirements", []):
        for req in sec[1:]:
            req = r.sym(req, "a requirement")
            if req not in REQUIREMENTS:
                r.fail(req, "unknown requirement '%s'%s" % (req, did_you_mean(req, REQUIREMENTS)))
            dom.requirements.append(str(req))


def _domain_types(r: _Reader, dom: Domain, sections: Sections) -> None:
    """The :types, each declared once, every parent declared, no cycle."""
    for sec in sections.get(":types", []):
        raw = r.typed_list(sec[1:], "a type name", False, _Anything())
        for tname, parent in raw:
            if tname in dom.types or tname == "object":
                r.fail(tname, "type '%s' is declared twice" % tname)
            dom.types[str(tname)] = parent
        for _, parent in raw:
            # VAL and the planners would take 'a - thing' as declaring thing too: a misspelt
            # parent would make a new type silently, so it is refused here.
            if parent != "object" and parent not in dom.types:
                r.fail(_type_node(sec, parent),
                       "type '%s' is used as a parent but never declared%s; declare it in :types "
                       "(e.g. '%s - object')"
                       % (parent, did_you_mean(parent, [t for t, _ in raw if t != parent]), parent))
        for tname, _ in raw:
            seen: set[str] = set()
            t: Optional[str] = tname
            while t is not None and t != "object":
                if t in seen:
                    r.fail(tname, "type '%s' is its own ancestor (cycle in :types)" % tname)
                seen.add(t)
                t = dom.types.get(t)


def _domain_constants(r: _Reader, dom: Domain, sections: Sections) -> None:
    """The :constants (also the objects the actions may name)."""
    for sec in sections.get(":constants", []):
        for cname, ctype in r.typed_list(sec[1:], "a constant name", False, dom.types):
            if cname in dom.constants:
                r.fail(cname, "constant '%s' is declared twice" % cname)
            dom.constants[str(cname)] = ctype
    r.objects = dict(dom.constants)


def _domain_predicates(r: _Reader, dom: Domain, sections: Sections) -> None:
    """The :predicates, each declared once."""
    for sec in sections.get(":predicates", []):
        for p in sec[1:]:
            head = r.head(p, "a predicate declaration like '(name ?x - type)'")
            assert isinstance(p, SList)
            r.name(head, "a predicate name")
            if head in dom.predicates:
                r.fail(head, "predicate '%s' is declared twice" % head)
            dom.predicates[str(head)] = _params(r, p[1:], dom)


def _domain_functions(r: _Reader, dom: Domain, sections: Sections) -> None:
    """The :functions (typed '- number' at most), none also a predicate."""
    for sec in sections.get(":functions", []):
        items = list(sec[1:])
        i = 0
        while i < len(items):
            f = items[i]
            if isinstance(f, Sym) and f == "-":
                if i + 1 >= len(items) or items[i + 1] != "number":
                    r.fail(f, "functions may only be typed '- number'")
                i += 2
                continue
            head = r.head(f, "a function declaration like '(name ?x - type)'")
            assert isinstance(f, SList)
            r.name(head, "a function name")
            if head in dom.functions:
                r.fail(head, "function '%s' is declared twice" % head)
            if head in dom.predicates:
                r.fail(head, "'%s' is declared both as a predicate and as a function" % head)
            dom.functions[str(head)] = _params(r, f[1:], dom)
            i += 1


def _domain_actions(r: _Reader, dom: Domain, sections: Sections) -> None:
    """The :action and :durative-action sections, each action declared once."""
    for key in (":action", ":durative-action"):
        for sec in sections.get(key, []):
            action = _action(r, sec, key == ":durative-action")
            if action.name in dom.actions:
                r.fail(sec[1], "action '%s' is declared twice" % action.name)
            dom.actions[action.name] = action


class _Anything:
    """Type table that accepts any name, for :types itself (parents are checked afterwards)."""

    def __contains__(self, key: object) -> bool:
        return True


def _names(types: Container[str]) -> List[str]:
    """The names a type table lists (none for _Anything), for 'did you mean' hints."""
    return list(types) if isinstance(types, dict) else []


def _type_node(sec: SList, name: str) -> Union[Sym, SList]:
    """The symbol naming type `name` after a '-' in a :types section (for its position)."""
    for a, b in zip(sec[1:], sec[2:], strict=False):
        if isinstance(a, Sym) and a == "-" and isinstance(b, Sym) and b == name:
            return b
    return sec


def _params(r: _Reader, items: Sequence[Node], dom: Domain) -> Signature:
    out: Signature = []
    seen: set[str] = set()
    for var, t in r.typed_list(items, "a parameter", True, dom.types):
        if var in seen:
            r.fail(var, "parameter '%s' is declared twice" % var)
        seen.add(var)
        out.append((str(var[1:]), t))
    return out


def _keywords(r: _Reader, sec: SList, allowed: Sequence[str]) -> Dict[str, Node]:
    out: Dict[str, Node] = {}
    i = 2
    while i < len(sec):
        key = r.sym(sec[i], "a keyword like ':parameters'")
        if key not in allowed:
            r.fail(key, "unknown keyword '%s' in action '%s' (expected one of %s)"
                   % (key, sec[1], ", ".join(allowed)))
        if key in out:
            r.fail(key, "duplicate keyword '%s'" % key)
        if i + 1 >= len(sec):
            r.fail(key, "keyword '%s' has no value" % key)
        out[str(key)] = sec[i + 1]
        i += 2
    return out


def _action(r: _Reader, sec: SList, durative: bool) -> Action:
    if len(sec) < 2:
        r.fail(sec, "action without a name")
    name = str(r.name(sec[1], "an action name"))
    if durative:
        kw = _keywords(r, sec, (":parameters", ":duration", ":condition", ":effect"))
        if ":duration" not in kw:
            r.fail(sec[1], "durative action '%s' has no :duration" % name)
    else:
        kw = _keywords(r, sec, (":parameters", ":precondition", ":effect"))
    params_node: Node = kw.get(":parameters", SList())
    params = _params(r, r.slist(params_node, "a parameter list"), r.domain)
    scope = {"?" + p: t for p, t in params}
    action = Action(name, params, durative)
    if not durative:
        action.conditions = {When.AT_START: r.condition(kw.get(":precondition", SList()), scope)}
        action.effects = {When.AT_START: r.effect(kw.get(":effect", SList()), scope)}
        return action
    action.duration_constraints = _duration(r, kw[":duration"], scope)
    buckets: Dict[When, List[Condition]] = {When.AT_START: [], When.OVER_ALL: [], When.AT_END: []}
    for when, node in _timed(r, kw.get(":condition", SList()), "condition"):
        buckets[when].append(r.condition(node, scope, allow_duration=True))
    action.conditions = {w: (And(c) if len(c) != 1 else c[0]) for w, c in buckets.items()}
    effects: Dict[When, List[Effect]] = {When.AT_START: [], When.AT_END: []}
    for when, node in _timed(r, kw.get(":effect", SList()), "effect"):
        if when is When.OVER_ALL:
            r.fail(node, "'over all' is not allowed in an effect (continuous effects are not supported)")
        effects[when].extend(r.effect(node, scope, allow_duration=True))
    action.effects = effects
    return action


def _timed(r: _Reader, node: Node, what: str) -> List[Tuple[When, Node]]:
    """[(when, inner node)] from '(and (at start c) (over all c) ...)' or a single timed item."""
    lst = r.slist(node, "a durative action %s" % what)
    if not lst:
        return []
    items = lst[1:] if lst[0] == "and" else [lst]
    out: List[Tuple[When, Node]] = []
    for item in items:
        head = r.head(item, "'(at start ...)', '(over all ...)' or '(at end ...)'")
        assert isinstance(item, SList)
        if len(item) != 3 or not isinstance(item[1], Sym) or \
                (str(head), str(item[1])) not in (("at", "start"), ("at", "end"), ("over", "all")):
            r.fail(head, "expected '(at start ...)', '(over all ...)' or '(at end ...)' in a durative "
                         "action %s, got '(%s ...)'" % (what, head))
        out.append((When("%s_%s" % (head, item[1])), item[2]))
    return out


def _duration(r: _Reader, node: Node, scope: Scope) -> List[Tuple[str, Expr]]:
    lst = r.slist(node, "a duration constraint like '(= ?duration 10)'")
    items = lst[1:] if lst and lst[0] == "and" else [lst]
    out: List[Tuple[str, Expr]] = []
    for item in items:
        head = r.head(item, "a duration constraint like '(= ?duration 10)'")
        assert isinstance(item, SList)
        if head not in ("=", "<=", ">=") or len(item) != 3 or item[1] != "?duration":
            r.fail(head, "expected a duration constraint '(= ?duration EXPR)', '(<= ?duration EXPR)' "
                         "or '(>= ?duration EXPR)'")
        expr = r.expr(item[2], scope)
        if str(head) in ("=", "<=") and not expr.fluents():
            try:
                value = expr.value(State())
            except UndefinedFluent as e:
                raise PddlError("duration %s divides by zero" % expr.to_pddl(), r.filename,
                                *_position(item[2])) from e
            if value < 0:
                r.fail(item[2], "duration %s is negative: a durative action cannot take %g time units"
                       % (expr.to_pddl(), value))
        out.append((str(head), expr))
    if not out:
        r.fail(lst, "empty duration constraint")
    return out


# ---------------------------------------------------------------- problem
def parse_problem(text: str, domain: Domain, filename: str = "<string>") -> Problem:
    r = _Reader(filename, domain)
    name, sections = _sections(r, read_sexpr(text, filename), "problem", PROBLEM_SECTIONS)
    dname = _problem_domain(r, sections, domain, text, name)
    _problem_requirements(r, sections)
    _problem_objects(r, sections, domain)
    state, order = _problem_init(r, sections)
    goal = _problem_goal(r, sections, text, name)
    metric = _problem_metric(r, sections)
    return Problem(name, str(dname), dict(r.objects), state, goal, metric, filename, tuple(order))


def _problem_domain(r: _Reader, sections: Sections, domain: Domain, text: str, name: str) -> str:
    """The (:domain NAME) section's name, which must be the loaded domain's."""
    filename = r.filename
    top_domain = sections.get(":domain")
    if not top_domain:
        r.fail(read_sexpr(text, filename), "problem '%s' has no (:domain NAME)" % name)
    dsec = top_domain[0]
    if len(dsec) != 2:
        r.fail(dsec, "expected '(:domain NAME)'")
    dname = r.name(dsec[1], "a domain name")
    if dname != domain.name:
        r.fail(dsec[1], "problem is for domain '%s', but the loaded domain is '%s'" % (dname, domain.name))
    return str(dname)


def _problem_requirements(r: _Reader, sections: Sections) -> None:
    for sec in sections.get(":requirements", []):
        for req in sec[1:]:
            req_name = r.sym(req, "a requirement")
            if req_name not in REQUIREMENTS:
                r.fail(req, "unknown requirement '%s'%s" % (req, did_you_mean(req_name, REQUIREMENTS)))


def _problem_objects(r: _Reader, sections: Sections, domain: Domain) -> None:
    """The :objects, into r.objects (beside the domain's constants)."""
    for sec in sections.get(":objects", []):
        for oname, otype in r.typed_list(sec[1:], "an object name", False, domain.types):
            if oname in r.objects:
                if oname in domain.constants and domain.constants[oname] == otype:
                    continue  # re-declaring a constant with its own type is harmless
                r.fail(oname, "object '%s' is declared twice" % oname)
            r.objects[str(oname)] = otype


def _problem_init(r: _Reader, sections: Sections) -> Tuple[State, List[AtomKey]]:
    """The :init's state, and its atoms in the order first given."""
    state = State()
    order: List[AtomKey] = []
    for sec in sections.get(":init", []):
        for item in sec[1:]:
            head = r.head(item, "an initial fact or '(= (f ...) value)'")
            assert isinstance(item, SList)
            if head == "=":
                if len(item) != 3:
                    r.fail(head, "'=' in :init takes a function and a number, got %d operands" % (len(item) - 1))
                fl = r.fluent(r.slist(item[1], "a function"), {})
                if fl.key in state.fluents:
                    r.fail(item[1], "function value %s is set twice" % fl.to_pddl())
                if isinstance(item[2], SList):
                    r.fail(item[2], "expected a number, got a list")
                state.fluents[fl.key] = r.number(item[2])
            elif head == "not":
                r.fail(head, "negative literals are not allowed in :init (facts not listed are false)")
            elif head == "at" and len(item) == 3 and r.is_number(item[1]):
                r.fail(head, "timed initial literals are not supported")
            else:
                atom = r.atom(item, {}).atom
                if atom not in state.facts:
                    order.append(atom)
                state.facts.add(atom)
    return state, order


def _problem_goal(r: _Reader, sections: Sections, text: str, name: str) -> Condition:
    filename = r.filename
    goals = sections.get(":goal")
    if not goals:
        r.fail(read_sexpr(text, filename), "problem '%s' has no :goal" % name)
    gsec = goals[0]
    if len(gsec) != 2:
        r.fail(gsec, "expected '(:goal CONDITION)'")
    return r.condition(gsec[1], {})


def _problem_metric(r: _Reader, sections: Sections) -> Optional[Tuple[Optimization, str]]:
    metric: Optional[Tuple[Optimization, str]] = None
    for sec in sections.get(":metric", []):
        if len(sec) != 3:
            r.fail(sec, "expected '(:metric minimize|maximize EXPR)'")
        direction = r.sym(sec[1], "minimize or maximize")
        if direction not in {o.value for o in Optimization}:
            r.fail(direction, "expected 'minimize' or 'maximize', got '%s'" % direction)
        metric = (Optimization(direction), r.expr(sec[2], {}, allow_total_time=True).to_pddl())
    return metric


def parse_expression(text: str, domain: Domain, objects: Mapping[str, str],
                     filename: str = "<expression>") -> Expr:
    """A ground numeric expression (total-time allowed, as in a metric) over the given objects."""
    r = _Reader(filename, domain)
    r.objects = dict(objects)
    node = read_sexpr(text, filename) if text.strip().startswith("(") else None
    if node is None:
        tok = Sym(text.strip().lower())
        tok.line, tok.column = 1, 1
        return r.expr(tok, {}, allow_total_time=True)
    return r.expr(node, {}, allow_total_time=True)


# A ground fact as a scenario states it: an atom, or a function's value ('(= (f a) 3)').
Fact = Union[Atom, Tuple[AtomKey, float]]


def parse_fact(text: str, domain: Domain, objects: Mapping[str, str], numeric: bool = True,
               filename: str = "<fact>") -> Fact:
    """One ground literal of an :init (or, numeric=False, a positive goal atom) over the given
    objects and the domain's constants, checked as a problem's would be: a known predicate or
    function, its number of arguments, known objects of fitting types. PddlError otherwise."""
    r = _Reader(filename, domain)
    r.objects.update(objects)
    node = read_sexpr(text, filename)
    head = r.head(node, "a fact like '(p a b)'%s" % (" or '(= (f a) 3)'" if numeric else ""))
    if head == "=" and numeric:
        if len(node) != 3:
            r.fail(head, "'=' takes a function and a number, got %d operands" % (len(node) - 1))
        fluent = r.fluent(r.slist(node[1], "a function"), {})
        if isinstance(node[2], SList):
            r.fail(node[2], "expected a number, got a list")
        return fluent.key, r.number(node[2])
    if head in ("not", "and", "or", "imply", "=") or head in COMPARISONS or head in UNSUPPORTED:
        r.fail(head, "expected one atom like '(p a b)', got '(%s ...)'" % head)
    return r.atom(node, {})
