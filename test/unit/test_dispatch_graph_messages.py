"""The graph mode's precedences as the ROS dispatcher gets them: from an EsterelPlan message."""
import pytest

pytest.importorskip("rosplan_dispatch_msgs.msg", reason="generated messages need `make build`")

from dispatch_helpers import load_seed  # noqa: E402

from rosplan_multirobot.dispatch.graph_order import precedences_from_plan_graph  # noqa: E402
from rosplan_multirobot.planning.graph import build_plan_graph  # noqa: E402
from rosplan_multirobot.ros.convert.plan_conversion import (  # noqa: E402
    complete_plan,
    complete_plan_from_esterel,
    esterel_plan,
    graph_from_esterel,
)


def as_tuples(precedences):
    return sorted((p.source, p.source_event, p.sink, p.kind) for p in precedences)


@pytest.mark.parametrize("seed", ["sim1", "blocks", "rover_quality"])
def test_precedences_survive_the_message_round_trip(seed):
    domain, problem, steps = load_seed(seed)
    graph = build_plan_graph(domain, problem, steps)
    back = graph_from_esterel(domain, esterel_plan(domain, graph, plan_id=4))
    assert as_tuples(precedences_from_plan_graph(back)) == as_tuples(precedences_from_plan_graph(graph))


def test_sim1_interference_from_a_message_with_other_node_ids():
    # A sender numbering nodes its own way (here: ids + 100): the ids are looked up, not assumed.
    domain, problem, steps = load_seed("sim1")
    message = esterel_plan(domain, build_plan_graph(domain, problem, steps))
    for node in message.nodes:
        node.node_id += 100
    for edge in message.edges:
        edge.source_ids = [i + 100 for i in edge.source_ids]
        edge.sink_ids = [i + 100 for i in edge.sink_ids]
    got = as_tuples(precedences_from_plan_graph(graph_from_esterel(domain, message)))
    assert (4, "end", 5, "interference") in got      # close_door waits for the crossing's end
    assert (0, "end", 2, "condition") in got          # open_door after robot1 reached wp3
    assert all(sink != 0 and sink != 1 for _, _, sink, _ in got)   # the first gotos wait for nothing


@pytest.mark.parametrize("seed", ["sim1", "rover_quality"])
def test_the_complete_plan_read_from_an_esterel_plan_is_the_parsers(seed):
    # upstream's esterel parser sends only the EsterelPlan on its plan topic: the esterel
    # dispatcher (~plan_topic_type esterel) reads the plan back from its start nodes
    domain, problem, steps = load_seed(seed)
    message = esterel_plan(domain, build_plan_graph(domain, problem, steps), plan_id=7)
    message.nodes.reverse()          # the order of the nodes does not matter, the action ids do
    assert complete_plan_from_esterel(message) == complete_plan(domain, steps, plan_id=7)
