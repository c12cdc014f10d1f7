"""Node fleet_host: one process serving many simulated robots' per-robot nodes.

Alone, every robot runs one process per node (goto_waypoint_interface, its door interfaces, a
simulated_action_interface). For a simulation of many robots on one machine the fleet host runs
them all in one process instead, each built from the same class with the name it would have had
alone (ros/adapters/node_context.py): it reads the same parameters (/<robot>/<node>/<param>), publishes
and subscribes the same topics and calls the same services, and serves each hosted node's
`get_loggers` / `set_logger_level`, so whoever waits for a robot's node finds it. Feedback and
refusals name the host as the interface (the node the dispatcher pings for liveness).

Which nodes: `~robots`, the robots' namespaces (a list or a space-separated string; empty: every
namespace with a `hosted_nodes` parameter), and in each namespace `hosted_nodes`, space-separated
`<node name>:<node type>` entries, e.g. "goto_waypoint_interface:goto_waypoint_interface
open_door_interface:door_interface" (launch/robot.launch with robot_host:=fleet sets it, and each
node's parameters, without starting the nodes). Only Python node types can be hosted.

The host subscribes each dispatch topic once and hands a dispatch only to the interfaces it
names (actions/routing.py); one that names no hosted robot is answered with one ActionRefusal for
the host, not one per robot.

One robot cannot take down the others: a node whose construction fails (a bad parameter) is
logged and left out while the rest are served (`~failed` lists them, `~served` the others); rospy
traps an exception in one subscriber callback and goes on with the next, and every action runs
in its own thread whose errors end in ACTION_FAILED feedback.
"""
from dataclasses import dataclass
from enum import Enum
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import rospy
import rospy.client
from roscpp.srv import GetLoggers, SetLoggerLevel

from rosplan_multirobot.ros.adapters.action_interface import ActionInterface
from rosplan_multirobot.ros.adapters.dispatch_router import DispatchRouter
from rosplan_multirobot.ros.adapters.node_context import NodeContext, ParameterServer, ParamSource

HOSTED_NODES = "hosted_nodes"


class NodeType(Enum):
    """The per-robot node types the host can run (the executables' names)."""
    GOTO_WAYPOINT = "goto_waypoint_interface"
    DOOR = "door_interface"
    SIMULATED_ACTION = "simulated_action_interface"


class HostError(ValueError):
    """The host's configuration names no robot, an unknown node type or a malformed entry."""


@dataclass(frozen=True)
class HostedNode:
    """One per-robot node the host runs: its full name as it would have been alone."""
    name: str                  # /robot1/goto_waypoint_interface
    node_type: NodeType

    @property
    def namespace(self) -> str:
        return str(rospy.names.namespace(self.name))


def _namespace(ns: str) -> str:
    ns = "/" + str(ns).strip().strip("/")
    if ns == "/":
        raise HostError("a robot namespace may not be empty or the root")
    return ns


def robot_namespaces(robots: Any) -> List[str]:
    """`~robots` as a list of absolute namespaces, in order, without repeats."""
    if isinstance(robots, str):
        items: Sequence[Any] = robots.split()
    elif isinstance(robots, (list, tuple)):
        items = robots
    else:
        raise HostError("~robots: expected a list of robot namespaces, got %r" % (robots,))
    out: List[str] = []
    for item in items:
        ns = _namespace(item)
        if ns not in out:
            out.append(ns)
    return out


def discover_namespaces(param_names: Iterable[str]) -> List[str]:
    """The namespaces that have a `hosted_nodes` parameter, sorted."""
    suffix = "/" + HOSTED_NODES
    return sorted({n[: -len(suffix)] for n in param_names
                   if n.endswith(suffix) and n.count("/") >= 2})


def parse_hosted(namespace: str, text: Any) -> List[HostedNode]:
    """The nodes one robot namespace asks the host to run (its `hosted_nodes` value)."""
    if not isinstance(text, str):
        raise HostError("%s/%s: expected 'name:type ...', got %r" % (namespace, HOSTED_NODES, text))
    nodes: List[HostedNode] = []
    for entry in text.split():
        name, sep, kind = entry.partition(":")
        if not sep or not name or "/" in name or "~" in name:
            raise HostError("%s/%s: entry %r is not <node name>:<node type>"
                            % (namespace, HOSTED_NODES, entry))
        try:
            node_type = NodeType(kind)
        except ValueError as e:
            raise HostError("%s/%s: node %s has type %r; the host runs %s" % (
                namespace, HOSTED_NODES, name, kind,
                ", ".join(t.value for t in NodeType))) from e
        full = rospy.names.ns_join(namespace, name)
        if any(n.name == full for n in nodes):
            raise HostError("%s/%s: node %s listed twice" % (namespace, HOSTED_NODES, name))
        nodes.append(HostedNode(full, node_type))
    return nodes


def hosted_nodes(namespaces: Sequence[str], params: ParamSource) -> List[HostedNode]:
    """Every node the robots of `namespaces` ask the host to run; HostError when a namespace
    has no `hosted_nodes` parameter or a bad one."""
    if not namespaces:
        raise HostError("no robot to host: ~robots is empty and no namespace has a %s "
                        "parameter" % HOSTED_NODES)
    nodes: List[HostedNode] = []
    for ns in namespaces:
        name = rospy.names.ns_join(ns, HOSTED_NODES)
        if not params.has(name):
            raise HostError("%s is not set: launch the robot with robot.launch robot_host:=fleet"
                            % name)
        nodes += parse_hosted(ns, params.get(name))
    return nodes


Factory = Callable[[NodeContext], List[ActionInterface]]


def _goto(node: NodeContext) -> List[ActionInterface]:
    from rosplan_multirobot.ros.nodes.goto_waypoint import GotoWaypoint
    return [GotoWaypoint(node)]


def _door(node: NodeContext) -> List[ActionInterface]:
    from rosplan_multirobot.ros.nodes.door_interface import DoorInterface
    return [DoorInterface(node)]


def _simulated(node: NodeContext) -> List[ActionInterface]:
    from rosplan_multirobot.ros.nodes.simulated_action import simulated_interfaces
    return list(simulated_interfaces(node))


FACTORIES: Dict[NodeType, Factory] = {NodeType.GOTO_WAYPOINT: _goto, NodeType.DOOR: _door,
                                      NodeType.SIMULATED_ACTION: _simulated}


@dataclass
class BuiltFleet:
    """What the host built: the interfaces per hosted node, and the nodes that failed (why)."""
    served: Dict[str, List[ActionInterface]]
    failed: Dict[str, str]


def build_fleet(nodes: Sequence[HostedNode], params: ParamSource,
                factories: Mapping[NodeType, Factory] = FACTORIES,
                log_error: Callable[[str], None] = print) -> BuiltFleet:
    """Each node's interfaces, each node built on its own: one that raises is reported in
    `failed` with the reason and the others are built all the same."""
    built = BuiltFleet({}, {})
    for hosted in nodes:
        try:
            built.served[hosted.name] = factories[hosted.node_type](
                NodeContext(hosted.name, params))
        except Exception as e:  # one robot's bad configuration must not stop the fleet
            reason = "%s: %s" % (type(e).__name__, e)
            built.failed[hosted.name] = reason
            log_error("fleet_host: %s (%s) not served: %s" % (hosted.name,
                                                               hosted.node_type.value, reason))
    return built


class FleetHost:
    """The node: builds and starts every hosted node's interfaces."""

    def __init__(self, params: Optional[ParamSource] = None) -> None:
        self.params = params if params is not None else ParameterServer()
        robots = rospy.get_param("~robots", "")
        namespaces = robot_namespaces(robots)
        if not namespaces:
            namespaces = discover_namespaces(rospy.get_param_names())
        self.nodes = hosted_nodes(namespaces, self.params)
        self.fleet: Optional[BuiltFleet] = None
        self._services: List[Any] = []
        self.routers: List[DispatchRouter] = []

    def start(self) -> Tuple[int, int]:
        """Build and start every node; (served, failed). A node that fails to build is left
        out; the host fails only when none could be built."""
        fleet = build_fleet(self.nodes, self.params, log_error=rospy.logerr)
        self.fleet = fleet
        if not fleet.served:
            raise HostError("no hosted node could be built: %s" % "; ".join(
                "%s: %s" % kv for kv in fleet.failed.items()))
        for name, interfaces in list(fleet.served.items()):
            try:
                for interface in interfaces:
                    interface.start(subscribe=False)
            except Exception as e:  # as in build_fleet: the others go on
                fleet.failed[name] = "%s: %s" % (type(e).__name__, e)
                del fleet.served[name]
                rospy.logerr("fleet_host: %s not started: %s", name, fleet.failed[name])
                continue
            # the node-level services rospy gives every node: tools and launch files wait for
            # /<robot>/<node>/get_loggers to know the node is up
            self._services.append(rospy.Service(name + "/get_loggers", GetLoggers,
                                                rospy.client._get_loggers))
            self._services.append(rospy.Service(name + "/set_logger_level", SetLoggerLevel,
                                                rospy.client._set_logger_level))
        by_topic: Dict[Tuple[str, str], List[ActionInterface]] = {}
        for interfaces in fleet.served.values():
            for interface in interfaces:
                key = (interface.dispatch_topic, interface.refusal_pub.resolved_name)
                by_topic.setdefault(key, []).append(interface)
        self.routers = [DispatchRouter(topic, refusals, members)
                        for (topic, refusals), members in sorted(by_topic.items())]
        rospy.set_param("~served", sorted(fleet.served))
        rospy.set_param("~failed", dict(fleet.failed))
        rospy.loginfo("fleet_host: serving %d nodes of %d robots%s", len(fleet.served),
                      len({rospy.names.namespace(n) for n in fleet.served}),
                      "; %d failed: %s" % (len(fleet.failed), ", ".join(sorted(fleet.failed)))
                      if fleet.failed else "")
        return len(fleet.served), len(fleet.failed)


def main() -> None:
    rospy.init_node("fleet_host")
    try:
        host = FleetHost()
        host.start()
    except HostError as e:
        rospy.logfatal("fleet_host: %s", e)
        raise SystemExit(1) from e
    rospy.spin()
