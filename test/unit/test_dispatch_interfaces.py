"""The dispatcher's check before the first dispatch (issue 27, item 4): every action of the plan
needs a live action interface serving its robot and operator; the missing pairs are named."""
from dispatch_helpers import load_seed

from rosplan_multirobot.dispatch.interfaces import (
    Offer,
    interface_nodes,
    missing_text,
    node_offers,
    offers_from_graph,
    unserved,
)
from rosplan_multirobot.dispatch.plan import make_items
from rosplan_multirobot.pddl import ground_action

# sim1's POPF plan: robot1 drives (0, 3), opens b (2), closes b (5); robot2 drives (1, 4, 6)


def sim1_items(robot_key="v"):
    domain, problem, steps = load_seed("sim1")
    return make_items(domain, problem, steps, ground_action, robot_key=robot_key)


def interface(robot, *operators, key=None):
    params = {"robot_name": robot, "pddl_action_name": operators[0]}
    if len(operators) > 1:
        params = {"robot_name": robot, "served_actions": " ".join(operators)}
    if key:
        params["robot_param_key"] = key
    return params


def graph(nodes, extra_subscribers=(), extra_publishers=()):
    """offers_from_graph for nodes {name: params} that all subscribe and publish."""
    params = dict(nodes)
    return offers_from_graph(list(nodes) + list(extra_subscribers),
                             list(nodes) + list(extra_publishers), lambda n: params.get(n, {}))


def test_goto_only_robot_is_named_with_its_door_actions():
    offers = graph({"/robot1/goto_waypoint_interface": interface("robot1", "goto_waypoint"),
                    "/robot2/goto_waypoint_interface": interface("robot2", "goto_waypoint")})
    missing = unserved(sim1_items(), offers)
    assert [(m.robot, m.operator, m.action_ids) for m in missing] == [
        ("robot1", "open_door", (2,)), ("robot1", "close_door", (5,))]
    text = missing_text(missing, offers, waited=2.0)
    assert text.startswith("no live action interface serves robot1 open_door (action 2), "
                           "robot1 close_door (action 5) after 2.0 s")
    assert "robot1 has goto_waypoint" in text


def test_every_pair_served_passes():
    offers = graph({"/robot1/goto_waypoint_interface": interface("robot1", "goto_waypoint"),
                    "/robot1/open_door_interface": interface("robot1", "open_door"),
                    "/robot1/close_door_interface": interface("robot1", "close_door"),
                    "/robot2/goto_waypoint_interface": interface("robot2", "goto_waypoint")})
    assert unserved(sim1_items(), offers) == []


def test_a_robot_without_any_interface_is_named_for_each_of_its_operators():
    offers = graph({"/robot1/sim": interface("robot1", "goto_waypoint", "open_door", "close_door")})
    missing = unserved(sim1_items(), offers)
    assert [(m.robot, m.operator, m.action_ids) for m in missing] == [("robot2", "goto_waypoint", (1, 4, 6))]
    assert "robot2 goto_waypoint (actions 1, 4, 6)" in missing_text(missing, offers)
    assert "robot2 has no interface" in missing_text(missing, offers)


def test_an_interface_that_cannot_be_judged_refuses_nothing():
    # a hand-written interface with none of the parameters: it may serve anything
    offers = graph({"/robot1/goto_waypoint_interface": interface("robot1", "goto_waypoint"),
                    "/my_robot_driver": {"speed": 1.0}})
    assert {o.node: o.known for o in offers} == {"/robot1/goto_waypoint_interface": True,
                                                 "/my_robot_driver": False}
    assert unserved(sim1_items(), offers) == []


def test_upstream_style_interfaces_serve_their_operator_for_any_robot():
    # ROSPlan's own interfaces: ~pddl_action_name only, and they take any robot's action
    offers = graph({"/goto": {"pddl_action_name": "goto_waypoint"},
                    "/doors": {"served_actions": "open_door close_door"}})
    assert unserved(sim1_items(), offers) == []
    only_goto = graph({"/goto": {"pddl_action_name": "goto_waypoint"}})
    assert [(m.robot, m.operator) for m in unserved(sim1_items(), only_goto)] == [
        ("robot1", "open_door"), ("robot1", "close_door")]


def test_only_nodes_that_subscribe_dispatches_and_publish_feedback_are_interfaces():
    # a recorder subscribes everything and publishes nothing: not an interface, not "unknown"
    nodes = interface_nodes(["/record", "/robot1/goto", "/gui"], ["/robot1/goto", "/rosplan_plan_dispatcher"])
    assert nodes == ["/robot1/goto"]
    offers = graph({"/robot1/goto": interface("robot1", "goto_waypoint")},
                   extra_subscribers=["/record"])
    assert [o.node for o in offers] == ["/robot1/goto"]
    assert {(m.robot, m.operator) for m in unserved(sim1_items(), offers)} == {
        ("robot1", "open_door"), ("robot1", "close_door"), ("robot2", "goto_waypoint")}


def test_fleet_host_serves_what_its_hosted_nodes_say():
    params = {"/fleet_host": {"served": ["/robot1/goto_waypoint_interface", "/robot2/goto_waypoint_interface"]},
              "/robot1/goto_waypoint_interface": interface("robot1", "goto_waypoint"),
              "/robot2/goto_waypoint_interface": interface("robot2", "goto_waypoint")}
    offers = node_offers("/fleet_host", params["/fleet_host"], lambda n: params.get(n, {}))
    assert {(o.node, o.robot) for o in offers} == {("/fleet_host", "robot1"), ("/fleet_host", "robot2")}
    assert [(m.robot, m.operator) for m in unserved(sim1_items(), offers)] == [
        ("robot1", "open_door"), ("robot1", "close_door")]
    # a host that serves nothing yet cannot be judged
    assert node_offers("/fleet_host", {"served": []}, lambda n: {}) == [Offer("/fleet_host")]


def test_the_interfaces_robot_key_decides_as_its_lifecycle_does():
    # an interface reading ?r never takes a plan of ?v actions: every action is missing
    offers = graph({"/robot1/sim": interface("robot1", "goto_waypoint", "open_door", "close_door", key="r"),
                    "/robot2/goto": interface("robot2", "goto_waypoint", key="r")})
    missing = unserved(sim1_items(), offers)
    assert {(m.robot, m.operator) for m in missing} == {
        ("robot1", "goto_waypoint"), ("robot1", "open_door"), ("robot1", "close_door"),
        ("robot2", "goto_waypoint")}


def test_simulated_actions_auto_is_unknown_until_served_actions_is_set():
    assert node_offers("/r/sim", {"robot_name": "r", "actions": "auto"}, dict) == [Offer("/r/sim")]
    served = node_offers("/r/sim", {"robot_name": "r", "actions": "auto",
                                    "served_actions": "Pick DROP"}, dict)
    assert served == [Offer("/r/sim", "r", frozenset({"pick", "drop"}))]
