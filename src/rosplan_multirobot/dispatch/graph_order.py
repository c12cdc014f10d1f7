"""The plan graph as the graph dispatcher and the lower bound use it.

The graph itself is built once, by rosplan_multirobot.planning.graph (build_plan_graph); here it
is only read. Edges into end nodes are dropped: a dispatcher cannot make an action end later,
the robot decides that; the plan-start node is always satisfied.
"""
from rosplan_multirobot.planning.graph import ACTION_END, ACTION_START, CONDITION, INTERFERENCE

from .plan import Precedence

ORDERING_KINDS = (CONDITION, INTERFERENCE)


def precedences_from_plan_graph(graph):
    """Precedences from a PlanGraph, node ids looked up in its nodes (not assumed 2i+1 / 2i+2:
    a graph read back from an EsterelPlan message keeps the sender's ids)."""
    events = {node.node_id: (node.action_index, "start" if node.kind == ACTION_START else "end")
              for node in graph.nodes if node.kind in (ACTION_START, ACTION_END)}
    out = []
    for edge in graph.edges:
        src, dst = events.get(edge.source), events.get(edge.sink)
        if (edge.kind in ORDERING_KINDS and src is not None and dst is not None
                and dst[1] == "start" and src[0] != dst[0]):
            out.append(Precedence(src[0], src[1], dst[0], edge.kind))
    return out


def lower_bound(graph, durations):
    """Longest path through the partial order with the realised durations: no dispatcher that
    respects the plan's causal links and threats can finish earlier."""
    return graph.critical_path_length(durations)
