"""PlanStep / PlanGraph <-> ActionDispatch, CompletePlan and EsterelPlan messages.

Parameter keys are the operator's parameter names without ``?`` (ROSPlan's convention), so
``goto_waypoint ?v ?from ?to`` goes out with keys ``v``, ``from``, ``to``.
"""
from io import BytesIO
from typing import Any, List, Sequence

import genpy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import (
    ActionDispatch,
    CompletePlan,
    EsterelPlan,
    EsterelPlanEdge,
    EsterelPlanNode,
)

from rosplan_multirobot.pddl import PlanStep
from rosplan_multirobot.planning import (
    ACTION_END,
    ACTION_START,
    CONDITION,
    INTERFERENCE,
    PLAN_START,
    START_END,
    PlanEdge,
    PlanGraph,
    PlanNode,
    PlanReadError,
)

_NODE_TYPES = {PLAN_START: EsterelPlanNode.PLAN_START, ACTION_START: EsterelPlanNode.ACTION_START,
               ACTION_END: EsterelPlanNode.ACTION_END}
_EDGE_TYPES = {CONDITION: EsterelPlanEdge.CONDITION_EDGE, START_END: EsterelPlanEdge.START_END_ACTION_EDGE,
               INTERFERENCE: EsterelPlanEdge.INTERFERENCE_EDGE}
_NODE_KINDS = {code: kind for kind, code in _NODE_TYPES.items()}
_EDGE_KINDS = {code: kind for kind, code in _EDGE_TYPES.items()}


class PlanMessageError(ValueError):
    """A plan message that does not fit the domain (unknown action, missing parameter key)."""


def action_dispatch(domain: Any, step: PlanStep, action_id: int, plan_id: int = 0) -> ActionDispatch:
    operator = domain.actions[step.name]
    message = ActionDispatch()
    message.action_id = action_id
    message.plan_id = plan_id
    message.name = step.name
    message.parameters = [KeyValue(key=name, value=value)
                          for (name, _), value in zip(operator.parameters, step.args, strict=True)]
    message.duration = step.duration
    message.dispatch_time = step.start
    return message


def complete_plan(domain: Any, steps: Sequence[PlanStep], plan_id: int = 0) -> CompletePlan:
    """Steps must already be sorted by start; action_id is the position in that order."""
    return CompletePlan(plan=[action_dispatch(domain, step, index, plan_id)
                              for index, step in enumerate(steps)])


def dispatch_to_step(domain: Any, message: ActionDispatch) -> PlanStep:
    """Back from a message: arguments in the operator's parameter order, keys checked."""
    operator = domain.actions.get(message.name.lower())
    if operator is None:
        raise PlanMessageError("action %d: the domain has no action %r" % (message.action_id, message.name))
    values = {pair.key: pair.value for pair in message.parameters}
    missing = [name for name, _ in operator.parameters if name not in values]
    if missing:
        raise PlanMessageError("action %d (%s): parameter key(s) %s missing"
                               % (message.action_id, message.name, ", ".join(missing)))
    return PlanStep(float(message.dispatch_time), operator.name,
                    tuple(values[name] for name, _ in operator.parameters), float(message.duration))


def complete_plan_to_steps(domain: Any, message: CompletePlan) -> List[PlanStep]:
    return [dispatch_to_step(domain, action) for action in message.plan]


def esterel_plan(domain: Any, graph: PlanGraph, plan_id: int = 0) -> EsterelPlan:
    message = EsterelPlan()
    for node in graph.nodes:
        out = EsterelPlanNode()
        out.node_type = _NODE_TYPES[node.kind]
        out.node_id = node.node_id
        out.name = node.name
        if node.action_index >= 0:
            out.action = action_dispatch(domain, graph.steps[node.action_index], node.action_index, plan_id)
        # the graph's index, not a scan of every edge per node (quadratic: 10,000 actions'
        # 20,000 nodes times 50,000 edges)
        out.edges_out = [edge.edge_id for edge in graph.edges_out(node.node_id)]
        out.edges_in = [edge.edge_id for edge in graph.edges_in(node.node_id)]
        message.nodes.append(out)
    for edge in graph.edges:
        out = EsterelPlanEdge()
        out.edge_type = _EDGE_TYPES[edge.kind]
        out.edge_id = edge.edge_id
        out.edge_name = edge.name
        out.signal_type = 0
        out.source_ids = [edge.source]
        out.sink_ids = [edge.sink]
        out.duration_lower_bound = edge.lower
        out.duration_upper_bound = edge.upper
        message.edges.append(out)
    return message


def complete_plan_from_esterel(message: EsterelPlan) -> CompletePlan:
    """The CompletePlan an EsterelPlan carries: the action of each start node, by action id.
    Upstream's esterel parser publishes only the EsterelPlan on its plan topic, and its esterel
    dispatcher takes the plan from it."""
    starts = [node.action for node in message.nodes if node.node_type == EsterelPlanNode.ACTION_START]
    return CompletePlan(plan=sorted(starts, key=lambda action: action.action_id))


def graph_from_esterel(domain: Any, message: EsterelPlan) -> PlanGraph:
    """The PlanGraph an EsterelPlan of ours describes (a dispatcher receiving it on a topic)."""
    steps, nodes = {}, []
    for node in message.nodes:
        kind = _NODE_KINDS.get(node.node_type)
        if kind is None:
            raise PlanMessageError("node %d: unknown node type %d" % (node.node_id, node.node_type))
        index = node.action.action_id if kind != PLAN_START else -1
        if kind == ACTION_START:
            steps[index] = dispatch_to_step(domain, node.action)
        time = float(node.action.dispatch_time) + (float(node.action.duration) if kind == ACTION_END else 0.0)
        nodes.append(PlanNode(node.node_id, kind, index, time if kind != PLAN_START else 0.0, node.name))
    if sorted(steps) != list(range(len(steps))):
        raise PlanMessageError("action ids of the start nodes are not 0..%d" % (len(steps) - 1))
    edges = []
    for edge in message.edges:
        edge_kind = _EDGE_KINDS.get(edge.edge_type)
        if edge_kind is None or len(edge.source_ids) != 1 or len(edge.sink_ids) != 1:
            raise PlanMessageError("edge %d: unsupported type or arity" % edge.edge_id)
        reasons = edge.edge_name.split(" ", 2)[2:] if edge.edge_name.count(" ") >= 2 else []
        edges.append(PlanEdge(edge.edge_id, edge_kind, edge.source_ids[0], edge.sink_ids[0],
                              edge.duration_lower_bound, edge.duration_upper_bound, reasons))
    return PlanGraph([steps[i] for i in range(len(steps))], nodes, edges)


def serialised(message: Any) -> bytes:
    """The message's bytes; PlanReadError when a field does not fit its wire type."""
    buffer = BytesIO()
    try:
        message.serialize(buffer)
    except (genpy.SerializationError, TypeError, ValueError, OverflowError) as e:
        raise PlanReadError("the %s message cannot be sent: %s" % (type(message).__name__, e)) from e
    return buffer.getvalue()
