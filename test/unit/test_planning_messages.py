"""PlanStep / PlanGraph <-> ActionDispatch, CompletePlan, EsterelPlan (needs the built messages)."""
import os

import pytest

msg = pytest.importorskip("rosplan_dispatch_msgs.msg", reason="generated messages need `make build`")

from rosplan_multirobot.pddl import load_domain, load_problem  # noqa: E402
from rosplan_multirobot.planning import build_plan_graph, read_plan_output, to_plan_steps  # noqa: E402
from rosplan_multirobot.ros.convert.plan_conversion import (  # noqa: E402
    PlanMessageError,
    complete_plan,
    dispatch_to_step,
    esterel_plan,
    graph_from_esterel,
)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def seed():
    domain = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))
    problem = load_problem(os.path.join(ROOT, "domains", "doors", "sim1.pddl"), domain)
    with open(os.path.join(ROOT, "test", "unit", "data", "planner_outputs", "popf_sim1_seed.txt")) as f:
        steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
    return domain, steps, build_plan_graph(domain, problem, steps)


def test_complete_plan_keys_ids_and_times(seed):
    domain, steps, _ = seed
    plan = complete_plan(domain, steps, plan_id=3).plan
    assert [a.action_id for a in plan] == list(range(7)) and {a.plan_id for a in plan} == {3}
    close = plan[5]
    assert close.name == "close_door"
    assert [(kv.key, kv.value) for kv in close.parameters] == [
        ("v", "robot1"), ("d", "b"), ("w", "wp6"), ("from", "wp5"), ("to", "wp8")]
    assert close.dispatch_time == pytest.approx(25.002, abs=1e-5) and close.duration == 5.0


def test_dispatch_round_trip_and_missing_key(seed):
    domain, steps, _ = seed
    message = complete_plan(domain, steps).plan[3]
    assert dispatch_to_step(domain, message).args == ("robot1", "wp3", "wp6")
    del message.parameters[1]
    with pytest.raises(PlanMessageError, match="parameter key\\(s\\) from missing"):
        dispatch_to_step(domain, message)


def test_esterel_plan_nodes_and_edges(seed):
    domain, _, graph = seed
    message = esterel_plan(domain, graph)
    assert len(message.nodes) == 15 and message.nodes[0].node_type == msg.EsterelPlanNode.PLAN_START
    edge = next(e for e in message.edges if (e.source_ids, e.sink_ids) == ([10], [11]))
    assert edge.edge_type == msg.EsterelPlanEdge.INTERFERENCE_EDGE
    assert edge.edge_id in message.nodes[11].edges_in and edge.edge_id in message.nodes[10].edges_out


def test_esterel_round_trip_keeps_the_order(seed):
    domain, steps, graph = seed
    back = graph_from_esterel(domain, esterel_plan(domain, graph))
    assert [(e.kind, e.source, e.sink) for e in back.edges] == [(e.kind, e.source, e.sink) for e in graph.edges]
    assert [s.name for s in back.steps] == [s.name for s in steps]
    assert back.critical_path_length() == pytest.approx(35.0, abs=1e-4)
