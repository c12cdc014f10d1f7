"""A client of the knowledge base node: a KnowledgeBase (knowledge/protocol.py: state, facts,
function values, goals, instances, metric, literals_hold, apply_all, as the in-process core
knowledge base has them) over its services, plus the domain's operators and query_state.

Every call answers within the client's deadline or raises KnowledgeBaseUnavailable naming the
service and why (rospy's own service calls have no deadline: a stopped node would block the
caller forever). An update the knowledge base refuses raises KnowledgeBaseRefused; an answer
that does not convert raises KnowledgeBaseError. Items become atoms by parameter name (see
knowledge_msgs): the client reads the predicates' and functions' signatures once from the
domain services and again when an item names one it does not know.
"""
import concurrent.futures
import threading
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import rospy
from rosplan_knowledge_msgs.msg import KnowledgeItem
from rosplan_knowledge_msgs.srv import (
    GetAttributeService,
    GetDomainAttributeService,
    GetDomainNameService,
    GetDomainOperatorDetailsService,
    GetDomainPredicateDetailsService,
    GetDomainTypeService,
    GetInstanceService,
    GetMetricService,
    KnowledgeQueryService,
    KnowledgeUpdateServiceArray,
    KnowledgeUpdateServiceArrayRequest,
)

from rosplan_multirobot.knowledge import Query, Update
from rosplan_multirobot.knowledge.base import GoalLiteral
from rosplan_multirobot.knowledge.protocol import KnowledgeUnavailable
from rosplan_multirobot.pddl import And, Domain, State
from rosplan_multirobot.pddl.model import Signature
from rosplan_multirobot.pddl.state import AtomKey
from rosplan_multirobot.ros.adapters.liveness import bounded_call
from rosplan_multirobot.ros.convert.knowledge_msgs import (
    Msg,
    OperatorEffects,
    atom_from_item,
    fact_query,
    formula_pairs,
    goal_condition,
    literal_from_item,
    operator_from_msg,
    parameter_names,
    query_item,
    tokens_text,
    update_msg,
)

# (service name, service type) -> a callable that calls it (rospy.ServiceProxy, or a fake)
ProxyFactory = Callable[[str, Any], Callable[..., Msg]]
# (service name, timeout) -> None once the service is advertised; raises rospy.ROSException
Waiter = Callable[[str, float], None]


class KnowledgeBaseError(KnowledgeUnavailable):
    """A call to the knowledge base node did not give a usable answer: `service` says which
    call, `why` what went wrong. A KnowledgeUnavailable (knowledge/protocol.py), as the
    dispatcher and the action lifecycle expect of any KnowledgeBase."""

    def __init__(self, service: str, why: str) -> None:
        super().__init__("%s: %s" % (service, why))
        self.service = service
        self.why = why


class KnowledgeBaseUnavailable(KnowledgeBaseError):
    """The knowledge base did not answer in time, is not advertised, or the call failed."""


class KnowledgeBaseRefused(KnowledgeBaseError):
    """The knowledge base answered and refused the update (its log says why); nothing changed."""


def _ros_proxy(name: str, srv_type: Any) -> Callable[..., Msg]:
    proxy: Callable[..., Msg] = rospy.ServiceProxy(name, srv_type)
    return proxy


class PersistentProxy:
    """A service proxy that keeps its connection (rospy's persistent=True), for a client that
    calls often: a call costs its request and answer, where each call of a plain proxy first
    asks the master where the service is, connects and exchanges headers (the dispatcher reads
    the state, two calls, at every feedback; with 50 robots those reads were most of its
    latency). Calls on one proxy take turns; the client drops a proxy whose call failed or ran
    out of time, and the next call connects again (to a restarted knowledge base too)."""

    def __init__(self, name: str, srv_type: Any) -> None:
        self.resolved_name = name       # bounded_call names the service by it
        self._proxy = rospy.ServiceProxy(name, srv_type, persistent=True)
        self._lock = threading.Lock()

    def __call__(self, *args: Any) -> Msg:
        with self._lock:
            answer: Msg = self._proxy(*args)
            return answer

    def close(self) -> None:
        """Close the connection (a call still running on it fails)."""
        self._proxy.close()


def _ros_wait(name: str, timeout: float) -> None:
    rospy.wait_for_service(name, timeout=timeout)


class KnowledgeBaseClient:
    """The knowledge base node `kb` (an absolute node name) through its services.

    `timeout`: wall seconds each call may take. With `wait`, the first call of each service
    waits (within that deadline) for the service to be advertised; without, a service that is
    not there fails at once."""

    def __init__(self, kb: str, timeout: float = 5.0, wait: bool = False,
                 proxy_factory: ProxyFactory = _ros_proxy, waiter: Waiter = _ros_wait) -> None:
        self.kb = "/" + kb.strip("/")
        self.timeout = timeout
        self.wait = wait
        self._make_proxy = proxy_factory
        self._waiter = waiter
        self._lock = threading.Lock()
        self._proxies: Dict[str, Callable[..., Msg]] = {}
        self._predicates: Dict[str, List[str]] = {}
        self._functions: Dict[str, List[str]] = {}
        # the client's own threads: clients in one process (a fleet host's robots) do not wait
        # for each other's calls, and a call left behind by its deadline holds only this client's
        self._executor = concurrent.futures.ThreadPoolExecutor(max_workers=4, thread_name_prefix="kb-client")

    # ------------------------------------------------------------ calls
    def service(self, name: str) -> str:
        """The full name of one of the knowledge base's services ('state/goals')."""
        return self.kb + "/" + name

    def call(self, name: str, srv_type: Any, *args: Any, timeout: Optional[float] = None) -> Msg:
        """The answer of service `name` (relative to the knowledge base) to args, within
        `timeout` (the client's deadline by default); KnowledgeBaseUnavailable otherwise."""
        full = self.service(name)
        deadline = self.timeout if timeout is None else timeout
        with self._lock:
            proxy = self._proxies.get(name)
        try:
            if proxy is None:
                if self.wait:
                    self._waiter(full, deadline)
                proxy = self._make_proxy(full, srv_type)
                with self._lock:
                    self._proxies[name] = proxy
            return bounded_call(proxy, deadline, *args, executor=self._executor)
        except (rospy.ServiceException, rospy.ROSException) as e:
            if proxy is not None:
                self._forget(name, proxy)
            raise KnowledgeBaseUnavailable(full, str(e) or type(e).__name__) from e

    def _forget(self, name: str, proxy: Callable[..., Msg]) -> None:
        """Drop a proxy whose call failed or is still running past its deadline, so that no
        later call shares its connection; the next call makes a new one."""
        with self._lock:
            if self._proxies.get(name) is proxy:
                del self._proxies[name]
        close = getattr(proxy, "close", None)
        if close is not None:
            close()

    def wait_for(self, name: str, timeout: float) -> None:
        """Return once service `name` is advertised; KnowledgeBaseUnavailable after `timeout`."""
        full = self.service(name)
        try:
            self._waiter(full, timeout)
        except rospy.ROSException as e:
            raise KnowledgeBaseUnavailable(full, str(e) or "not advertised within %.1f s" % timeout) from e

    # ------------------------------------------------------------ the domain
    def domain(self) -> Domain:
        """The knowledge base's domain as far as problems need it: name, types, predicates and
        functions (no actions, no constants)."""
        name = self.call("domain/name", GetDomainNameService).domain_name
        types = self.call("domain/types", GetDomainTypeService)
        if len(types.types) != len(types.super_types):
            raise KnowledgeBaseError(self.service("domain/types"), "%d types but %d super types" % (
                len(types.types), len(types.super_types)))
        parents = {t: (s or "object") for t, s in zip(types.types, types.super_types, strict=True)}
        predicates = self._signatures("domain/predicates")
        functions = self._signatures("domain/functions")
        self._remember(predicates, functions)
        return Domain(name, [], parents, {}, predicates, functions, {})

    def _signatures(self, name: str) -> Dict[str, Signature]:
        return {f.name: formula_pairs(f) for f in self.call(name, GetDomainAttributeService).items}

    def _remember(self, predicates: Dict[str, Signature], functions: Dict[str, Signature]) -> None:
        with self._lock:
            self._predicates = {n: parameter_names(s) for n, s in predicates.items()}
            self._functions = {n: parameter_names(s) for n, s in functions.items()}

    def _keys(self, names: Sequence[str], function: bool) -> Dict[str, List[str]]:
        """Parameter names of predicates (functions), by name; read again from the domain
        services when one of `names` is not known yet."""
        with self._lock:
            table = self._functions if function else self._predicates
        if any(name not in table for name in names):
            self._remember(self._signatures("domain/predicates"), self._signatures("domain/functions"))
            with self._lock:
                table = self._functions if function else self._predicates
        return table

    def operator(self, name: str) -> Optional[OperatorEffects]:
        """The operator's literal conditions and effects; None when the domain has no such operator."""
        return operator_from_msg(self.call("domain/operator_details", GetDomainOperatorDetailsService, name).op)

    def predicate_parameters(self, name: str) -> List[str]:
        """The parameter names of a predicate (empty for an unknown one)."""
        answer = self.call("domain/predicate_details", GetDomainPredicateDetailsService, name)
        return [kv.key for kv in answer.predicate.typed_parameters]

    # ------------------------------------------------------------ reading
    def _atoms(self, service: str, kind: int, items: Sequence[Msg]) -> List[Tuple[AtomKey, Msg]]:
        items = [i for i in items if i.knowledge_type == kind]
        keys = self._keys([i.attribute_name for i in items], function=kind == KnowledgeItem.FUNCTION) if items else {}
        try:
            return [(atom_from_item(i, keys.get(i.attribute_name)), i) for i in items]
        except ValueError as e:
            raise KnowledgeBaseError(self.service(service), "bad answer: %s" % e) from e

    def facts(self, predicate: str = "", in_kb_order: bool = False) -> List[AtomKey]:
        """The true facts (of one predicate, or all), sorted, or with in_kb_order in the order
        the knowledge base answers (the order they were added)."""
        items = self.call("state/propositions", GetAttributeService, predicate).attributes
        facts = [a for a, i in self._atoms("state/propositions", KnowledgeItem.FACT, items) if not i.is_negative]
        return facts if in_kb_order else sorted(facts)

    def function_values(self, name: str = "") -> List[Tuple[AtomKey, float]]:
        """The functions' values (of one function, or all), sorted."""
        items = self.call("state/functions", GetAttributeService, name).attributes
        return sorted((a, float(i.function_value))
                      for a, i in self._atoms("state/functions", KnowledgeItem.FUNCTION, items))

    def state(self) -> State:
        """The facts and function values now."""
        return State(set(self.facts()), dict(self.function_values()))

    def goal_literals(self, predicate: str = "") -> List[GoalLiteral]:
        """The goal's (positive, atom) literals, in the knowledge base's order."""
        items = self.call("state/goals", GetAttributeService, predicate).attributes
        facts = [i for i in items if i.knowledge_type == KnowledgeItem.FACT]
        keys = self._keys([i.attribute_name for i in facts], function=False) if facts else {}
        try:
            return [literal_from_item(i, keys.get(i.attribute_name)) for i in facts]
        except ValueError as e:
            raise KnowledgeBaseError(self.service("state/goals"), "bad answer: %s" % e) from e

    def goal(self) -> And:
        """The goal as a conjunction of its literals."""
        return goal_condition(self.goal_literals())

    def instances_of(self, type_name: str = "", include_subtypes: bool = True,
                     include_constants: bool = True) -> List[str]:
        """The instances of a type (every one when empty), as state/instances answers."""
        answer = self.call("state/instances", GetInstanceService, type_name, include_constants,
                           include_subtypes)
        return list(answer.instances)

    def metric(self) -> Optional[Tuple[str, str]]:
        """(direction, expression text) of the metric, or None."""
        item = self.call("state/metric", GetMetricService).metric
        if not item.optimization or not item.expr.tokens:
            return None
        try:
            return item.optimization, tokens_text(item.expr.tokens)
        except ValueError as e:
            raise KnowledgeBaseError(self.service("state/metric"), "bad metric expression: %s" % e) from e

    def query(self, queries: Sequence[Query]) -> List[bool]:
        """Whether each query holds, in order (query_state)."""
        if not queries:
            return []
        answer = self.call("query_state", KnowledgeQueryService, [query_item(q) for q in queries])
        if len(answer.results) != len(queries):
            raise KnowledgeBaseError(self.service("query_state"), "%d results for %d queries" % (
                len(answer.results), len(queries)))
        return [bool(r) for r in answer.results]

    def literals_hold(self, literals: Sequence[GoalLiteral]) -> List[bool]:
        """Whether each (positive, atom) literal holds, in order (query_state)."""
        keys = self._keys([atom[0] for _, atom in literals], function=False) if literals else {}
        return self.query([fact_query(lit, keys.get(lit[1][0], ())) for lit in literals])

    # ------------------------------------------------------------ updates
    def apply_all(self, updates: Sequence[Update], timeout: Optional[float] = None) -> None:
        """Apply every update or none (update_array); KnowledgeBaseRefused when the knowledge
        base refuses them, ValueError for an update no KnowledgeItem can carry."""
        if not updates:
            return
        req = KnowledgeUpdateServiceArrayRequest()
        pairs = [update_msg(u) for u in updates]
        # uint8[] is bytes in rospy: build the list, then assign
        req.update_type = [code for code, _ in pairs]
        req.knowledge = [item for _, item in pairs]
        if not self.call("update_array", KnowledgeUpdateServiceArray, req, timeout=timeout).success:
            raise KnowledgeBaseRefused(self.service("update_array"),
                                       "%d update%s refused (see the knowledge base's log)"
                                       % (len(updates), "" if len(updates) == 1 else "s"))
