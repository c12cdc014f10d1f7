"""The plan dispatcher's parameters, read once at start-up (docs/nodes.md lists them): ROSPlan's
dispatch-mode aliases resolved by dispatch/params.py, node names made absolute, topic names
resolved as upstream's (a relative name is private)."""
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import rospy

from rosplan_multirobot.dispatch.params import resolve_dispatch_params
from rosplan_multirobot.dispatch.plan import DEFAULT_ROBOT_KEY
from rosplan_multirobot.ros.adapters.topics import absolute_name, private_name, sibling

# Parameters whose presence matters (aliases of upstream ROSPlan; see dispatch/params.py).
DISPATCH_PARAMS = ("dispatch_mode", "dispatch_concurrent", "dispatch_on_completion",
                   "action_timeout_factor", "action_timeout_fraction", "timeout_actions")


@dataclass(frozen=True)
class DispatcherParams:
    mode: str
    timeout_factor: Optional[float]
    kb: str                     # the knowledge base node, absolute
    domain_path: str            # '' : the knowledge base's own domain_path
    late_tolerance: float
    apply_effects: bool
    rate: float
    new_plan_wait: float
    robot_key: str              # the operator parameter naming an action's robot
    kb_timeout: float
    accept_warning: float
    check_interfaces: bool
    interface_wait: float
    required_nodes: List[str]
    liveness_period: float
    liveness_timeout: float
    liveness_ping_timeout: float
    dispatch_topic: str
    feedback_topic: str
    refusal_topic: str
    plan_topic: str
    esterel_plan_topic: str
    # esterel (upstream's pddl_esterel_plan_dispatcher): ~plan_topic carries the EsterelPlan, as
    # upstream's esterel parser publishes it, and the plan is read from it
    plan_topic_type: str
    # set by upstream's node types, as their dispatchers latch it: a late subscriber gets the
    # last dispatch; this project's interfaces ignore that replay (ros/adapters/latched_replay.py)
    latch_action_dispatch: bool


def dispatch_params_from_server() -> Dict[str, Any]:
    """The dispatcher's ~params that are set, as resolve_dispatch_params reads them."""
    return {name: rospy.get_param("~" + name) for name in DISPATCH_PARAMS
            if rospy.has_param("~" + name)}


def names(value: Any) -> List[str]:
    """A list parameter given as a YAML list or a space-separated string."""
    if isinstance(value, str):
        return value.split()
    return [str(v) for v in value or []]


def read_dispatcher_params() -> DispatcherParams:
    """The ~params; a bad dispatch mode is logged and the defaults are used."""
    try:
        modes = resolve_dispatch_params(dispatch_params_from_server())
    except ValueError as e:
        rospy.logerr("rosplan_plan_dispatcher: %s; using mode multirobot, timeout factor 2", e)
        modes = resolve_dispatch_params({})
    for note in modes.notes:
        rospy.loginfo("rosplan_plan_dispatcher: %s", note)

    def number(name: str, default: float) -> float:
        return float(rospy.get_param("~" + name, default))
    dispatch_topic = private_name("action_dispatch_topic", "/kcl_rosplan/action_dispatch")
    return DispatcherParams(
        mode=modes.mode, timeout_factor=modes.action_timeout_factor,
        kb=absolute_name(rospy.get_param("~knowledge_base", "rosplan_knowledge_base")),
        domain_path=rospy.get_param("~domain_path", ""),
        late_tolerance=number("late_tolerance", 1.0),
        apply_effects=bool(rospy.get_param("~apply_effects", False)),
        rate=number("rate", 20.0), new_plan_wait=number("new_plan_wait", 2.0),
        robot_key=str(rospy.get_param("~robot_param_key", DEFAULT_ROBOT_KEY)),
        kb_timeout=number("kb_timeout", 5.0), accept_warning=number("accept_warning", 3.0),
        check_interfaces=bool(rospy.get_param("~check_interfaces", True)),
        interface_wait=max(0.0, number("interface_wait", 2.0)),
        required_nodes=[absolute_name(n) for n in names(rospy.get_param("~required_nodes", []))],
        liveness_period=number("liveness_period", 1.0), liveness_timeout=number("liveness_timeout", 5.0),
        liveness_ping_timeout=number("liveness_ping_timeout", 2.0),
        dispatch_topic=dispatch_topic,
        feedback_topic=private_name("action_feedback_topic", "/kcl_rosplan/action_feedback"),
        refusal_topic=private_name("action_refusal_topic", sibling(dispatch_topic, "action_refusals")),
        plan_topic=private_name("plan_topic", "/rosplan_parsing_interface/complete_plan"),
        esterel_plan_topic=private_name("esterel_plan_topic", "/rosplan_parsing_interface/plan_graph"),
        plan_topic_type=str(rospy.get_param("~plan_topic_type", "complete")),
        latch_action_dispatch=bool(rospy.get_param("~latch_action_dispatch", False)))
