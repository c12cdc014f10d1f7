"""The knowledge base node's answers on the wire (ROSPlan's rosplan_knowledge_msgs services):
the domain's names, types, predicates, functions and operators, the state's items, the metric and
query results, built from the core knowledge base (knowledge/base.py)."""
from typing import Any, List, Optional, Sequence, Tuple

from rosplan_knowledge_msgs.msg import KnowledgeItem
from rosplan_knowledge_msgs.srv import (
    GetAttributeServiceResponse,
    GetDomainAttributeServiceResponse,
    GetDomainOperatorDetailsServiceResponse,
    GetDomainOperatorServiceResponse,
    GetDomainPredicateDetailsServiceResponse,
    GetDomainTypeServiceResponse,
    GetMetricServiceResponse,
    KnowledgeQueryServiceResponse,
)

from rosplan_multirobot.knowledge.base import GoalLiteral
from rosplan_multirobot.pddl import Domain
from rosplan_multirobot.pddl.model import Expr, Optimization, Signature
from rosplan_multirobot.pddl.state import AtomKey
from rosplan_multirobot.ros.convert.knowledge_msgs import (
    expr_tokens,
    fact_item,
    formula,
    function_item,
    operator_msg,
    parameter_names,
)

# ROS messages have no type information: they are Any here.
Msg = Any


def predicate_keys(domain: Domain, name: str) -> List[str]:
    return parameter_names(domain.predicates[name])


def formulas_response(table: Sequence[Tuple[str, Signature]]) -> Msg:
    """domain/predicates or domain/functions: by name, as upstream's (a map)."""
    return GetDomainAttributeServiceResponse(items=[formula(n, ps) for n, ps in sorted(table)])


def operators_response(domain: Domain) -> Msg:
    """domain/operators in declaration order, as upstream's (a vector), which its
    KnowledgeBaseTests check."""
    return GetDomainOperatorServiceResponse(operators=[formula(a.name, a.parameters) for a in domain.actions.values()])


def types_response(domain: Domain) -> Msg:
    names = list(domain.types)      # declaration order, as upstream's
    return GetDomainTypeServiceResponse(types=names, super_types=[domain.types[t] or "object" for t in names])


def operator_details_response(domain: Domain, name: str) -> Optional[Msg]:
    """The operator's details; None for one the domain lacks."""
    if name not in domain.actions:
        return None
    return GetDomainOperatorDetailsServiceResponse(op=operator_msg(domain, domain.actions[name]))


def predicate_details_response(domain: Domain, name: str, sensed: bool) -> Optional[Msg]:
    """The predicate's details; None for one the domain lacks."""
    if name not in domain.predicates:
        return None
    return GetDomainPredicateDetailsServiceResponse(predicate=formula(name, domain.predicates[name]),
                                                    is_sensed=sensed)


def facts_response(domain: Domain, facts: Sequence[AtomKey]) -> Msg:
    return GetAttributeServiceResponse(attributes=[fact_item(f, predicate_keys(domain, f[0])) for f in facts])


def functions_response(domain: Domain, values: Sequence[Tuple[AtomKey, float]]) -> Msg:
    return GetAttributeServiceResponse(attributes=[
        function_item(k, v, parameter_names(domain.functions[k[0]])) for k, v in values])


def goals_response(domain: Domain, goals: Sequence[GoalLiteral]) -> Msg:
    return GetAttributeServiceResponse(attributes=[
        fact_item(atom, predicate_keys(domain, atom[0]), not positive) for positive, atom in goals])


def metric_response(metric: Optional[Tuple[Optimization, Expr]]) -> Msg:
    res = GetMetricServiceResponse()
    if metric:
        direction, expr = metric
        res.metric = KnowledgeItem(knowledge_type=KnowledgeItem.EXPRESSION,
                                   optimization=Optimization(direction).value, expr=expr_tokens(expr))
    return res


def query_response(items: Sequence[Msg], answers: Sequence[Tuple[bool, str]]) -> Msg:
    """query_state: each item's result, all_true, and the items that do not hold."""
    res = KnowledgeQueryServiceResponse(all_true=True)
    for item, (ok, _) in zip(items, answers, strict=True):
        res.results.append(ok)
        if not ok:
            res.all_true = False
            res.false_knowledge.append(item)
    return res


def query_refused_response(items: Sequence[Msg]) -> Msg:
    return KnowledgeQueryServiceResponse(all_true=False, results=[False] * len(items), false_knowledge=list(items))
