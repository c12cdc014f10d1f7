"""The plan graph as the graph dispatcher and the lower bound use it.

The graph itself is built once, by rosplan_multirobot.planning.graph (build_plan_graph); here it
is only read: node 0 is the plan start, 2i+1 / 2i+2 the start / end of action i (ROSPlan's ids).
"""
from .plan import Precedence

ORDERING_KINDS = ("condition", "interference")


def node_event(node_id):
    """(action index, 'start' | 'end') of a node id; None for the plan start."""
    if node_id <= 0:
        return None
    return (node_id - 1) // 2, ("start" if node_id % 2 == 1 else "end")


def precedences_from_edges(edges):
    """Precedences for the start of each action, from (kind, source, sink) edge triples.

    Edges into end nodes are dropped: a dispatcher cannot make an action end later, the robot
    decides that; the plan-start node is always satisfied.
    """
    out = []
    for kind, source, sink in edges:
        if kind not in ORDERING_KINDS:
            continue
        src, dst = node_event(source), node_event(sink)
        if src is None or dst is None or dst[1] != "start" or src[0] == dst[0]:
            continue
        out.append(Precedence(src[0], src[1], dst[0], kind))
    return out


def precedences_from_plan_graph(graph):
    return precedences_from_edges((e.kind, e.source, e.sink) for e in graph.edges)


def lower_bound(graph, durations):
    """Longest path through the partial order with the realised durations: no dispatcher that
    respects the plan's causal links and threats can finish earlier."""
    return graph.critical_path_length(durations)
