"""The plan graph as the graph dispatcher and the lower bound use it.

The graph itself is built once, by rosplan_multirobot.planning.graph (build_plan_graph); here it
is only read. A dispatcher cannot make an action end later (the robot decides that), so the
edges into an end node cannot be enforced: an action that waits for that end waits for their
sources too (the graph leaves out the edges such a path implies). The plan-start node is always
satisfied.
"""
from typing import Dict, List, Sequence, Set, Tuple

from rosplan_multirobot.planning.graph import EdgeKind, NodeKind, PlanEdge, PlanGraph

from .plan import ActionEvent, Precedence

ORDERING_KINDS = (EdgeKind.CONDITION, EdgeKind.INTERFERENCE)

# (action index, which of its happenings, the kind of edge that orders it before another)
_Source = Tuple[int, ActionEvent, EdgeKind]


def precedences_from_plan_graph(graph: PlanGraph) -> List[Precedence]:
    """Precedences from a PlanGraph, node ids looked up in its nodes (not assumed 2i+1 / 2i+2:
    a graph read back from an EsterelPlan message keeps the sender's ids)."""
    events = {node.node_id: (node.action_index,
                             ActionEvent.START if node.kind == NodeKind.ACTION_START else ActionEvent.END)
              for node in graph.nodes if node.kind in (NodeKind.ACTION_START, NodeKind.ACTION_END)}
    into: Dict[int, List[PlanEdge]] = {}
    for edge in graph.edges:
        if edge.kind in ORDERING_KINDS and edge.source in events:
            into.setdefault(edge.sink, []).append(edge)
    inherited: Dict[int, Set[_Source]] = {}     # end node -> what must precede it

    def before_end(node_id: int) -> Set[_Source]:
        """What must have happened before the end node_id: the sources of its edges, and
        through end nodes theirs (an end waits for nothing a dispatcher could hold back)."""
        if node_id not in inherited:
            inherited[node_id] = set()      # the graph is acyclic: no re-entry
            found: Set[_Source] = set()
            for edge in into.get(node_id, ()):
                action, event = events[edge.source]
                if action == events[node_id][0]:
                    continue
                found.add((action, event, edge.kind))
                if event == ActionEvent.END:
                    found |= before_end(edge.source)
            inherited[node_id] = found
        return inherited[node_id]

    out: List[Precedence] = []
    seen: Set[Tuple[int, ActionEvent, int]] = set()
    for sink_node, edges in into.items():
        dst = events.get(sink_node)
        if dst is None or dst[1] != ActionEvent.START:
            continue
        sources: Set[_Source] = set()
        for edge in edges:
            action, event = events[edge.source]
            sources.add((action, event, edge.kind))
            if event == ActionEvent.END:
                sources |= before_end(edge.source)
        for action, event, kind in sorted(sources):
            if action != dst[0] and (action, event, dst[0]) not in seen:
                seen.add((action, event, dst[0]))
                out.append(Precedence(action, event, dst[0], kind))
    return out


def lower_bound(graph: PlanGraph, durations: Sequence[float]) -> float:
    """Longest path through the partial order with the realised durations: no dispatcher that
    respects the plan's causal links and threats can finish earlier."""
    return graph.critical_path_length(durations)
