"""actions/routing.py: a host of many robots' interfaces hands a dispatch only to those it names,
and answers one that names none of them once."""
from rosplan_multirobot.actions.routing import Addressee, DispatchRoutes

GOTO = "goto_waypoint"


def fleet(n: int, key: str = "v") -> DispatchRoutes:
    addressees = [Addressee(GOTO, key, "robot%d" % k) for k in range(1, n + 1)]
    addressees.append(Addressee("open_door", "r", "robot1"))
    return DispatchRoutes(addressees)


def test_a_dispatch_goes_to_its_robots_interface_only() -> None:
    routes = fleet(100)
    route = routes.route(GOTO, [("v", "robot57"), ("from", "a"), ("to", "b")])
    assert route.targets == (56,)
    assert route.refusal == ""


def test_the_robot_key_may_carry_a_question_mark_and_each_interface_has_its_own_key() -> None:
    routes = fleet(3)
    assert routes.route(GOTO, [("?v", "robot2")]).targets == (1,)
    # open_door's key is 'r': a 'v' naming robot1 is not its robot parameter
    assert routes.route("open_door", [("v", "robot1")]).targets == ()
    assert routes.route("open_door", [("r", "robot1"), ("d", "door1")]).targets == (3,)


def test_a_cancel_reaches_every_interface() -> None:
    routes = fleet(4)
    assert routes.route("cancel_action", []).targets == (0, 1, 2, 3, 4)


def test_an_action_nobody_here_serves_is_ignored_without_a_refusal() -> None:
    route = fleet(4).route("pick", [("v", "robot1")])
    assert route.targets == ()
    assert route.refusal == ""


def test_a_dispatch_for_a_robot_not_hosted_is_refused_once_naming_a_few_robots() -> None:
    route = fleet(100).route(GOTO, [("v", "robot101")])
    assert route.targets == ()
    assert route.refusal == ("addressed to robot 'robot101'; 'goto_waypoint' is served here for "
                             "robot1, robot2, robot3, robot4, robot5 and 95 more")


def test_a_dispatch_without_the_robot_key_says_which_key_is_missing() -> None:
    route = fleet(2).route(GOTO, [("robot", "robot1")])
    assert route.targets == ()
    assert route.refusal.startswith("no robot parameter 'v'; 'goto_waypoint' is served here for robot1")


def test_a_key_given_twice_goes_to_the_robot_of_the_last_value_whose_interface_refuses_it() -> None:
    # the addressed interface's own matching refuses the conflict with its reason; routing
    # must not silently drop it
    routes = fleet(3)
    assert routes.route(GOTO, [("v", "robot1"), ("v", "robot3")]).targets == (2,)
