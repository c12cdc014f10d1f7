"""ROSPlan's simulatedAction as this project runs it (ros/nodes/upstream_simulated_action.py): upstream's
choice of wait and the effects it writes for a dispatch."""
import random

from rosplan_multirobot.knowledge.base import KnowledgeKind, UpdateOp
from rosplan_multirobot.ros.nodes.upstream_simulated_action import effect_updates, simulated_duration


def test_a_fixed_duration_wins_over_the_planned_one_and_a_negative_one_means_planned():
    rng = random.Random(1)
    assert simulated_duration(5.0, 2.0, 0.0, rng) == 2.0
    assert simulated_duration(5.0, 0.0, 0.0, rng) == 0.0      # simulated_action.launch's default
    assert simulated_duration(5.0, -1.0, 0.0, rng) == 5.0


def test_a_spread_duration_varies_around_the_chosen_one_and_never_goes_below_zero():
    rng = random.Random(7)
    draws = [simulated_duration(1.0, -1.0, 0.5, rng) for _ in range(2000)]
    assert min(draws) >= 0.0 and len(set(draws)) > 1000
    assert 0.9 < sum(draws) / len(draws) < 1.1
    assert 0.0 in [simulated_duration(0.0, -1.0, 5.0, rng) for _ in range(50)]


def test_effects_bind_the_dispatch_values_and_key_them_by_the_predicates_parameter_names():
    updates = effect_updates(
        adds=[("robot_at", ["v", "to"]), ("visited", ["to"])], dels=[("robot_at", ["v", "from"])],
        bound={"v": "robot1", "from": "wp0", "to": "wp1"},
        keys={"robot_at": ["r", "wp"], "visited": ["wp"]})
    assert [(u.op, u.kind, u.name, u.values) for u in updates] == [
        (UpdateOp.ADD_KNOWLEDGE, KnowledgeKind.FACT, "robot_at", [("r", "robot1"), ("wp", "wp1")]),
        (UpdateOp.ADD_KNOWLEDGE, KnowledgeKind.FACT, "visited", [("wp", "wp1")]),
        (UpdateOp.REMOVE_KNOWLEDGE, KnowledgeKind.FACT, "robot_at", [("r", "robot1"), ("wp", "wp0")]),
    ]


def test_an_argument_naming_no_parameter_is_a_constant_and_unknown_keys_fall_back_to_the_names():
    [update] = effect_updates([("door_state", ["d", "open"])], [], {"d": "door1"}, {})
    assert update.values == [("d", "door1"), ("open", "open")]
