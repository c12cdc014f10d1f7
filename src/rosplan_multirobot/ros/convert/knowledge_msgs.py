"""Knowledge-base messages <-> the core's types, one conversion each way per type.

The messages are rosplan_knowledge_msgs' (KnowledgeItem, KnowledgeUpdateService requests,
DomainFormula, DomainOperator, ExprComposite); the core's types are the knowledge base's
`Update` and `Query`, ground atoms (`AtomKey`), function values, goal literals and operators.
Both the knowledge base node (server side) and every client (kb_client.KnowledgeBaseClient) use
these, so an item means the same thing to both.

Arguments of a fact or a function are keyed by the predicate's (function's) parameter names.
An item read back becomes an atom by those names, in any order; only when its keys are not the
parameter names (all empty, as some upstream action interfaces write) are its values read by
position, as the knowledge base itself binds them.
"""
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Set, Tuple, Union

from diagnostic_msgs.msg import KeyValue
from rosplan_knowledge_msgs.msg import (
    DomainAssignment,
    DomainFormula,
    DomainInequality,
    DomainOperator,
    ExprBase,
    ExprComposite,
    KnowledgeItem,
)

from rosplan_multirobot.knowledge import KnowledgeError, Query, Update
from rosplan_multirobot.knowledge.base import GoalLiteral, KnowledgeKind, UpdateOp, keyed_values
from rosplan_multirobot.pddl import Action, Domain
from rosplan_multirobot.pddl.model import (
    Add,
    And,
    AssignOp,
    Atom,
    BinOp,
    Compare,
    Condition,
    Delete,
    Expr,
    FluentExpr,
    Neg,
    Not,
    Num,
    NumericEffect,
    Signature,
    Special,
    SpecialName,
    When,
)
from rosplan_multirobot.pddl.state import AtomKey

# ROS messages have no type information: they are Any here.
Msg = Any

# Message codes (KnowledgeUpdateService update_type, KnowledgeItem knowledge_type and assign_op,
# DomainAssignment assign_type) and what they mean to the core.
UPDATE_OPS: Dict[int, UpdateOp] = {
    0: UpdateOp.ADD_KNOWLEDGE, 1: UpdateOp.ADD_GOAL, 2: UpdateOp.REMOVE_KNOWLEDGE, 3: UpdateOp.REMOVE_GOAL,
    4: UpdateOp.ADD_METRIC, 5: UpdateOp.REMOVE_METRIC}
UPDATE_CODES: Dict[UpdateOp, int] = {op: code for code, op in UPDATE_OPS.items()}
KINDS: Dict[int, KnowledgeKind] = {
    0: KnowledgeKind.INSTANCE, 1: KnowledgeKind.FACT, 2: KnowledgeKind.FUNCTION, 3: KnowledgeKind.EXPRESSION,
    4: KnowledgeKind.INEQUALITY}
KIND_CODES: Dict[KnowledgeKind, int] = {kind: code for code, kind in KINDS.items()}
ASSIGN_OPS: Dict[int, AssignOp] = {
    0: AssignOp.ASSIGN, 1: AssignOp.INCREASE, 2: AssignOp.DECREASE, 3: AssignOp.SCALE_UP, 4: AssignOp.SCALE_DOWN}
ASSIGN_CTS = 5    # continuous assignment: a code of the message this knowledge base does not support
ASSIGN_CODES: Dict[AssignOp, int] = {op: code for code, op in ASSIGN_OPS.items()}
ARITH: Dict[str, int] = {"+": ExprBase.ADD, "-": ExprBase.SUB, "*": ExprBase.MUL, "/": ExprBase.DIV}
ARITH_TEXT: Dict[int, str] = {v: k for k, v in ARITH.items()}
COMPARISON: Dict[str, int] = {">": DomainInequality.GREATER, ">=": DomainInequality.GREATEREQ,
                              "<": DomainInequality.LESS, "<=": DomainInequality.LESSEQ,
                              "=": DomainInequality.EQUALS}
WHENS = (When.AT_START.value, When.OVER_ALL.value, When.AT_END.value)


# ---------------------------------------------------------------- formulas (signatures)
def formula(name: str, pairs: Sequence[Tuple[str, str]]) -> Msg:
    """DomainFormula of a name and its (key, value) pairs (parameter and type, or parameter and
    object)."""
    return DomainFormula(name=name, typed_parameters=[KeyValue(key=k, value=v) for k, v in pairs])


def formula_pairs(msg: Msg) -> Signature:
    """The (key, value) pairs of a DomainFormula."""
    return [(kv.key, kv.value) for kv in msg.typed_parameters]


def parameter_names(signature: Sequence[Tuple[str, str]]) -> List[str]:
    """The parameter names of a predicate's or function's signature, in order."""
    return [p for p, _ in signature]


# ---------------------------------------------------------------- facts, functions, goals
def _keyed(args: Sequence[str], keys: Sequence[str]) -> List[Msg]:
    # keys of another length than the arguments are unknown: leave them empty (read by position)
    names = list(keys) if len(keys) == len(args) else [""] * len(args)
    return [KeyValue(key=k, value=v) for k, v in zip(names, args, strict=True)]


def fact_item(atom: AtomKey, keys: Sequence[str] = (), negative: bool = False) -> Msg:
    """FACT KnowledgeItem of a ground atom, its values keyed by the predicate's parameter names
    `keys` (empty keys, read by position, when they are not known)."""
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=atom[0], is_negative=negative,
                         values=_keyed(atom[1:], keys))


def function_item(key: AtomKey, value: float, keys: Sequence[str] = ()) -> Msg:
    """FUNCTION KnowledgeItem of a ground function and its value, keyed as fact_item."""
    return KnowledgeItem(knowledge_type=KnowledgeItem.FUNCTION, attribute_name=key[0], function_value=value,
                         values=_keyed(key[1:], keys))


def atom_from_item(item: Msg, keys: Optional[Sequence[str]] = None) -> AtomKey:
    """The ground atom (or function key) of a FACT or FUNCTION item: its values bound to the
    parameter names `keys` by their keys, in any order; by position when the keys are not
    those names (or `keys` is unknown). ValueError when a named parameter is missing."""
    pairs = [(kv.key, kv.value) for kv in item.values]
    if keys is not None and pairs and all(k in keys for k, _ in pairs):
        by_key = dict(pairs)
        missing = [k for k in keys if k not in by_key]
        if missing:
            raise ValueError("%s '%s' lacks parameter%s %s" % (
                "function" if item.knowledge_type == KnowledgeItem.FUNCTION else "fact",
                item.attribute_name, "s" if len(missing) > 1 else "", ", ".join(missing)))
        return (item.attribute_name,) + tuple(by_key[k] for k in keys)
    return (item.attribute_name,) + tuple(v for _, v in pairs)


def literal_from_item(item: Msg, keys: Optional[Sequence[str]] = None) -> GoalLiteral:
    """(positive, atom) of a FACT item (a goal or a query)."""
    return (not item.is_negative, atom_from_item(item, keys))


def literal_item(literal: GoalLiteral, keys: Sequence[str] = ()) -> Msg:
    """FACT item of a (positive, atom) literal."""
    positive, atom = literal
    return fact_item(atom, keys, negative=not positive)


def goal_condition(literals: Sequence[GoalLiteral]) -> And:
    """The conjunction of goal literals, as the in-process knowledge base's goal()."""
    parts: List[Condition] = []
    for positive, atom in literals:
        cond = Atom(atom[0], atom[1:])
        parts.append(cond if positive else Not(cond))
    return And(parts)


# ---------------------------------------------------------------- updates and queries
def update_from_msg(update_type: int, item: Msg) -> Update:
    """Plain Update from an update code and a KnowledgeItem; KnowledgeError for out-of-range
    codes or a malformed metric expression."""
    if update_type not in UPDATE_OPS:
        raise KnowledgeError("unknown update_type %d (0..5)" % update_type)
    if item.knowledge_type not in KINDS:
        raise KnowledgeError("unknown knowledge_type %d (0..4)" % item.knowledge_type)
    if item.assign_op not in ASSIGN_OPS:
        raise KnowledgeError("unsupported assign_op %d" % item.assign_op)
    expression = ""
    if UPDATE_OPS[update_type] is UpdateOp.ADD_METRIC:
        try:
            expression = tokens_text(item.expr.tokens)
        except ValueError as e:
            raise KnowledgeError("bad metric expression: %s" % e) from e
    return Update(op=UPDATE_OPS[update_type], kind=KINDS[item.knowledge_type], name=item.attribute_name,
                  values=[(kv.key, kv.value) for kv in item.values], instance_type=item.instance_type,
                  instance_name=item.instance_name, is_negative=item.is_negative,
                  function_value=item.function_value, assign_op=ASSIGN_OPS[item.assign_op],
                  optimization=item.optimization, expression=expression)


def update_msg(update: Update) -> Tuple[int, Msg]:
    """(update code, KnowledgeItem) of an Update of an instance, a fact or a function; ValueError
    for a metric update (its expression is text here, not tokens) or an unknown field."""
    try:
        op, kind, assign = UpdateOp(update.op), KnowledgeKind(update.kind), AssignOp(update.assign_op)
    except ValueError as e:
        raise ValueError("cannot send update %r: %s" % (update, e)) from e
    if op in (UpdateOp.ADD_METRIC, UpdateOp.REMOVE_METRIC) or kind not in (
            KnowledgeKind.INSTANCE, KnowledgeKind.FACT, KnowledgeKind.FUNCTION):
        raise ValueError("cannot send a %s %s update as a KnowledgeItem" % (op.value, kind.value))
    item = KnowledgeItem(knowledge_type=KIND_CODES[kind], attribute_name=update.name,
                         values=[KeyValue(key=k, value=v) for k, v in update.values],
                         instance_type=update.instance_type, instance_name=update.instance_name,
                         is_negative=update.is_negative, function_value=float(update.function_value),
                         assign_op=ASSIGN_CODES[assign])
    return UPDATE_CODES[op], item


def query_from_item(item: Msg) -> Query:
    """Plain Query of a KnowledgeItem; KnowledgeError for an out-of-range knowledge_type."""
    if item.knowledge_type not in KINDS:
        raise KnowledgeError("unknown knowledge_type %d" % item.knowledge_type)
    return Query(kind=KINDS[item.knowledge_type], name=item.attribute_name,
                 values=[(kv.key, kv.value) for kv in item.values],
                 is_negative=item.is_negative, function_value=item.function_value,
                 instance_name=item.instance_name, instance_type=item.instance_type)


def query_item(query: Query) -> Msg:
    """KnowledgeItem of a Query (query_state's request); ValueError for an unknown kind."""
    try:
        kind = KnowledgeKind(query.kind)
    except ValueError as e:
        raise ValueError("cannot send query %r: %s" % (query, e)) from e
    return KnowledgeItem(knowledge_type=KIND_CODES[kind], attribute_name=query.name,
                         values=[KeyValue(key=k, value=v) for k, v in query.values],
                         is_negative=query.is_negative, function_value=float(query.function_value),
                         instance_name=query.instance_name, instance_type=query.instance_type)


def fact_query(literal: GoalLiteral, keys: Sequence[str] = ()) -> Query:
    """Query whether a (positive, atom) literal holds, keyed by the predicate's parameter names."""
    positive, atom = literal
    return Query(kind=KnowledgeKind.FACT, name=atom[0], values=keyed_values(atom[1:], keys), is_negative=not positive)


# ---------------------------------------------------------------- expressions
def expr_tokens(expr: Expr, types: Optional[Mapping[str, str]] = None) -> Msg:
    """ExprComposite in prefix order (as upstream) for a model expression."""
    tokens: List[Msg] = []

    def walk(e: Expr) -> None:
        if isinstance(e, Num):
            tokens.append(ExprBase(expr_type=ExprBase.CONSTANT, constant=e.v))
        elif isinstance(e, FluentExpr):
            pairs = [(a.lstrip("?"), (types or {}).get(a, a)) for a in e.args]
            tokens.append(ExprBase(expr_type=ExprBase.FUNCTION, function=formula(e.name, pairs)))
        elif isinstance(e, Special):
            kind = ExprBase.DURATION if e.name is SpecialName.DURATION else ExprBase.TOTAL_TIME
            tokens.append(ExprBase(expr_type=ExprBase.SPECIAL, special_type=kind))
        elif isinstance(e, Neg):
            tokens.append(ExprBase(expr_type=ExprBase.OPERATOR, op=ExprBase.UMINUS))
            walk(e.a)
        elif isinstance(e, BinOp):
            tokens.append(ExprBase(expr_type=ExprBase.OPERATOR, op=ARITH[e.op]))
            walk(e.a)
            walk(e.b)
    walk(expr)
    return ExprComposite(tokens=tokens)


# The longest metric accepted, in ExprComposite tokens.
MAX_EXPR_TOKENS = 10000
ASSOCIATIVE = ("+", "*")


class _OpNode:
    __slots__ = ("op", "arity", "children")

    def __init__(self, op: str, arity: int) -> None:
        self.op, self.arity = op, arity
        self.children: List[Union["_OpNode", str]] = []


def _token_node(t: Msg) -> Union[_OpNode, str]:
    """One token of a prefix expression: an operator still to be given its operands, or the
    text of a leaf; ValueError for a token a metric cannot hold."""
    if t.expr_type == ExprBase.OPERATOR:
        if t.op == ExprBase.UMINUS:
            return _OpNode("-", 1)
        if t.op in ARITH_TEXT:
            return _OpNode(ARITH_TEXT[t.op], 2)
        raise ValueError("unknown operator %d" % t.op)
    if t.expr_type == ExprBase.CONSTANT:
        return repr(float(t.constant))
    if t.expr_type == ExprBase.FUNCTION:
        return "(%s)" % " ".join([t.function.name] + [kv.value for kv in t.function.typed_parameters])
    if t.expr_type == ExprBase.SPECIAL:
        if t.special_type != ExprBase.TOTAL_TIME:
            raise ValueError("special token %d is not allowed in a metric" % t.special_type)
        return "(total-time)"
    raise ValueError("unknown token type %d" % t.expr_type)


def tokens_text(tokens: Sequence[Msg]) -> str:
    """PDDL text of a ground prefix ExprComposite; ValueError if malformed.

    Read without recursion, so a long expression costs no stack; chains of one associative
    operator are written flat ('(+ a b c)' for '+ + a b c'), so a long sum stays shallow."""
    if not tokens:
        raise ValueError("empty expression")
    if len(tokens) > MAX_EXPR_TOKENS:
        raise ValueError("%d tokens (at most %d)" % (len(tokens), MAX_EXPR_TOKENS))
    root: Union[_OpNode, str, None] = None
    open_ops: List[_OpNode] = []
    for i, t in enumerate(tokens):
        if root is not None and not open_ops:
            raise ValueError("%d tokens left after a complete expression" % (len(tokens) - i))
        node = _token_node(t)
        if open_ops:
            open_ops[-1].children.append(node)
        else:
            root = node
        if isinstance(node, _OpNode):
            open_ops.append(node)
        while open_ops and len(open_ops[-1].children) == open_ops[-1].arity:
            open_ops.pop()
    if open_ops:
        raise ValueError("expression ends early (an operator lacks operands)")
    assert root is not None    # tokens is not empty
    return _op_text(root)


def _op_text(root: Union[_OpNode, str]) -> str:
    """Text of a tree of _OpNode and leaf strings, post-order without recursion."""
    done: Dict[int, Tuple[str, List[str]]] = {}
    stack: List[Tuple[Union[_OpNode, str], bool]] = [(root, False)]
    while stack:
        node, expanded = stack.pop()
        if not isinstance(node, _OpNode):
            continue
        if not expanded:
            stack.append((node, True))
            stack.extend((c, False) for c in node.children)
            continue
        parts: List[str] = []
        for c in node.children:
            if isinstance(c, _OpNode) and c.op == node.op and node.op in ASSOCIATIVE:
                parts.extend(done.pop(id(c))[1])   # flatten the chain
            else:
                parts.append(done.pop(id(c))[0] if isinstance(c, _OpNode) else c)
        done[id(node)] = ("(%s %s)" % (node.op, " ".join(parts)), parts)
    return done[id(root)][0] if isinstance(root, _OpNode) else root


# ---------------------------------------------------------------- operators
Formula = Tuple[str, List[str]]      # predicate, operator parameter names (or constants)


@dataclass
class OperatorEffects:
    """An operator's literal conditions and effects, as domain/operator_details describes it
    (numeric conditions and effects only flagged: the dispatcher handles those)."""
    parameters: List[str]
    start_add: List[Formula]
    start_del: List[Formula]
    end_add: List[Formula]
    end_del: List[Formula]
    numeric: bool
    # when -> [(positive, predicate, parameter names)]
    conditions: Dict[str, List[Tuple[bool, str, List[str]]]] = field(default_factory=dict)

    def predicates(self) -> List[str]:
        """Every predicate the effects and conditions name, each once, in order."""
        names = [n for n, _ in self.start_add + self.start_del + self.end_add + self.end_del]
        names += [n for c in self.conditions.values() for _, n, _ in c]
        return list(dict.fromkeys(names))

    def ground(self, bindings: Mapping[str, str]) -> Tuple[Dict[str, Set[GoalLiteral]],
                                                          Dict[str, Tuple[Set[AtomKey], Set[AtomKey]]]]:
        """(conditions: when -> literals, effects: when -> (adds, deletes)) ground with a
        dispatch's parameter bindings."""
        def atom(name: str, params: Sequence[str]) -> AtomKey:
            # an unbound name in a formula is a domain constant written in the operator
            return (name,) + tuple(bindings.get(p.lstrip("?"), p.lstrip("?")) for p in params)
        conditions = {w: {(pos, atom(n, ps)) for pos, n, ps in self.conditions.get(w, [])}
                      for w in WHENS}
        effects = {"at_start": ({atom(n, ps) for n, ps in self.start_add},
                                {atom(n, ps) for n, ps in self.start_del}),
                   "at_end": ({atom(n, ps) for n, ps in self.end_add},
                              {atom(n, ps) for n, ps in self.end_del})}
        return conditions, effects


def operator_msg(domain: Domain, action: Action) -> Msg:
    """DomainOperator of a domain's action: parameters, literal and numeric effects, literal
    conditions and comparisons of each time specifier."""
    types = {"?" + p: t for p, t in action.parameters}

    def f(atom: Atom) -> Msg:
        return formula(atom.pred, [(a.lstrip("?"), types.get(a, domain.constants.get(a, "object")))
                                   for a in atom.args])

    op = DomainOperator()
    op.formula = formula(action.name, action.parameters)
    for when in (When.AT_START, When.AT_END):
        prefix = when.value
        effects = action.effects.get(when, [])
        getattr(op, prefix + "_add_effects").extend(f(e.atom) for e in effects if isinstance(e, Add))
        getattr(op, prefix + "_del_effects").extend(f(e.atom) for e in effects if isinstance(e, Delete))
        for e in effects:
            if isinstance(e, NumericEffect):
                getattr(op, prefix + "_assign_effects").append(DomainAssignment(
                    assign_type=ASSIGN_CODES[e.op], LHS=formula(
                        e.fluent.name, [(a.lstrip("?"), types.get(a, "object")) for a in e.fluent.args]),
                    RHS=expr_tokens(e.expr, types), grounded=False))
    for when in (When.AT_START, When.OVER_ALL, When.AT_END):
        cond = action.conditions.get(when)
        parts: List[Optional[Condition]] = list(cond.parts) if isinstance(cond, And) else [cond]
        for p in parts:
            if isinstance(p, Atom):
                getattr(op, when + "_simple_condition").append(f(p))
            elif isinstance(p, Not) and isinstance(p.part, Atom):
                getattr(op, when + "_neg_condition").append(f(p.part))
            elif isinstance(p, Compare):
                getattr(op, when + "_comparison").append(DomainInequality(
                    comparison_type=COMPARISON[p.op], LHS=expr_tokens(p.lhs, types),
                    RHS=expr_tokens(p.rhs, types), grounded=False))
    return op


def _formulas(items: Sequence[Msg]) -> List[Formula]:
    return [(f.name, [kv.key for kv in f.typed_parameters]) for f in items]


def operator_from_msg(op: Msg) -> Optional[OperatorEffects]:
    """The literal conditions and effects of a DomainOperator; None for the empty answer the
    knowledge base gives for an unknown operator."""
    if not op.formula.name:
        return None
    conditions = {when: [(True, name, params) for name, params in _formulas(getattr(op, when + "_simple_condition"))]
                  + [(False, name, params) for name, params in _formulas(getattr(op, when + "_neg_condition"))]
                  for when in WHENS}
    return OperatorEffects(
        [kv.key for kv in op.formula.typed_parameters],
        _formulas(op.at_start_add_effects), _formulas(op.at_start_del_effects),
        _formulas(op.at_end_add_effects), _formulas(op.at_end_del_effects),
        bool(op.at_start_assign_effects or op.at_end_assign_effects), conditions)
