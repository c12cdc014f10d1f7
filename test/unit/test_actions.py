import pytest

from rosplan_multirobot.actions.durations import DurationModel
from rosplan_multirobot.actions.matching import GroundFact, ground_effects, match_dispatch

GOTO = ["v", "from", "to"]


def goto(**params):
    return list(params.items())


def test_accepts_own_robot_and_binds_every_parameter():
    m = match_dispatch("goto_waypoint", [("v", "robot1"), ("from", "wp1"), ("to", "wp3")],
                       robot_name="robot1", pddl_action_name="goto_waypoint",
                       operator_parameters=GOTO)
    assert m.accepted
    assert m.bindings == {"v": "robot1", "from": "wp1", "to": "wp3"}


def test_action_addressed_to_another_robot_is_ignored_with_reason():
    m = match_dispatch("goto_waypoint", [("v", "robot2"), ("from", "wp0"), ("to", "wp5")],
                       robot_name="robot1", pddl_action_name="goto_waypoint",
                       operator_parameters=GOTO)
    assert not m
    assert "robot2" in m.reason and "robot1" in m.reason


def test_other_action_name_is_ignored():
    m = match_dispatch("open_door", [("v", "robot1")], robot_name="robot1",
                       pddl_action_name="goto_waypoint", operator_parameters=GOTO)
    assert not m.accepted and "open_door" in m.reason


def test_missing_operator_parameter_is_named():
    m = match_dispatch("goto_waypoint", [("v", "robot1"), ("from", "wp1")],
                       robot_name="robot1", pddl_action_name="goto_waypoint",
                       operator_parameters=GOTO)
    assert not m.accepted and "to" in m.reason


def test_missing_robot_key_and_custom_robot_key():
    m = match_dispatch("stack", [("r", "r1"), ("b1", "a"), ("b2", "b")], robot_name="r1",
                       pddl_action_name="stack", operator_parameters=["r", "b1", "b2"])
    assert not m.accepted and "'v'" in m.reason
    m = match_dispatch("stack", [("r", "r1"), ("b1", "a"), ("b2", "b")], robot_name="r1",
                       pddl_action_name="stack", operator_parameters=["?r", "?b1", "?b2"],
                       robot_param_key="r")
    assert m.accepted


def test_conflicting_duplicate_key_is_refused():
    m = match_dispatch("goto_waypoint", [("v", "robot1"), ("to", "wp1"), ("to", "wp2"),
                                         ("from", "wp0")], robot_name="robot1",
                       pddl_action_name="goto_waypoint", operator_parameters=GOTO)
    assert not m.accepted and "twice" in m.reason


def test_unknown_operator_parameters_require_only_the_robot():
    m = match_dispatch("goto_waypoint", [("v", "robot1")], robot_name="robot1",
                       pddl_action_name="goto_waypoint", operator_parameters=None)
    assert m.accepted


def test_ground_effects_uses_predicate_keys_and_deletes_first():
    facts = ground_effects(adds=[("robot_at", ["v", "to"]), ("visited", ["to"])],
                           deletes=[("robot_at", ["v", "from"])],
                           bindings={"v": "robot1", "from": "wp1", "to": "wp3"},
                           predicate_parameters={"robot_at": ["v", "wp"], "visited": ["wp"]})
    assert facts == [GroundFact(False, "robot_at", (("v", "robot1"), ("wp", "wp1"))),
                     GroundFact(True, "robot_at", (("v", "robot1"), ("wp", "wp3"))),
                     GroundFact(True, "visited", (("wp", "wp3"),))]


def test_ground_effects_keeps_constants():
    facts = ground_effects(adds=[("holding", ["r", "table"])], deletes=[],
                           bindings={"r": "r1"})
    assert facts[0].values == (("r", "r1"), ("table", "table"))


def test_duration_noise_bounds_and_reproducibility():
    a, b = DurationModel(0.3, seed=4), DurationModel(0.3, seed=4)
    xs = [a.sample(10.0) for _ in range(200)]
    assert xs == [b.sample(10.0) for _ in range(200)]
    assert 7.0 <= min(xs) < 8.0 and 12.0 < max(xs) <= 13.0
    assert DurationModel(0.0).sample(4.0) == 4.0


def test_duration_noise_out_of_range_is_refused():
    with pytest.raises(ValueError, match="duration_noise"):
        DurationModel(1.5)


# --- recovery after a failed goto ---------------------------------------------------------------
from rosplan_multirobot.actions.recovery import (  # noqa: E402
    location_facts,
    moved_location_facts,
    recovered_waypoint,
)
from rosplan_multirobot.world import open_world  # noqa: E402


def test_robot_at_is_recovered_only_within_half_a_cell_of_a_slot():
    world = open_world(12, 8, waypoints={"wp1": (3, 3), "wp2": (8, 3)})
    x, y = world.cell_center((8, 3))
    assert recovered_waypoint(world, x - 0.2, y) == "wp2"
    # 0.47 m short of wp2's centre: on the slot (7, 3) next to it, within a quarter metre
    assert recovered_waypoint(world, x - 0.47, y) == "wp2"
    # 0.8 m short: 0.3 m from the nearest slot centre, more than half a cell (0.25 m)
    assert recovered_waypoint(world, x - 0.8, y) is None
    assert recovered_waypoint(world, x - 0.8, y, tolerance=0.4) == "wp2"
    # a robot on a slot shared by no other waypoint: the preferred waypoint wins a tie
    assert recovered_waypoint(world, *world.cell_center((3, 3)), prefer=["wp2"]) == "wp1"


def test_a_move_deletes_the_old_robot_at_first():
    deletes = [("robot_at", ["?v", "?from"])]
    facts = moved_location_facts(deletes, {"v": "r1"}, "from", "wp1", "wp2",
                                 {"robot_at": ["v", "wp"]})
    assert [(f.add, f.values[1][1]) for f in facts] == [(False, "wp1"), (True, "wp2")]
    assert [f.add for f in moved_location_facts(deletes, {"v": "r1"}, "from", None, "wp2")] \
        == [True]


def test_location_facts_rebinds_the_from_waypoint_of_the_robot_at_delete():
    deletes = [("robot_at", ["?v", "?from"]), ("other", ["?v"])]
    facts = location_facts(deletes, {"v": "robot1", "from": "wp1", "to": "wp3"}, "from", "wp6",
                           {"robot_at": ["v", "wp"]})
    assert [(f.add, f.predicate, f.values) for f in facts] == [
        (True, "robot_at", (("v", "robot1"), ("wp", "wp6")))]
