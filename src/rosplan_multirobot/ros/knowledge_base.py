"""rosplan_knowledge_base: ROSPlan's knowledge base services over the pure KnowledgeBase core.

This module only translates messages; every check lives in rosplan_multirobot.knowledge.
"""
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, TypeVar, Union

import rospy
from diagnostic_msgs.msg import KeyValue
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.knowledge import KnowledgeBase, KnowledgeError, Query, Update
from rosplan_multirobot.knowledge.base import KnowledgeKind, UpdateOp
from rosplan_multirobot.msg import (
    DomainAssignment,
    DomainFormula,
    DomainInequality,
    DomainOperator,
    ExprBase,
    ExprComposite,
    KnowledgeItem,
    StatusUpdate,
)
from rosplan_multirobot.pddl import Action, Domain, PddlError, load_domain, load_problem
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
    Optimization,
    Special,
    SpecialName,
    When,
)
from rosplan_multirobot.pddl.state import AtomKey
from rosplan_multirobot.ros.log_limit import WarningLimiter
from rosplan_multirobot.srv import (
    GetAttributeService,
    GetAttributeServiceResponse,
    GetDomainAttributeService,
    GetDomainAttributeServiceResponse,
    GetDomainNameService,
    GetDomainNameServiceResponse,
    GetDomainOperatorDetailsService,
    GetDomainOperatorDetailsServiceResponse,
    GetDomainOperatorService,
    GetDomainOperatorServiceResponse,
    GetDomainPredicateDetailsService,
    GetDomainPredicateDetailsServiceResponse,
    GetDomainTypeService,
    GetDomainTypeServiceResponse,
    GetInstanceService,
    GetInstanceServiceResponse,
    GetMetricService,
    GetMetricServiceResponse,
    KnowledgeQueryService,
    KnowledgeQueryServiceResponse,
    KnowledgeUpdateService,
    KnowledgeUpdateServiceArray,
    KnowledgeUpdateServiceArrayResponse,
    KnowledgeUpdateServiceResponse,
)

# ROS messages have no type information: they are Any here.
Msg = Any
# Message codes (KnowledgeUpdateService update_type, KnowledgeItem knowledge_type and assign_op,
# DomainAssignment assign_type) and what they mean to the core.
UPDATE_OPS: Dict[int, UpdateOp] = {
    0: UpdateOp.ADD_KNOWLEDGE, 1: UpdateOp.ADD_GOAL, 2: UpdateOp.REMOVE_KNOWLEDGE, 3: UpdateOp.REMOVE_GOAL,
    4: UpdateOp.ADD_METRIC, 5: UpdateOp.REMOVE_METRIC}
KINDS: Dict[int, KnowledgeKind] = {
    0: KnowledgeKind.INSTANCE, 1: KnowledgeKind.FACT, 2: KnowledgeKind.FUNCTION, 3: KnowledgeKind.EXPRESSION,
    4: KnowledgeKind.INEQUALITY}
ASSIGN_OPS: Dict[int, AssignOp] = {
    0: AssignOp.ASSIGN, 1: AssignOp.INCREASE, 2: AssignOp.DECREASE, 3: AssignOp.SCALE_UP, 4: AssignOp.SCALE_DOWN}
ASSIGN_CTS = 5    # continuous assignment: a code of the message this knowledge base does not support
ASSIGN_CODES: Dict[AssignOp, int] = {op: code for code, op in ASSIGN_OPS.items()}
ARITH: Dict[str, int] = {"+": ExprBase.ADD, "-": ExprBase.SUB, "*": ExprBase.MUL, "/": ExprBase.DIV}
ARITH_TEXT: Dict[int, str] = {v: k for k, v in ARITH.items()}
COMPARISON: Dict[str, int] = {">": DomainInequality.GREATER, ">=": DomainInequality.GREATEREQ,
              "<": DomainInequality.LESS, "<=": DomainInequality.LESSEQ, "=": DomainInequality.EQUALS}


T = TypeVar("T")


# ---------------------------------------------------------------- messages <-> plain data
def formula(name: str, pairs: Iterable[Tuple[str, str]]) -> Msg:
    return DomainFormula(name=name, typed_parameters=[KeyValue(key=k, value=v) for k, v in pairs])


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
        node: Union[_OpNode, str]
        if root is not None and not open_ops:
            raise ValueError("%d tokens left after a complete expression" % (len(tokens) - i))
        if t.expr_type == ExprBase.OPERATOR:
            if t.op == ExprBase.UMINUS:
                node = _OpNode("-", 1)
            elif t.op in ARITH_TEXT:
                node = _OpNode(ARITH_TEXT[t.op], 2)
            else:
                raise ValueError("unknown operator %d" % t.op)
        elif t.expr_type == ExprBase.CONSTANT:
            node = repr(float(t.constant))
        elif t.expr_type == ExprBase.FUNCTION:
            node = "(%s)" % " ".join([t.function.name] + [kv.value for kv in t.function.typed_parameters])
        elif t.expr_type == ExprBase.SPECIAL:
            if t.special_type != ExprBase.TOTAL_TIME:
                raise ValueError("special token %d is not allowed in a metric" % t.special_type)
            node = "(total-time)"
        else:
            raise ValueError("unknown token type %d" % t.expr_type)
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


def update_from_msg(update_type: int, item: Msg) -> Update:
    """Plain Update from a KnowledgeItem; KnowledgeError for out-of-range enums."""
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


def fact_item(domain: Domain, atom: AtomKey, negative: bool = False) -> Msg:
    params = domain.predicates[atom[0]]
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=atom[0], is_negative=negative,
                         values=[KeyValue(key=p, value=a) for (p, _), a in zip(params, atom[1:], strict=True)])


def function_item(domain: Domain, key: AtomKey, value: float) -> Msg:
    params = domain.functions[key[0]]
    return KnowledgeItem(knowledge_type=KnowledgeItem.FUNCTION, attribute_name=key[0], function_value=value,
                         values=[KeyValue(key=p, value=a) for (p, _), a in zip(params, key[1:], strict=True)])


def operator_msg(domain: Domain, action: Action) -> Msg:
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


# ---------------------------------------------------------------- the node
class KnowledgeBaseNode:
    """Every service call runs under the knowledge base's lock: rospy serves each call on its own
    thread, and an update must never interleave with another update or a query."""

    def __init__(self, kb: KnowledgeBase, warnings: Optional[WarningLimiter] = None) -> None:
        self.kb = kb
        self.lock = kb.lock
        self.warnings = warnings or WarningLimiter()
        self.status = rospy.Publisher("~status/update", StatusUpdate, queue_size=10, latch=True)
        d = kb.domain

        def S(name: str, kind: Any, handler: Callable[[Msg], Msg]) -> None:
            rospy.Service(name, kind, self._serialised(handler))
        S("~domain/name", GetDomainNameService, lambda r: GetDomainNameServiceResponse(domain_name=d.name))
        S("~domain/types", GetDomainTypeService, self.types)
        S("~domain/predicates", GetDomainAttributeService, lambda r: GetDomainAttributeServiceResponse(
            items=[formula(n, ps) for n, ps in sorted(d.predicates.items())]))
        S("~domain/functions", GetDomainAttributeService, lambda r: GetDomainAttributeServiceResponse(
            items=[formula(n, ps) for n, ps in sorted(d.functions.items())]))
        S("~domain/operators", GetDomainOperatorService, lambda r: GetDomainOperatorServiceResponse(
            operators=[formula(a.name, a.parameters) for _, a in sorted(d.actions.items())]))
        S("~domain/operator_details", GetDomainOperatorDetailsService, self.operator_details)
        S("~domain/predicate_details", GetDomainPredicateDetailsService, self.predicate_details)
        S("~state/instances", GetInstanceService, self.instances)
        S("~state/propositions", GetAttributeService, self.propositions)
        S("~state/functions", GetAttributeService, self.functions)
        S("~state/timed_knowledge", GetAttributeService, lambda r: GetAttributeServiceResponse(attributes=[]))
        S("~state/goals", GetAttributeService, self.goals)
        S("~state/metric", GetMetricService, self.metric)
        S("~query_state", KnowledgeQueryService, self.query)
        S("~update", KnowledgeUpdateService, self.update)
        S("~update_array", KnowledgeUpdateServiceArray, self.update_array)
        S("~clear", Empty, self.clear)
        self.publish_status("initial state")

    def _serialised(self, handler: Callable[[Msg], Msg]) -> Callable[[Msg], Msg]:
        def call(req: Msg) -> Msg:
            with self.lock:
                return handler(req)
        return call

    def publish_status(self, client: str) -> None:
        self.status.publish(StatusUpdate(last_update_client=client, last_update_time=rospy.Time.now()))

    def types(self, req: Msg) -> Msg:
        names = sorted(self.kb.domain.types)
        return GetDomainTypeServiceResponse(types=names, super_types=[self.kb.domain.types[t] or "object"
                                                                      for t in names])

    def operator_details(self, req: Msg) -> Msg:
        name = req.name.strip().lower()
        if name not in self.kb.domain.actions:
            self.warnings.warn("domain/operator_details: unknown operator '%s'", req.name)
            return GetDomainOperatorDetailsServiceResponse()
        return GetDomainOperatorDetailsServiceResponse(op=operator_msg(self.kb.domain, self.kb.domain.actions[name]))

    def predicate_details(self, req: Msg) -> Msg:
        name = req.name.strip().lower()
        if name not in self.kb.domain.predicates:
            self.warnings.warn("domain/predicate_details: unknown predicate '%s'", req.name)
            return GetDomainPredicateDetailsServiceResponse()
        return GetDomainPredicateDetailsServiceResponse(
            predicate=formula(name, self.kb.domain.predicates[name]), is_sensed=False)

    def _safe(self, what: str, fn: Callable[[], List[T]]) -> List[T]:
        """fn's answer, or nothing (with a rate-limited warning) when the request is refused."""
        try:
            return fn()
        except KnowledgeError as e:
            self.warnings.warn("%s: %s", what, str(e))
            return []

    def instances(self, req: Msg) -> Msg:
        """As master: the type's own instances; its subtypes' with include_subtypes, the domain's
        constants with include_constants (every type when type_name is empty)."""
        name = req.type_name.strip().lower()

        def pick() -> List[str]:
            constants = self.kb.domain.constants
            return [o for o in self.kb.instances_of(name)
                    if (req.include_constants or o not in constants)
                    and (not name or req.include_subtypes or self.kb.instances[o] == name)]
        return GetInstanceServiceResponse(instances=self._safe("state/instances", pick))

    def propositions(self, req: Msg) -> Msg:
        facts = self._safe("state/propositions", lambda: self.kb.facts(req.predicate_name.strip().lower()))
        return GetAttributeServiceResponse(attributes=[fact_item(self.kb.domain, f) for f in facts])

    def functions(self, req: Msg) -> Msg:
        values = self._safe("state/functions",
                            lambda: self.kb.function_values(req.predicate_name.strip().lower()))
        return GetAttributeServiceResponse(attributes=[function_item(self.kb.domain, k, v) for k, v in values])

    def goals(self, req: Msg) -> Msg:
        name = req.predicate_name.strip().lower()
        return GetAttributeServiceResponse(attributes=[
            fact_item(self.kb.domain, atom, not positive) for positive, atom in self.kb.goal_literals(name)])

    def metric(self, req: Msg) -> Msg:
        res = GetMetricServiceResponse()
        try:
            metric = self.kb.metric_expression()
        except PddlError as e:   # the checks on every update keep this from happening
            self.warnings.warn("state/metric: the stored metric does not parse: %s", str(e))
            return res
        if metric:
            direction, expr = metric
            res.metric = KnowledgeItem(knowledge_type=KnowledgeItem.EXPRESSION, optimization=Optimization(direction).value,
                                       expr=expr_tokens(expr))
        return res

    def query(self, req: Msg) -> Msg:
        res = KnowledgeQueryServiceResponse(all_true=True)
        try:
            queries: List[Query] = []
            for item in req.knowledge:
                if item.knowledge_type not in KINDS:
                    raise KnowledgeError("unknown knowledge_type %d" % item.knowledge_type)
                queries.append(Query(kind=KINDS[item.knowledge_type], name=item.attribute_name,
                                     values=[(kv.key, kv.value) for kv in item.values],
                                     is_negative=item.is_negative, function_value=item.function_value,
                                     instance_name=item.instance_name, instance_type=item.instance_type))
            answers = self.kb.query(queries)
        except KnowledgeError as e:
            self.warnings.warn("query_state: %s", str(e))
            return KnowledgeQueryServiceResponse(all_true=False, results=[False] * len(req.knowledge),
                                                 false_knowledge=list(req.knowledge))
        for item, (ok, _) in zip(req.knowledge, answers, strict=True):
            res.results.append(ok)
            if not ok:
                res.all_true = False
                res.false_knowledge.append(item)
        return res

    def _apply(self, what: str, pairs: Sequence[Tuple[int, Msg]]) -> bool:
        try:
            updates = [update_from_msg(t, item) for t, item in pairs]
            self.kb.apply_all(updates)
        except KnowledgeError as e:
            self.warnings.warn("%s refused: %s", what, str(e))
            return False
        self.publish_status(what)
        return True

    def update(self, req: Msg) -> Msg:
        return KnowledgeUpdateServiceResponse(success=self._apply("update", [(req.update_type, req.knowledge)]))

    def update_array(self, req: Msg) -> Msg:
        if len(req.update_type) != len(req.knowledge):
            self.warnings.warn("update_array refused: %d update types for %d knowledge items",
                               len(req.update_type), len(req.knowledge))
            return KnowledgeUpdateServiceArrayResponse(success=False)
        ok = self._apply("update_array", list(zip(req.update_type, req.knowledge, strict=True)))
        return KnowledgeUpdateServiceArrayResponse(success=ok)

    def clear(self, req: Msg) -> Msg:
        self.kb.clear()
        self.publish_status("clear")
        return EmptyResponse()


def main() -> None:
    rospy.init_node("rosplan_knowledge_base")
    domain_path = rospy.get_param("~domain_path", "")
    problem_path = rospy.get_param("~problem_path", "")
    if not domain_path:
        rospy.logfatal("rosplan_knowledge_base: param ~domain_path is required")
        raise SystemExit(1)
    try:
        domain = load_domain(domain_path)
        problem = load_problem(problem_path, domain) if problem_path else None
    except PddlError as e:
        rospy.logfatal("rosplan_knowledge_base: %s", e)
        raise SystemExit(1) from e
    for warning in domain.warnings:
        rospy.logwarn("rosplan_knowledge_base: %s", warning)
    warnings = WarningLimiter(burst=int(rospy.get_param("~warning_burst", 10)),
                              period=float(rospy.get_param("~warning_period", 5.0)))
    KnowledgeBaseNode(KnowledgeBase(domain, problem), warnings)
    rospy.loginfo("rosplan_knowledge_base: domain '%s' from %s%s", domain.name, domain_path,
                  ", initial state from %s" % problem_path if problem_path else "")
    rospy.spin()
