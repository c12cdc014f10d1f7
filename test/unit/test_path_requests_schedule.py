"""Staggered goto requests (seed simulation 3): parsing, validation and the schedule."""
import pytest

from rosplan_multirobot.scenario.path_requests import (
    GotoRequest,
    RequestEnd,
    RequestError,
    RequestOutcome,
    due,
    parse_requests,
)

WAYPOINTS = ["wp1_1", "wp8_3", "wp8_1", "wp3_5", "wp1_5", "wp8_4"]
SIM3 = [{"t": 5, "robot": "robot3", "from": "wp1_5", "to": "wp8_4"},
        {"t": 0, "robot": "robot1", "from": "wp1_1", "to": "wp8_3"},
        {"t": 0, "robot": "robot2", "from": "wp8_1", "to": "wp3_5"}]


def test_requests_are_sorted_by_time_stably():
    reqs = parse_requests(SIM3, WAYPOINTS)
    assert [r.robot for r in reqs] == ["robot1", "robot2", "robot3"]
    assert reqs[2] == GotoRequest(5.0, "robot3", "wp1_5", "wp8_4")


def test_parameters_follow_the_goto_operator():
    r = GotoRequest(0.0, "robot1", "wp1_1", "wp8_3")
    assert r.parameters() == [("v", "robot1"), ("from", "wp1_1"), ("to", "wp8_3")]


def test_due_returns_the_next_requests_whose_time_has_come():
    reqs = parse_requests(SIM3, WAYPOINTS)
    assert [r.robot for r in due(reqs, 0, 0.0)] == ["robot1", "robot2"]
    assert due(reqs, 2, 4.99) == []
    assert [r.robot for r in due(reqs, 2, 5.0)] == ["robot3"]
    assert due(reqs, 3, 100.0) == []


@pytest.mark.parametrize("items, message", [
    ([{"t": 0, "robot": "robot1", "from": "wp1_1"}], "missing to"),
    ([{"t": 0, "robot": "robot1", "from": "wp1_1", "to": "wp9_9"}], "unknown waypoint 'wp9_9'"),
    ([{"t": -1, "robot": "robot1", "from": "wp1_1", "to": "wp8_3"}], "must not be negative"),
    ([{"t": "soon", "robot": "robot1", "from": "wp1_1", "to": "wp8_3"}], "number of seconds"),
    (["robot1"], "expected a mapping"),
    ({"robot1": 1}, "expected a list"),
    ([{"t": 0, "robot": "robot1", "from": "wp1_1", "to": "wp8_3"},
      {"t": 5, "robot": "robot1", "from": "wp8_3", "to": "wp1_1"}], "robot1 requested more"),
])
def test_bad_requests_are_refused_with_the_reason(items, message):
    with pytest.raises(RequestError, match=message):
        parse_requests(items, WAYPOINTS)


def test_a_request_end_is_logged_as_its_outcome_and_reason():
    assert RequestEnd(RequestOutcome.SUCCEEDED).text() == "succeeded"
    assert RequestEnd(RequestOutcome.FAILED, "blocked").text() == "failed: blocked"
    assert RequestOutcome("failed") is RequestOutcome.FAILED
