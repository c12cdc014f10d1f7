"""The dispatcher refuses a plan older than the last one parsed (issue 31: a plan that could not
be published left the one before it to be dispatched)."""
import pytest

from rosplan_multirobot.dispatch.freshness import held_plan_id, parsed_plan_id, stale_plan


def test_a_plan_older_than_the_last_parsed_is_refused_naming_both_ids():
    why = stale_plan(1, 2)
    assert "id 1" in why and "plan 2" in why and "parse the plan again" in why


def test_the_last_parsed_plan_and_a_newer_one_are_dispatched():
    assert stale_plan(2, 2) == ""
    assert stale_plan(3, 2) == ""     # the parameter not yet written: the plan is no older


def test_without_the_parser_s_id_a_plan_older_than_one_already_received_is_refused():
    assert "arrived before it" in stale_plan(4, None, newest_received=5)
    assert stale_plan(5, None, newest_received=5) == ""


def test_the_parser_s_id_decides_over_plans_published_by_hand():
    # a hand-published plan 43 came first; the parser's plan 4 is its last one: dispatched
    assert stale_plan(4, 4, newest_received=43) == ""
    assert "older than plan 4" in stale_plan(3, 4, newest_received=43)


def test_plans_without_an_id_are_not_compared():
    assert held_plan_id([]) is None           # the empty plan
    assert held_plan_id([0, 0]) is None       # upstream's parser sets no id
    assert stale_plan(None, 7, 9) == ""


def test_a_plan_whose_actions_disagree_on_the_id_is_an_error():
    assert held_plan_id([3, 3, 3]) == 3
    with pytest.raises(ValueError, match="different plan ids"):
        held_plan_id([3, 4])


@pytest.mark.parametrize("value", [None, True, 1.5, "3", -1, 0, 2**31])
def test_a_parameter_that_is_not_an_id_is_ignored(value):
    assert parsed_plan_id(value) is None


def test_the_parameter_as_written_by_the_parser_is_read():
    assert parsed_plan_id(12) == 12
