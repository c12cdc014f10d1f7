"""The plan being dispatched as a DOT graph, coloured by progress (what ROSPlan's rqt plan viewer
reads from the dispatcher's plan_graph topic).

Node ids as ROSPlan's: 0 the plan start, then each action's start and end node. Colours as
upstream's dispatcher: dispatched darkgoldenrod2, started or done darkolivegreen; failed, timed
out or cancelled actions are red (upstream has no such state). Edges come from the plan graph
(none without one).
"""
from typing import Dict, List, Optional, Sequence

from rosplan_multirobot.planning.graph import PlanGraph

from .plan import ActionRecord, ActionStatus, PlanItem

_RUNNING = (ActionStatus.DISPATCHED, ActionStatus.EXECUTING)
_ENDED_BADLY = (ActionStatus.FAILED, ActionStatus.TIMED_OUT, ActionStatus.CANCELLED)


def _style(status: ActionStatus, enabled: bool, end: bool) -> str:
    if status in _ENDED_BADLY:
        return ',style=filled,fillcolor=red,fontcolor=white'
    done = status == ActionStatus.DONE if end else (enabled or status == ActionStatus.DONE)
    if done:
        return ',style=filled,fillcolor=darkolivegreen,fontcolor=white'
    if status in _RUNNING:
        return ',style=filled,fillcolor=darkgoldenrod2'
    return ""


def _label(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', "'")


def plan_dot(items: Sequence[PlanItem], records: Sequence[ActionRecord],
             graph: Optional[PlanGraph] = None) -> str:
    """DOT text of items with their records (a PlanDispatcher's) and the PlanGraph's edges."""
    lines = ["digraph plan {", '0[ label="plan_start",style=filled,fillcolor=black,fontcolor=white];']
    node_ids: Dict[int, List[int]] = {}
    if graph is not None:
        for node in graph.nodes:
            if node.action_index >= 0:
                node_ids.setdefault(node.action_index, []).append(node.node_id)
    for item, rec in zip(items, records, strict=True):
        start, end = node_ids.get(item.action_id, [2 * item.action_id + 1, 2 * item.action_id + 2])[:2]
        params = ",".join(item.step.args)
        enabled = rec.enable_time is not None
        for node_id, suffix, is_end in ((start, "start", False), (end, "end", True)):
            lines.append('%d[ label="%s_%s\\n(%s)"%s];' % (
                node_id, _label(item.step.name), suffix, _label(params),
                _style(rec.status, enabled, is_end)))
    if graph is not None:
        for edge in graph.edges:
            upper = "inf" if edge.upper == float("inf") else "%g" % edge.upper
            lines.append('"%d" -> "%d" [ label="[%g, %s]" , penwidth=2, color="black"]'
                         % (edge.source, edge.sink, edge.lower, upper))
    lines.append("}")
    return "\n".join(lines) + "\n"

