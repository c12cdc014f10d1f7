"""KeyValue keys: by parameter name in any order, or -- when some key names no parameter, as
upstream's action interfaces write ('TODO THE LABEL') -- by position, the count and the types
still checked and a wrong one still refused."""
import pytest
from kb_fixtures import doors_kb, fact, snapshot

from rosplan_multirobot.knowledge import KnowledgeError, Query, Update

LABEL = "TODO THE LABEL"


def test_upstream_labels_bind_by_position():
    kb = doors_kb()
    kb.apply_all([fact("remove_knowledge", "robot_at", "robot1", "wp1", keys=[LABEL, LABEL]),
                  fact("add_knowledge", "robot_at", "robot1", "wp3", keys=[LABEL, LABEL]),
                  fact("add_knowledge", "visited", "wp3", keys=[LABEL])])
    assert kb.facts("robot_at") == [("robot_at", "robot2", "wp0"), ("robot_at", "robot1", "wp3")]
    assert ("visited", "wp3") in kb.current.facts


def test_names_in_any_order_bind_by_name():
    kb = doors_kb()
    kb.apply(fact("add_knowledge", "robot_at", "wp5", "robot1", keys=["wp", "v"]))
    assert ("robot_at", "robot1", "wp5") in kb.current.facts


def test_a_key_that_names_its_own_position_mixes_with_labels():
    kb = doors_kb()
    kb.apply(fact("add_knowledge", "robot_at", "robot2", "wp6", keys=["v", "location"]))
    assert ("robot_at", "robot2", "wp6") in kb.current.facts


def test_functions_and_queries_read_labels_by_position_too():
    kb = doors_kb()
    kb.apply(Update(op="add_knowledge", kind="function", name="distance", values=[(LABEL, "wp0"), (LABEL, "wp1")],
                    function_value=7.0))
    assert kb.current.fluents[("distance", "wp0", "wp1")] == 7.0
    assert kb.query([Query(name="robot_at", values=[(LABEL, "robot1"), (LABEL, "wp1")])]) == [(True, "")]
    assert kb.query([Query(name="robot_at", values=[(LABEL, "robot1")])]) == [(True, "")]


@pytest.mark.parametrize("values,message", [
    ([(LABEL, "robot1")], "takes 2 arguments, got 1 (key 'todo the label' names no parameter"),
    ([(LABEL, "robot1"), (LABEL, "wp1"), (LABEL, "wp2")], "takes 2 arguments, got 3"),
    ([(LABEL, "wp1"), (LABEL, "robot1")], "object 'wp1' is a waypoint, but parameter 'v'"),
    ([(LABEL, "robot1"), (LABEL, "wp77")], "unknown object 'wp77' for parameter 'wp'"),
    ([("wp", "robot1"), (LABEL, "wp1")], "keyed 'wp', which is parameter 2"),
    ([("a", "robot1"), ("b", "wp1"), ("c", "wp2")], "keys 'a', 'b', 'c' name no parameter"),
], ids=["too-few", "too-many", "wrong-type", "unknown-object", "ambiguous", "three-strangers"])
def test_a_wrong_positional_update_is_still_refused(values, message):
    kb = doors_kb()
    before = snapshot(kb)
    with pytest.raises(KnowledgeError) as info:
        kb.apply(Update(op="add_knowledge", kind="fact", name="robot_at", values=values))
    assert message in str(info.value)
    assert snapshot(kb) == before


def test_removal_by_position_with_trailing_values_missing_removes_every_match():
    kb = doors_kb()
    kb.apply(Update(op="remove_knowledge", kind="fact", name="connected", values=[(LABEL, "wp0")]))
    assert not [f for f in kb.facts("connected") if f[1] == "wp0"]
    assert [f for f in kb.facts("connected") if f[2] == "wp0"]


def warned_kb():
    kb = doors_kb()
    told = []
    kb.warn = told.append
    return kb, told


def test_keys_of_which_none_names_a_parameter_are_read_by_position_and_warned():
    """Issue 31: keys that match no parameter at all (a typo, another domain's labels) used to
    be read by position in silence; they still are, and the node is told which keys and which
    parameters."""
    kb, told = warned_kb()
    kb.apply(fact("add_knowledge", "robot_at", "robot1", "wp5", keys=["robot", "place"]))
    assert ("robot_at", "robot1", "wp5") in kb.current.facts
    assert len(told) == 1
    assert ("predicate 'robot_at': no key of 'robot', 'place' names a parameter of it (v, wp): "
            "the values are read by position") == told[0]


def test_a_function_or_query_with_no_matching_key_warns_too():
    kb, told = warned_kb()
    kb.apply(Update(op="add_knowledge", kind="function", name="distance", values=[("a", "wp0"), ("b", "wp1")],
                    function_value=3.0))
    assert kb.current.fluents[("distance", "wp0", "wp1")] == 3.0
    assert kb.query([Query(name="robot_at", values=[("robot", "robot1"), ("place", "wp1")])]) == [(True, "")]
    assert len(told) == 2
    assert "'distance': no key of 'a', 'b' names a parameter of it (from, to)" in told[0]
    assert "'robot_at': no key of 'robot', 'place' names a parameter of it (v, wp)" in told[1]


def test_a_refused_update_with_no_matching_key_is_warned_and_changes_nothing():
    kb, told = warned_kb()
    before = snapshot(kb)
    with pytest.raises(KnowledgeError, match="object 'wp1' is a waypoint"):
        kb.apply(fact("add_knowledge", "robot_at", "wp1", "robot1", keys=["robot", "place"]))
    assert snapshot(kb) == before
    assert len(told) == 1 and "no key of 'robot', 'place'" in told[0]


@pytest.mark.parametrize("keys", [[LABEL, LABEL], ["", ""], ["v", "wp"], ["wp", "v"], ["v", "place"],
                                  ["", "place"]],
                         ids=["upstream-label", "empty", "names", "names-swapped", "one-name", "one-empty"])
def test_no_warning_when_a_key_names_a_parameter_is_empty_or_is_upstreams_label(keys):
    kb, told = warned_kb()
    values = ["wp5", "robot1"] if keys == ["wp", "v"] else ["robot1", "wp5"]
    kb.apply(fact("add_knowledge", "robot_at", *values, keys=keys))
    assert ("robot_at", "robot1", "wp5") in kb.current.facts
    assert told == []
