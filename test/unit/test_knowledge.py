"""The knowledge base core: validated updates, all-or-nothing arrays, queries, problem round trip."""
import pytest
from pddl_plans import SEED_PROBLEMS, load

from rosplan_multirobot.knowledge import KnowledgeBase, KnowledgeError, Query, Update
from rosplan_multirobot.pddl import parse_problem


def kb(domain="doors", problem="sim1"):
    dom, prob = load(domain, problem)
    return KnowledgeBase(dom, prob)


def fact(op, name, negative=False, **values):
    return Update(op=op, kind="fact", name=name, values=list(values.items()), is_negative=negative)


def test_initial_state_goals_and_metric_come_from_the_problem():
    k = kb()
    assert k.facts("robot_at") == [("robot_at", "robot1", "wp1"), ("robot_at", "robot2", "wp0")]
    assert k.goals == [(True, ("robot_at", "robot2", "wp10")), (True, ("close", "b"))]
    assert k.instances_of("door") == ["a", "b"]
    assert kb("rover", "problem").metric() == ("minimize", "(total-time)")


@pytest.mark.parametrize("update,message", [
    (fact("add_knowledge", "robot-at", v="robot1", wp="wp3"), "unknown predicate 'robot-at' (did you mean 'robot_at'?)"),
    (fact("add_knowledge", "robot_at", v="robot1"), "missing parameter 'wp'"),
    (fact("add_knowledge", "robot_at", v="robot1", wp="wp33"), "unknown object 'wp33'"),
    (fact("add_knowledge", "robot_at", v="a", wp="wp3"), "object 'a' is a door, but parameter 'v'"),
    (fact("add_knowledge", "robot_at", v="robot1", wp="wp3", x="y"), "takes 2 arguments, got 3 (key 'x' names no parameter"),
    (Update(op="add_knowledge", kind="instance", instance_name="d9", instance_type="drone"), "unknown type 'drone'"),
    (Update(op="add_knowledge", kind="function", name="distance", values=[("from", "wp0"), ("to", "wp1")],
            function_value=1.0, assign_op="increase_twice"), "unknown assign operation"),
    (Update(op="add_knowledge", kind="function", name="distance", values=[("from", "wp0"), ("to", "wp7")],
            function_value=1.0, assign_op="increase"), "has no value yet"),
    (Update(op="add_metric", optimization="minimise", expression="(total-time)"), "'minimize' or 'maximize'"),
    (Update(op="add_metric", optimization="minimize", expression="(fuel robot1)"), "unknown function 'fuel'"),
    (Update(op="frobnicate"), "unknown update type"),
])
def test_invalid_updates_are_refused_and_change_nothing(update, message):
    k = kb()
    before = (dict(k.instances), k.current.copy(), list(k.goals), k.metric())
    with pytest.raises(KnowledgeError) as info:
        k.apply(update)
    assert message in str(info.value)
    assert (k.instances, k.current, k.goals, k.metric()) == before


def test_update_array_is_all_or_nothing():
    k = kb()
    move = [fact("remove_knowledge", "robot_at", v="robot1", wp="wp1"),
            fact("add_knowledge", "robot_at", v="robot1", wp="wp3")]
    with pytest.raises(KnowledgeError, match="update 3 of 3"):
        k.apply_all(move + [fact("add_knowledge", "visited", wp="nowhere")])
    assert ("robot_at", "robot1", "wp1") in k.current.facts
    assert ("robot_at", "robot1", "wp3") not in k.current.facts
    k.apply_all(move)
    # in the order added, as upstream's list of facts: robot1's new place after robot2's
    assert k.facts("robot_at") == [("robot_at", "robot2", "wp0"), ("robot_at", "robot1", "wp3")]


def test_remove_with_missing_values_removes_every_match_and_positional_values():
    k = kb()
    k.apply(fact("remove_knowledge", "connected", **{"from": "wp0"}))
    assert not [f for f in k.facts("connected") if f[1] == "wp0"]
    assert [f for f in k.facts("connected") if f[2] == "wp0"]
    k.apply(Update(op="add_knowledge", name="visited", values=[("", "wp9")]))
    assert ("visited", "wp9") in k.current.facts
    k.apply(fact("add_knowledge", "visited", True, wp="wp9"))   # a negative fact makes it false
    assert ("visited", "wp9") not in k.current.facts


def test_functions_instances_goals_metric():
    k = kb()
    key = [("from", "wp0"), ("to", "wp1")]
    k.apply(Update(op="add_knowledge", kind="function", name="distance", values=key, function_value=2, assign_op="scale-up"))
    assert k.current.fluents[("distance", "wp0", "wp1")] == pytest.approx(4.242)
    k.apply(Update(op="add_knowledge", kind="instance", instance_name="robot3", instance_type="robot"))
    k.apply(fact("add_knowledge", "robot_at", v="robot3", wp="wp9"))
    k.apply(fact("add_goal", "visited", wp="wp9"))
    k.apply(Update(op="add_metric", optimization="Minimize", expression="(total-time)"))
    assert k.metric() == ("minimize", "(total-time)")
    k.apply(Update(op="remove_knowledge", kind="instance", instance_name="robot1"))
    assert "robot1" not in k.instances and not [f for f in k.current.facts if "robot1" in f]
    k.apply(fact("remove_goal", "robot_at"))
    assert k.goals == [(True, ("close", "b")), (True, ("visited", "wp9"))]
    k.clear()
    assert k.current.facts == set() and k.instances == {} and k.goals == [] and k.metric() is None


def test_queries():
    k = kb()
    res = k.query([Query(name="robot_at", values=[("v", "robot1"), ("wp", "wp1")]),
                   Query(name="robot_at", values=[("v", "robot1"), ("wp", "wp2")]),
                   Query(name="open", values=[("d", "a")], is_negative=True),
                   Query(name="robot_at", values=[("v", "robot2")]),
                   Query(kind="function", name="distance", values=[("from", "wp0"), ("to", "wp3")], function_value=1.581)])
    assert [ok for ok, _ in res] == [True, False, True, True, True]
    assert res[1][1] == "(robot_at robot1 wp2)"
    with pytest.raises(KnowledgeError, match="unknown predicate"):
        k.query([Query(name="robot-at")])


@pytest.mark.parametrize("domain,problem", SEED_PROBLEMS)
def test_problem_text_round_trips(domain, problem):
    k = kb(domain, problem)
    again = parse_problem(k.problem_text(), k.domain)
    assert again.init == k.current
    assert KnowledgeBase(k.domain, again).goals == k.goals
    assert again.metric == k.metric()


def test_a_failed_array_undoes_every_kind_of_change():
    k = kb("rover", "problem")
    before = (dict(k.instances), k.current.copy(), list(k.goals), k.metric())
    changes = [
        Update(op="add_knowledge", kind="instance", instance_name="rover9", instance_type="object"),
        Update(op="add_knowledge", kind="function", name="battery-amount", values=[("", "rover1")],
               function_value=5.0, assign_op="decrease"),
        Update(op="add_knowledge", kind="function", name="battery-amount", values=[("", "rover9")],
               function_value=70.0, assign_op="assign"),
        Update(op="remove_knowledge", kind="fact", name="can-move", values=[("", "waypoint1")]),
        Update(op="add_knowledge", kind="fact", name="at", values=[("", "rover9"), ("", "waypoint1")]),
        Update(op="remove_knowledge", kind="instance", instance_name="rover2"),
        Update(op="add_goal", kind="fact", name="at", values=[("", "rover1"), ("", "waypoint2")]),
        Update(op="remove_metric"),
    ]
    k.apply_all(changes)      # every one of them is valid ...
    assert k.current.fluents[("battery-amount", "rover1")] == 45.0 and "rover2" not in k.instances
    k = kb("rover", "problem")
    with pytest.raises(KnowledgeError, match="update 9 of 9"):
        k.apply_all(changes + [fact("add_knowledge", "at", nowhere="x")])   # ... but the last is not
    assert (k.instances, k.current, k.goals, k.metric()) == before


def test_sensed_predicates_are_kept_per_predicate_of_the_domain_and_survive_clear():
    k = kb()
    assert not k.is_sensed("robot_at")
    k.set_sensed("ROBOT_AT", True)
    assert k.is_sensed("robot_at")
    with pytest.raises(KnowledgeError, match="unknown predicate 'robot-at'"):
        k.set_sensed("robot-at", True)
    k.clear()
    assert k.is_sensed("robot_at")


def test_a_one_of_constraint_holds_ground_facts_and_counts_those_true():
    k = kb()
    at = [Query(name="robot_at", values=[("v", "robot1"), ("wp", w)]) for w in ("wp1", "wp2")]
    assert k.add_one_of(at) == 1                      # robot1 is at wp1
    assert k.one_of == [(("robot_at", "robot1", "wp1"), ("robot_at", "robot1", "wp2"))]
    for bad, why in [([Query(name="robot_at", values=[("v", "robot1")])], "missing parameter"),
                     ([Query(kind="function", name="distance")], "facts only"),
                     ([], "at least one fact")]:
        with pytest.raises(KnowledgeError, match=why):
            k.add_one_of(bad)
    assert len(k.one_of) == 1                         # nothing recorded by a refused one
    k.clear()
    assert k.one_of == []
