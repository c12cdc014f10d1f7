"""rosplan_knowledge_base: ROSPlan's knowledge base services over the pure KnowledgeBase core.

This module only translates messages; every check lives in rosplan_multirobot.knowledge.

~max_update_array (default 10000): an update_array of more items is refused before anything is
read (150,000 items held every query 6.9 s, past the dispatcher's 5 s deadline). The items of an
update are converted before the knowledge base's lock is taken: only applying them holds it.
"""
from typing import Any, Callable, List, Optional, Sequence, Tuple, TypeVar

import rospy
from rosplan_knowledge_msgs.msg import StatusUpdate
from rosplan_knowledge_msgs.srv import (
    GetAttributeService,
    GetAttributeServiceResponse,
    GetDomainAttributeService,
    GetDomainNameService,
    GetDomainNameServiceResponse,
    GetDomainOperatorDetailsService,
    GetDomainOperatorDetailsServiceResponse,
    GetDomainOperatorService,
    GetDomainPredicateDetailsService,
    GetDomainPredicateDetailsServiceResponse,
    GetDomainTypeService,
    GetInstanceService,
    GetInstanceServiceResponse,
    GetMetricService,
    GetMetricServiceResponse,
    KnowledgeQueryService,
    KnowledgeUpdateService,
    KnowledgeUpdateServiceArray,
    KnowledgeUpdateServiceArrayResponse,
    KnowledgeUpdateServiceResponse,
    SetNamedBool,
    SetNamedBoolResponse,
)
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.knowledge import KnowledgeBase, KnowledgeError, Query
from rosplan_multirobot.pddl import PddlError, load_domain, load_problem
from rosplan_multirobot.ros.adapters.log_limit import WarningLimiter
from rosplan_multirobot.ros.convert import knowledge_answers as replies
from rosplan_multirobot.ros.convert.knowledge_msgs import query_from_item, update_from_msg

# ROS messages have no type information: they are Any here.
Msg = Any
T = TypeVar("T")
# 150,000 items held every query 6.9 s; 10,000 (the default) are applied in about 0.2 s
MAX_UPDATE_ARRAY = 10_000


# ---------------------------------------------------------------- the node
class KnowledgeBaseNode:
    """Every service call runs under the knowledge base's lock: rospy serves each call on its own
    thread, and an update must never interleave with another update or a query. An update's
    items are converted from messages before the lock is taken (they touch no shared state)."""

    # the most knowledge items one update_array may carry (~max_update_array)
    max_update_array: int = MAX_UPDATE_ARRAY

    def __init__(self, kb: KnowledgeBase, warnings: Optional[WarningLimiter] = None,
                 max_update_array: int = MAX_UPDATE_ARRAY) -> None:
        self.kb = kb
        self.lock = kb.lock
        self.warnings = warnings or WarningLimiter()
        self.max_update_array = max_update_array
        kb.warn = self._warn_text
        self.status = rospy.Publisher("~status/update", StatusUpdate, queue_size=10, latch=True)
        d = kb.domain

        def serve(name: str, kind: Any, handler: Callable[[Msg], Msg]) -> None:
            rospy.Service(name, kind, self._serialised(handler))
        serve("~domain/name", GetDomainNameService, lambda r: GetDomainNameServiceResponse(domain_name=d.name))
        serve("~domain/types", GetDomainTypeService, lambda r: replies.types_response(d))
        serve("~domain/predicates", GetDomainAttributeService, lambda r: replies.formulas_response(list(d.predicates.items())))
        serve("~domain/functions", GetDomainAttributeService, lambda r: replies.formulas_response(list(d.functions.items())))
        serve("~domain/operators", GetDomainOperatorService, lambda r: replies.operators_response(d))
        serve("~domain/operator_details", GetDomainOperatorDetailsService, self.operator_details)
        serve("~domain/predicate_details", GetDomainPredicateDetailsService, self.predicate_details)
        serve("~state/instances", GetInstanceService, self.instances)
        serve("~state/propositions", GetAttributeService, self.propositions)
        serve("~state/functions", GetAttributeService, self.functions)
        serve("~state/timed_knowledge", GetAttributeService, lambda r: GetAttributeServiceResponse(attributes=[]))
        serve("~state/goals", GetAttributeService, self.goals)
        serve("~state/metric", GetMetricService, self.metric)
        serve("~query_state", KnowledgeQueryService, self.query)
        # converted outside the lock (a large array must not hold every query), applied under it
        rospy.Service("~update", KnowledgeUpdateService, self.update)
        rospy.Service("~update_array", KnowledgeUpdateServiceArray, self.update_array)
        serve("~clear", Empty, self.clear)
        serve("~update_sensed_predicates", SetNamedBool, self.set_sensed)
        serve("~update_constraints_oneof", KnowledgeUpdateServiceArray, self.add_one_of)
        self.publish_status("initial state")

    def _warn_text(self, text: str) -> None:
        self.warnings.warn("%s", text)

    def _serialised(self, handler: Callable[[Msg], Msg]) -> Callable[[Msg], Msg]:
        def call(req: Msg) -> Msg:
            with self.lock:
                return handler(req)
        return call

    def publish_status(self, client: str) -> None:
        self.status.publish(StatusUpdate(last_update_client=client, last_update_time=rospy.Time.now()))

    def operator_details(self, req: Msg) -> Msg:
        res = replies.operator_details_response(self.kb.domain, req.name.strip().lower())
        if res is None:
            self.warnings.warn("domain/operator_details: unknown operator '%s'", req.name)
            return GetDomainOperatorDetailsServiceResponse()
        return res

    def predicate_details(self, req: Msg) -> Msg:
        name = req.name.strip().lower()
        res = replies.predicate_details_response(self.kb.domain, name, self.kb.is_sensed(name))
        if res is None:
            self.warnings.warn("domain/predicate_details: unknown predicate '%s'", req.name)
            return GetDomainPredicateDetailsServiceResponse()
        return res

    def set_sensed(self, req: Msg) -> Msg:
        try:
            self.kb.set_sensed(req.name, req.value)
        except KnowledgeError as e:
            self.warnings.warn("update_sensed_predicates refused: %s", str(e))
            return SetNamedBoolResponse(success=False)
        return SetNamedBoolResponse(success=True)

    def add_one_of(self, req: Msg) -> Msg:
        """Upstream's update_constraints_oneof: the items are ground facts of which one holds
        (their update_type is not read, as upstream does not read it)."""
        try:
            holding = self.kb.add_one_of([query_from_item(item) for item in req.knowledge])
        except KnowledgeError as e:
            self.warnings.warn("update_constraints_oneof refused: %s", str(e))
            return KnowledgeUpdateServiceArrayResponse(success=False)
        if holding > 1:
            self.warnings.warn("update_constraints_oneof: %d of the constraint's %d facts hold "
                               "already", holding, len(req.knowledge))
        return KnowledgeUpdateServiceArrayResponse(success=True)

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
        return GetInstanceServiceResponse(instances=self._safe("state/instances", lambda: self.kb.instances_of(
            req.type_name.strip().lower(), bool(req.include_subtypes), bool(req.include_constants))))

    def propositions(self, req: Msg) -> Msg:
        facts = self._safe("state/propositions", lambda: self.kb.facts(req.predicate_name.strip().lower()))
        return replies.facts_response(self.kb.domain, facts)

    def functions(self, req: Msg) -> Msg:
        values = self._safe("state/functions",
                            lambda: self.kb.function_values(req.predicate_name.strip().lower()))
        return replies.functions_response(self.kb.domain, values)

    def goals(self, req: Msg) -> Msg:
        # every goal literal whatever predicate_name says, as upstream's getGoals answers
        # (its KnowledgeBaseTests ask with a name and expect them all)
        return replies.goals_response(self.kb.domain, self.kb.goal_literals())

    def metric(self, req: Msg) -> Msg:
        try:
            return replies.metric_response(self.kb.metric_expression())
        except PddlError as e:   # the checks on every update keep this from happening
            self.warnings.warn("state/metric: the stored metric does not parse: %s", str(e))
            return GetMetricServiceResponse()

    def query(self, req: Msg) -> Msg:
        try:
            queries: List[Query] = [query_from_item(item) for item in req.knowledge]
            answers = self.kb.query(queries)
        except KnowledgeError as e:
            self.warnings.warn("query_state: %s", str(e))
            return replies.query_refused_response(req.knowledge)
        return replies.query_response(req.knowledge, answers)

    def _apply(self, what: str, pairs: Sequence[Tuple[int, Msg]]) -> bool:
        try:
            updates = [update_from_msg(t, item) for t, item in pairs]
            with self.lock:
                self.kb.apply_all(updates)
                self.publish_status(what)
        except KnowledgeError as e:
            self.warnings.warn("%s refused: %s", what, str(e))
            return False
        return True

    def update(self, req: Msg) -> Msg:
        return KnowledgeUpdateServiceResponse(success=self._apply("update", [(req.update_type, req.knowledge)]))

    def update_array(self, req: Msg) -> Msg:
        if len(req.knowledge) > self.max_update_array:
            self.warnings.warn("update_array refused: %d knowledge items, more than "
                               "~max_update_array %d (send them in several calls)",
                               len(req.knowledge), self.max_update_array)
            return KnowledgeUpdateServiceArrayResponse(success=False)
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
    raw = rospy.get_param("~max_update_array", MAX_UPDATE_ARRAY)
    limit = raw if isinstance(raw, int) and not isinstance(raw, bool) else 0
    if limit < 1:
        rospy.logfatal("rosplan_knowledge_base: ~max_update_array must be an integer >= 1, got %r", raw)
        raise SystemExit(1)
    KnowledgeBaseNode(KnowledgeBase(domain, problem), warnings, limit)
    rospy.loginfo("rosplan_knowledge_base: domain '%s' from %s%s", domain.name, domain_path,
                  ", initial state from %s" % problem_path if problem_path else "")
    rospy.spin()
