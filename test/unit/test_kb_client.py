"""The knowledge-base client answers as the in-process knowledge base does, within its deadline.

The services are the knowledge base node's own handlers, called through fake proxies (no master)."""
import threading
import time

import pytest
import rospy
from diagnostic_msgs.msg import KeyValue
from pddl_plans import load
from rosplan_knowledge_msgs import srv

from rosplan_multirobot.knowledge import KnowledgeBase, Update
from rosplan_multirobot.knowledge.base import KnowledgeKind, UpdateOp
from rosplan_multirobot.ros.adapters.kb_client import (
    KnowledgeBaseClient,
    KnowledgeBaseError,
    KnowledgeBaseRefused,
    KnowledgeBaseUnavailable,
)
from rosplan_multirobot.ros.adapters.kb_snapshot import snapshot
from rosplan_multirobot.ros.adapters.log_limit import WarningLimiter
from rosplan_multirobot.ros.convert.knowledge_answers import formulas_response, types_response
from rosplan_multirobot.ros.nodes.knowledge_base import KnowledgeBaseNode

SERVICES = {
    "domain/name": "name", "domain/types": "types", "domain/predicates": "predicates",
    "domain/functions": "functions", "domain/operator_details": "operator_details",
    "domain/predicate_details": "predicate_details", "state/instances": "instances",
    "state/propositions": "propositions", "state/functions": "functions_state", "state/goals": "goals",
    "state/metric": "metric", "query_state": "query", "update_array": "update_array",
}


class FakeServices:
    """Service proxies that call a KnowledgeBaseNode's handlers directly."""

    def __init__(self, kb):
        node = KnowledgeBaseNode.__new__(KnowledgeBaseNode)
        node.kb, node.lock, node.warnings = kb, kb.lock, WarningLimiter()
        node.publish_status = lambda client: None
        d = kb.domain
        self.handlers = {
            "domain/name": lambda r: srv.GetDomainNameServiceResponse(domain_name=d.name),
            "domain/types": lambda r: types_response(d),
            "domain/predicates": lambda r: formulas_response(list(d.predicates.items())),
            "domain/functions": lambda r: formulas_response(list(d.functions.items())),
            "domain/operator_details": node.operator_details,
            "domain/predicate_details": node.predicate_details,
            "state/instances": node.instances, "state/propositions": node.propositions,
            "state/functions": node.functions, "state/goals": node.goals, "state/metric": node.metric,
            "query_state": node.query, "update_array": node.update_array,
        }
        self.calls = []
        self.made = []

    def proxy(self, name, srv_type):
        self.made.append(name)
        relative = name.split("/", 2)[2]
        handler = self.handlers[relative]

        def call(*args):
            self.calls.append(relative)
            if len(args) == 1 and isinstance(args[0], srv_type._request_class):
                req = args[0]
            else:
                req = srv_type._request_class(*args)
            return handler(req)
        return call


def _formula(name, pairs):
    from rosplan_multirobot.ros.convert.knowledge_msgs import formula
    return formula(name, pairs)


def client_for(domain="doors", problem="sim1", **kw):
    dom, prob = load(domain, problem)
    kb = KnowledgeBase(dom, prob)
    fake = FakeServices(kb)
    return kb, fake, KnowledgeBaseClient("rosplan_knowledge_base", proxy_factory=fake.proxy, **kw)


@pytest.mark.parametrize("domain,problem", [("doors", "sim1"), ("rover", "problem"), ("travel", "problem_min")])
def test_the_client_reads_what_the_in_process_knowledge_base_holds(domain, problem):
    kb, _, client = client_for(domain, problem)
    assert client.facts() == sorted(kb.facts())
    assert client.facts(in_kb_order=True) == kb.facts()       # the order they were added
    assert client.function_values() == kb.function_values()
    assert client.state().facts == kb.current.facts and client.state().fluents == kb.current.fluents
    assert client.goal_literals() == kb.goal_literals()
    assert client.goal().literals() == kb.goal().literals() and client.goal().literals()
    assert client.instances_of() == kb.instances_of()
    assert (client.metric() is None) == (kb.metric() is None)


def test_state_goals_answers_every_goal_whatever_predicate_name_says():
    """As upstream's KnowledgeBase::getGoals: the name is not a filter."""
    kb, fake, _ = client_for("doors", "sim1")
    every = fake.handlers["state/goals"](srv.GetAttributeServiceRequest(predicate_name="")).attributes
    named = fake.handlers["state/goals"](srv.GetAttributeServiceRequest(
        predicate_name="robot_at")).attributes
    assert len(every) == len(kb.goal_literals()) > 0 and named == every
    assert {i.attribute_name for i in named} != {"robot_at"}


def test_the_problem_snapshot_has_every_object_with_its_most_specific_type():
    kb, _, client = client_for("doors", "sim1")
    domain, objects, state, goals, metric, fact_order = snapshot(client)
    constants = kb.domain.constants
    assert objects == {o: t for o, t in kb.instances.items() if o not in constants}
    assert domain.predicates == kb.domain.predicates and domain.name == kb.domain.name
    assert state.facts == kb.current.facts and goals == kb.goal_literals()
    assert fact_order == kb.facts()


def test_apply_all_changes_the_knowledge_base_and_a_refusal_changes_nothing():
    kb, _, client = client_for()
    client.apply_all([Update(op=UpdateOp.REMOVE_KNOWLEDGE, kind=KnowledgeKind.FACT, name="robot_at",
                             values=[("v", "robot1"), ("wp", "wp1")]),
                      Update(op=UpdateOp.ADD_KNOWLEDGE, kind=KnowledgeKind.FACT, name="robot_at",
                             values=[("wp", "wp2"), ("v", "robot1")])])
    assert ("robot_at", "robot1", "wp2") in kb.current.facts
    assert ("robot_at", "robot1", "wp1") not in kb.current.facts
    before = set(kb.current.facts)
    with pytest.raises(KnowledgeBaseRefused, match="/rosplan_knowledge_base/update_array"):
        client.apply_all([Update(op=UpdateOp.REMOVE_KNOWLEDGE, kind=KnowledgeKind.FACT, name="robot_at",
                                 values=[("v", "robot1"), ("wp", "wp2")]),
                          Update(op=UpdateOp.ADD_KNOWLEDGE, kind=KnowledgeKind.FACT, name="robot_at",
                                 values=[("v", "nobody"), ("wp", "wp2")])])
    assert kb.current.facts == before


def test_literals_hold_and_queries_answer_per_literal():
    kb, _, client = client_for()
    assert client.literals_hold([(True, ("robot_at", "robot1", "wp1")), (False, ("robot_at", "robot1", "wp1")),
                                 (True, ("robot_at", "robot2", "wp1"))]) == [True, False, False]
    assert client.literals_hold([]) == []


def test_facts_are_read_by_parameter_name_even_when_the_answer_lists_values_in_another_order():
    kb, fake, client = client_for()
    serve = fake.handlers["state/propositions"]

    def reversed_values(req):
        answer = serve(req)
        for item in answer.attributes:
            item.values = list(reversed(item.values))
        return answer
    fake.handlers["state/propositions"] = reversed_values
    assert client.facts() == sorted(kb.facts())


def test_operators_and_predicate_parameters_come_from_the_domain_services():
    kb, _, client = client_for()
    op = client.operator("goto_waypoint")
    assert op is not None and op.parameters == [p for p, _ in kb.domain.actions["goto_waypoint"].parameters]
    assert client.operator("fly") is None
    assert client.predicate_parameters("robot_at") == [p for p, _ in kb.domain.predicates["robot_at"]]


def test_a_service_that_does_not_answer_in_time_is_unavailable_and_named():
    release = threading.Event()

    def factory(name, srv_type):
        def hang(*args):
            release.wait(5.0)
        return hang
    client = KnowledgeBaseClient("/kb", timeout=0.2, proxy_factory=factory)
    started = time.monotonic()
    try:
        with pytest.raises(KnowledgeBaseUnavailable, match="/kb/state/goals: .*no answer within 0.2 s") as info:
            client.goal_literals()
        assert time.monotonic() - started < 2.0
        assert info.value.service == "/kb/state/goals"
    finally:
        release.set()


def test_a_failing_service_call_is_unavailable_with_the_cause_chained():
    def factory(name, srv_type):
        def fail(*args):
            raise rospy.ServiceException("service [%s] unavailable" % name)
        return fail
    client = KnowledgeBaseClient("/kb", proxy_factory=factory)
    with pytest.raises(KnowledgeBaseUnavailable, match=r"/kb/state/metric: service \[/kb/state/metric\]") as info:
        client.metric()
    assert isinstance(info.value.__cause__, rospy.ServiceException)


def test_a_proxy_whose_call_failed_is_closed_and_the_next_call_connects_anew():
    made, closed = [], []

    class Connection:
        """A persistent proxy's stand-in: the first one breaks (a restarted knowledge base)."""

        def __init__(self, name, srv_type):
            self.broken = not made
            made.append(self)

        def __call__(self, *args):
            if self.broken:
                raise rospy.ServiceException("transport error completing service call")
            return srv.GetMetricServiceResponse()

        def close(self):
            closed.append(self)
    client = KnowledgeBaseClient("/kb", proxy_factory=Connection)
    with pytest.raises(KnowledgeBaseUnavailable, match="transport error"):
        client.metric()
    assert closed == made and len(made) == 1
    assert client.metric() is None and client.metric() is None
    assert len(made) == 2 and closed == made[:1]     # the new connection is kept


def test_with_wait_the_first_call_of_each_service_waits_for_it_once():
    kb, fake, _ = client_for()
    waited = []
    client = KnowledgeBaseClient("/rosplan_knowledge_base", proxy_factory=fake.proxy,
                                 waiter=lambda name, timeout: waited.append((name, timeout)), wait=True,
                                 timeout=3.0)
    client.goal_literals()
    client.goal_literals()
    assert waited.count(("/rosplan_knowledge_base/state/goals", 3.0)) == 1


def test_a_service_never_advertised_is_unavailable_and_not_remembered():
    kb, fake, _ = client_for()

    def never(name, timeout):
        raise rospy.ROSException("timeout exceeded while waiting for service %s" % name)
    client = KnowledgeBaseClient("/rosplan_knowledge_base", proxy_factory=fake.proxy, waiter=never, wait=True)
    for _ in range(2):
        with pytest.raises(KnowledgeBaseUnavailable, match="state/metric: timeout exceeded"):
            client.metric()
    assert fake.made == []


def test_a_malformed_answer_is_an_error_naming_the_service():
    kb, fake, client = client_for()
    serve = fake.handlers["state/propositions"]

    def lacking(req):
        answer = srv.GetAttributeServiceResponse()
        answer.attributes = [i for i in serve(req).attributes if i.attribute_name == "robot_at"][:1]
        answer.attributes[0].values = [KeyValue("v", "robot1")]
        return answer
    fake.handlers["state/propositions"] = lacking
    with pytest.raises(KnowledgeBaseError, match="state/propositions: bad answer: fact 'robot_at' lacks"):
        client.facts()


def test_one_client_left_waiting_does_not_hold_up_another():
    release = threading.Event()

    def hanging(name, srv_type):
        def hang(*args):
            release.wait(5.0)
        return hang
    kb, fake, healthy = client_for()
    stuck = KnowledgeBaseClient("/kb", timeout=0.1, proxy_factory=hanging)
    try:
        for _ in range(6):          # more calls left behind than a client has threads
            with pytest.raises(KnowledgeBaseUnavailable):
                stuck.metric()
        started = time.monotonic()
        assert healthy.goal_literals() == kb.goal_literals()
        assert time.monotonic() - started < 1.0
    finally:
        release.set()
