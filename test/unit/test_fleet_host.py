"""The fleet host's wiring: every hosted node reads the parameters and uses the topic and service
names it would have as a node of its own, as launch/robot.launch sets them in either mode, and
one robot's bad configuration leaves the others served."""
import os
import threading
from typing import Any, Dict, List, Tuple

import pytest
import roslaunch.config

from rosplan_multirobot.ros.adapters import action_interface, goto_ports
from rosplan_multirobot.ros.adapters.node_context import DictParams, NodeContext
from rosplan_multirobot.ros.nodes import goto_waypoint
from rosplan_multirobot.ros.nodes.fleet_host import (
    BuiltFleet,
    HostedNode,
    HostError,
    NodeType,
    build_fleet,
    discover_namespaces,
    hosted_nodes,
    parse_hosted,
    robot_namespaces,
)
from rosplan_multirobot.ros.nodes.goto_waypoint import GotoWaypoint

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ROBOT_LAUNCH = os.path.join(ROOT, "launch", "robot.launch")
WORLD = os.path.join(ROOT, "worlds", "doors.yaml")


def robot_launch(robot: str, host: str, **args: str) -> Tuple[Dict[str, Any], List[str]]:
    """The parameters robot.launch sets and the nodes it starts (full names)."""
    argv = ["robot_name:=" + robot, "robot_host:=" + host, "world:=" + WORLD,
            "domain:=" + os.path.join(ROOT, "domains", "doors", "domain.pddl")]
    argv += ["%s:=%s" % kv for kv in args.items()]
    config = roslaunch.config.load_config_default([(ROBOT_LAUNCH, argv)], None)
    params = {name: p.value for name, p in config.params.items()
              if not name.startswith(("/roslaunch", "/run_id", "/rosdistro", "/rosversion"))}
    return params, [n.namespace + n.name for n in config.nodes]


def test_a_hosted_node_resolves_names_as_the_node_alone() -> None:
    node = NodeContext("/robot1/goto_waypoint_interface",
                       DictParams({"/robot1/goto_waypoint_interface/max_linear_speed": 0.4}))
    assert node.namespace == "/robot1/"
    assert node.param_name("max_linear_speed") == "/robot1/goto_waypoint_interface/max_linear_speed"
    assert node.get_param("max_linear_speed") == 0.4
    assert node.get_param("block_timeout", 30.0) == 30.0
    assert node.resolve("odom") == "/robot1/odom"
    assert node.resolve("~park") == "/robot1/goto_waypoint_interface/park"
    assert node.resolve("/robot_paths") == "/robot_paths"
    # a relative topic parameter lives in the private namespace, as roscpp's NodeHandle("~")
    assert node.private_name("action_dispatch_topic", "/kcl_rosplan/action_dispatch") == \
        "/kcl_rosplan/action_dispatch"
    node.set_param("action_dispatch_topic", "action_dispatch")
    assert node.private_name("action_dispatch_topic", "/kcl_rosplan/action_dispatch") == \
        "/robot1/goto_waypoint_interface/action_dispatch"
    with pytest.raises(KeyError):
        node.get_param("world")


def test_robot_launch_for_the_host_sets_the_same_parameters_and_names_the_nodes() -> None:
    alone, started = robot_launch("robot3", "per_robot", doors="true", simulated_actions="auto")
    hosted, none_started = robot_launch("robot3", "fleet", doors="true", simulated_actions="auto")
    assert none_started == []
    assert sorted(started) == ["/robot3/close_door_interface", "/robot3/goto_waypoint_interface",
                               "/robot3/open_door_interface", "/robot3/simulated_action_interface"]
    assert {k: v for k, v in hosted.items() if k != "/robot3/hosted_nodes"} == alone
    nodes = hosted_nodes(["/robot3"], DictParams(hosted))
    assert sorted(n.name for n in nodes) == sorted(started)
    assert {n.name: n.node_type for n in nodes}["/robot3/open_door_interface"] is NodeType.DOOR


def test_the_roscpp_door_interface_stays_a_node_of_its_own() -> None:
    hosted, started = robot_launch("robot1", "fleet", doors="true",
                                   door_interface_type="door_interface_cpp")
    assert sorted(started) == ["/robot1/close_door_interface", "/robot1/open_door_interface"]
    assert [n.name for n in hosted_nodes(["/robot1"], DictParams(hosted))] == \
        ["/robot1/goto_waypoint_interface"]


class FakeTopic:
    """Stands in for rospy.Publisher / rospy.Subscriber: records the resolved name."""
    made: List[Tuple[str, str]] = []

    def __init__(self, name: str, *args: Any, **kwargs: Any) -> None:
        FakeTopic.made.append((type(self).__name__, name))

    def publish(self, *args: Any) -> None:
        pass


class FakePublisher(FakeTopic):
    pass


class FakeSubscriber(FakeTopic):
    pass


class NoThread:
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def start(self) -> None:
        pass


def test_each_hosted_goto_reads_its_own_robot_parameters(monkeypatch: pytest.MonkeyPatch) -> None:
    params: Dict[str, Any] = {}
    for robot, speed in (("robot1", "0.3"), ("robot2", "0.6")):
        launched, _ = robot_launch(robot, "fleet", max_linear_speed=speed,
                                   initial_waypoint="wp1" if robot == "robot1" else "wp2")
        params.update(launched)
    for module in (action_interface, goto_waypoint, goto_ports):
        monkeypatch.setattr(module.rospy, "Publisher", FakePublisher)
        monkeypatch.setattr(module.rospy, "Subscriber", FakeSubscriber)
    monkeypatch.setattr(threading, "Thread", NoThread)
    FakeTopic.made = []
    source = DictParams(params)
    nodes = hosted_nodes(robot_namespaces("robot1 robot2"), source)
    robots = [GotoWaypoint(NodeContext(n.name, source)) for n in nodes]
    for r in robots:
        r.setup()
    one, two = robots
    assert (one.robot_name, two.robot_name) == ("robot1", "robot2")
    assert (one.gains.max_linear, two.gains.max_linear) == (0.3, 0.6)
    assert (one.location, two.location) == ("wp1", "wp2")
    assert one.dispatch_topic == two.dispatch_topic == "/kcl_rosplan/action_dispatch"
    assert one.plan_path_service == "/nav_multirobot/plan_path"
    assert one.park_service == "/nav_multirobot/park"
    assert ("FakePublisher", "/robot1/cmd_vel") in FakeTopic.made
    assert ("FakePublisher", "/robot2/cmd_vel") in FakeTopic.made
    assert ("FakeSubscriber", "/robot1/odom") in FakeTopic.made
    assert ("FakeSubscriber", "/robot2/odom") in FakeTopic.made
    assert ("FakePublisher", "/kcl_rosplan/action_feedback") in FakeTopic.made


def test_a_robot_that_fails_to_build_leaves_the_others_served() -> None:
    nodes = [HostedNode("/robot%d/goto_waypoint_interface" % i, NodeType.GOTO_WAYPOINT)
             for i in (1, 2, 3)]
    errors: List[str] = []

    def factory(node: NodeContext) -> List[Any]:
        if node.name.startswith("/robot2/"):
            raise KeyError("world")
        return [node.name]

    built = build_fleet(nodes, DictParams(), {NodeType.GOTO_WAYPOINT: factory}, errors.append)
    assert isinstance(built, BuiltFleet)
    assert sorted(built.served) == ["/robot1/goto_waypoint_interface",
                                    "/robot3/goto_waypoint_interface"]
    assert list(built.failed) == ["/robot2/goto_waypoint_interface"]
    assert "KeyError" in built.failed["/robot2/goto_waypoint_interface"]
    assert len(errors) == 1


def test_a_bad_host_configuration_is_refused_with_the_reason() -> None:
    with pytest.raises(HostError, match="no robot to host"):
        hosted_nodes([], DictParams())
    with pytest.raises(HostError, match="robot_host:=fleet"):
        hosted_nodes(["/robot1"], DictParams())
    with pytest.raises(HostError, match="door_interface_cpp"):
        parse_hosted("/robot1", "open_door_interface:door_interface_cpp")
    with pytest.raises(HostError, match="not <node name>:<node type>"):
        parse_hosted("/robot1", "goto_waypoint_interface")
    with pytest.raises(HostError, match="listed twice"):
        parse_hosted("/robot1", "a:door_interface a:door_interface")
    with pytest.raises(HostError, match="namespace"):
        robot_namespaces(["/"])
    assert robot_namespaces(["robot1", "/robot2/", "robot1"]) == ["/robot1", "/robot2"]
    assert discover_namespaces(["/robot2/hosted_nodes", "/robot1/hosted_nodes", "/hosted_nodes",
                                "/robot1/goto_waypoint_interface/world"]) == ["/robot1", "/robot2"]


def test_a_generated_scenario_launch_passes_robot_host_to_every_robot_and_the_host() -> None:
    import xml.etree.ElementTree as ET

    from rosplan_multirobot.scenario.generate import launch_text
    from rosplan_multirobot.scenario.launch_args import check_launch_args
    from rosplan_multirobot.scenario.load import load_scenario
    scenario = load_scenario(os.path.join(ROOT, "scenarios", "sim2.yaml"))
    root = ET.fromstring(launch_text(scenario, "/tmp/sim2"))
    args = {a.get("name"): a.get("default") for a in root.findall("arg")}
    assert args["robot_host"] == "per_robot"
    robots = [i for i in root.findall("include") if i.get("file", "").endswith("/robot.launch")]
    assert len(robots) == len(scenario.robots)
    for include in robots:
        passed = {a.get("name"): a.get("value") for a in include.findall("arg")}
        assert passed["robot_host"] == "$(arg robot_host)"
    (host,) = [i for i in root.findall("include") if i.get("file", "").endswith("/fleet_host.launch")]
    assert host.get("if") == "$(eval robot_host == 'fleet')"
    assert host.find("arg").get("value") == " ".join(scenario.robots)
    assert check_launch_args({"robot_host": "fleet"}) == {"robot_host": "fleet"}
    with pytest.raises(ValueError, match="robot_host"):
        check_launch_args({"robot_host": "cloud"})
