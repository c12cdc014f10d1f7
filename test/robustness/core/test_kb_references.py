"""Dangling references and corrupting values: an instance the metric or a goal condition names
cannot be removed; increase / scale that overflow are refused; instance names must be PDDL names.
Each refused request leaves the knowledge base byte-identical and a good request still works."""
import pytest
from kb_fixtures import doors_kb, fact, instance, snapshot

from rosplan_multirobot.knowledge import KnowledgeBase, KnowledgeError, Update
from rosplan_multirobot.pddl import load_domain, parse_problem
from rosplan_multirobot.pddl.errors import CLIP_LENGTH


def with_metric(expression="(+ (distance wp0 wp1) (total-time))"):
    kb = doors_kb()
    kb.apply(Update(op="add_metric", optimization="minimize", expression=expression))
    return kb


def distance(op, value, a="wp0", b="wp1"):
    return Update(op="add_knowledge", kind="function", name="distance", values=[("", a), ("", b)],
                  function_value=value, assign_op=op)


def refused(kb, updates, message):
    before = snapshot(kb)
    with pytest.raises(KnowledgeError) as info:
        kb.apply_all(updates)
    assert message in str(info.value)
    assert snapshot(kb) == before
    return str(info.value)


def still_works(kb):
    kb.apply(fact("add_knowledge", "visited", "wp2"))
    assert ("visited", "wp2") in kb.current.facts
    assert parse_problem(kb.problem_text(), kb.domain).init == kb.current


@pytest.mark.parametrize("updates", [
    [instance("remove_knowledge", "wp0")],
    [instance("remove_knowledge", "", "waypoint")],
    [instance("remove_knowledge", "wp5"), instance("remove_knowledge", "wp1")],
    [fact("add_knowledge", "visited", "wp3"), instance("remove_knowledge", "wp1")],
], ids=["by-name", "by-type", "second-of-a-run", "after-a-fact"])
def test_an_instance_the_metric_names_cannot_be_removed(updates):
    kb = with_metric()
    refused(kb, updates, "is used by the metric")
    assert kb.metric_expression()[1].to_pddl() == "(+ (distance wp0 wp1) (total-time))"
    still_works(kb)


def test_after_the_metric_is_removed_the_instance_can_go_and_nothing_names_it():
    kb = with_metric()
    kb.apply_all([Update(op="remove_metric"), instance("remove_knowledge", "wp0")])
    assert "wp0" not in kb.instances and kb.metric() is None
    text = kb.problem_text()
    assert "wp0" not in text
    parse_problem(text, kb.domain)


def test_a_metric_set_later_is_checked_like_the_problem_s():
    kb = doors_kb()
    kb.apply(Update(op="add_metric", optimization="maximize", expression="(distance wp3 wp4)"))
    refused(kb, [instance("remove_knowledge", "wp4")], "is used by the metric (maximize (distance wp3 wp4))")


def test_removing_an_instance_removes_its_facts_values_and_goal_literals():
    kb = doors_kb()
    kb.apply(fact("add_goal", "visited", "wp9"))
    kb.apply(instance("remove_knowledge", "wp9"))
    text = kb.problem_text()
    assert "wp9" not in text
    again = parse_problem(text, kb.domain)
    assert again.init == kb.current and KnowledgeBase(kb.domain, again).goals == kb.goals


def test_an_instance_a_non_literal_goal_names_cannot_be_removed():
    dom = load_domain(doors_kb().domain.filename)
    text = doors_kb().problem_text().replace("(:goal (and", "(:goal (and (or (visited wp3) (visited wp4))")
    kb = KnowledgeBase(dom, parse_problem(text, dom))
    refused(kb, [instance("remove_knowledge", "wp4")], "used by a goal condition that is not a literal")
    still_works(kb)


@pytest.mark.parametrize("updates,message", [
    ([distance("assign", 1e308), distance("increase", 1e308)], "overflows"),
    ([distance("assign", -1e308), distance("decrease", 1e308)], "overflows"),
    ([distance("assign", 1e200), distance("scale-up", 1e200)], "overflows"),
    ([distance("assign", 1e300), distance("scale-down", 1e-300)], "overflows"),
    ([distance("scale-down", 0.0)], "by 0"),
    ([distance("assign", float("inf"))], "must be finite"),
    ([distance("assign", float("nan"))], "must be finite"),
    ([distance("increase", float("-inf"))], "must be finite"),
], ids=["increase", "decrease", "scale-up", "scale-down", "scale-down-0", "assign-inf", "assign-nan", "increase-inf"])
def test_values_that_would_not_be_finite_are_refused(updates, message):
    kb = doors_kb()
    refused(kb, updates, message)
    still_works(kb)


@pytest.mark.parametrize("name", [
    "evil) (:init (robot_at robot1 wp9", "-", "?x", "a;comment", "two words", "wp(1", "1wp", "_wp",
    "wp\u00e9", "wp\n1", "wp.1", "a" * 201,
], ids=["injection", "dash", "variable", "comment", "space", "paren", "digit-first", "underscore-first",
        "non-ascii", "newline", "dot", "too-long"])
def test_instance_names_must_be_pddl_names(name):
    kb = doors_kb()
    refused(kb, [instance("add_knowledge", name)], "instance_name")
    still_works(kb)


def test_an_empty_instance_name_is_refused():
    refused(doors_kb(), [instance("add_knowledge", "   ")], "instance_name is empty")


def test_a_megabyte_name_is_refused_with_a_short_message():
    kb = doors_kb()
    message = refused(kb, [instance("add_knowledge", "w" * 1_000_000)], "characters long")
    assert len(message) < 4 * CLIP_LENGTH
    message = refused(kb, [fact("add_knowledge", "visited", "w" * 1_000_000)], "unknown object")
    assert len(message) < 4 * CLIP_LENGTH
    message = refused(kb, [fact("add_knowledge", "v" * 1_000_000, "wp1")], "unknown predicate")
    assert len(message) < 4 * CLIP_LENGTH


def test_good_names_with_dashes_digits_and_capitals_are_accepted():
    kb = doors_kb()
    kb.apply_all([instance("add_knowledge", "wp-11"), instance("add_knowledge", "Dock_2"),
                  fact("add_knowledge", "visited", "dock_2")])
    assert kb.instances["dock_2"] == "waypoint" and ("visited", "dock_2") in kb.current.facts
    parse_problem(kb.problem_text(), kb.domain)


def test_an_instance_removed_and_added_again_in_one_array_starts_with_no_facts():
    kb = doors_kb()
    kb.apply_all([instance("add_knowledge", "wp20"), fact("add_knowledge", "visited", "wp20")])
    kb.apply_all([instance("remove_knowledge", "wp20"), fact("add_knowledge", "visited", "wp3"),
                  instance("add_knowledge", "wp20"), fact("add_knowledge", "connected", "wp20", "wp3")])
    assert ("visited", "wp20") not in kb.current.facts
    assert ("connected", "wp20", "wp3") in kb.current.facts and ("visited", "wp3") in kb.current.facts


def test_ten_thousand_instances_removed_in_one_array_take_their_facts_and_goals():
    kb = doors_kb()
    n = 10000
    kb.apply_all([instance("add_knowledge", "x%d" % i) for i in range(n)]
                 + [fact("add_knowledge", "visited", "x%d" % i) for i in range(n)]
                 + [fact("add_goal", "visited", "x%d" % i) for i in range(0, n, 100)])
    kb.apply_all([u for i in range(n) for u in (instance("remove_knowledge", "x%d" % i),
                                                  fact("add_knowledge", "visited", "wp%d" % (i % 11)))])
    assert not [o for o in kb.instances if o.startswith("x")]
    assert not [f for f in kb.current.facts if f[1].startswith("x")]
    assert not [a for _, a in kb.goals if a[1].startswith("x")]
    assert snapshot(kb)[0] == snapshot(doors_kb())[0]
