"""PlanDispatcher driven by hand: feedback handling, timeouts, dead ends, cancel."""
import logging

import pytest
from dispatch_helpers import load_seed, precedences_for

from rosplan_multirobot.dispatch import (
    CANCELLED,
    FAILED,
    RUNNING,
    SUCCEEDED,
    ManualClock,
    PlanDispatcher,
    StateKnowledge,
    make_items,
)
from rosplan_multirobot.dispatch import feedback as fb
from rosplan_multirobot.pddl import ground_action


def make(mode="multirobot", **options):
    domain, problem, steps = load_seed("sim1")
    state = problem.init.copy()
    sent, clock = [], ManualClock()
    items = make_items(domain, problem, steps, ground_action)
    pre = precedences_for(domain, problem, steps) if mode == "graph" else None
    d = PlanDispatcher(items, mode, StateKnowledge(state), sent.append, clock, precedences=pre,
                       goal=problem.goal, **options)
    return d, sent, clock, state


def run_action(d, state, item, status=fb.SUCCEEDED):
    """What an action interface does: enable (at-start effects), then succeed (at-end effects)."""
    item.action.apply("at_start", state, item.step.duration)
    assert d.feedback(item.action_id, fb.ENABLED)
    if status == fb.SUCCEEDED:
        item.action.apply("at_end", state, item.step.duration)
    return d.feedback(item.action_id, status)


def test_unknown_and_duplicate_feedback_are_ignored_with_a_log_line(caplog):
    d, sent, clock, state = make()
    d.start()
    assert [i.action_id for i in sent] == [0, 1]
    with caplog.at_level(logging.WARNING):
        assert d.feedback(42, fb.SUCCEEDED) is False
        assert d.feedback(0, 77) is False
        assert run_action(d, state, sent[0])
        assert d.feedback(0, fb.SUCCEEDED) is False    # duplicate
        assert d.feedback(5, fb.SUCCEEDED) is False    # never dispatched
    assert "unknown action 42" in caplog.text and "duplicate" in caplog.text
    assert d.outcome == RUNNING and [i.action_id for i in sent] == [0, 1, 2]


def test_feedback_for_another_plan_is_ignored():
    d, sent, clock, state = make()
    d.start()
    assert d.feedback(0, fb.ENABLED, plan_id=3) is False
    assert d.records[0].status == "dispatched"


def test_legacy_string_feedback_is_understood():
    d, sent, clock, state = make()
    d.start()
    sent[0].action.apply("at_start", state)
    assert d.feedback(0, "action enabled")
    sent[0].action.apply("at_end", state)
    assert d.feedback(0, "action achieved")
    assert d.records[0].status == "done"


def test_whole_plan_by_hand_succeeds_with_goal_achieved():
    d, sent, clock, state = make()
    d.start()
    done = 0
    while done < len(sent):
        clock.t += 1
        run_action(d, state, sent[done])
        done += 1
    assert d.outcome == SUCCEEDED and d.goal_achieved and len(sent) == 7


def test_action_failed_stops_dispatch_and_fails_once_active_actions_end():
    d, sent, clock, state = make()
    d.start()
    run_action(d, state, sent[0], fb.FAILED)
    assert d.outcome == RUNNING and d.failure_kind == "action_failed"   # action 1 still runs
    run_action(d, state, sent[1])
    assert d.outcome == FAILED and len(sent) == 2


def test_graph_mode_handles_action_failed():
    d, sent, clock, state = make("graph")
    d.start()
    run_action(d, state, sent[1])
    run_action(d, state, sent[0], fb.FAILED)
    assert d.outcome == FAILED and d.failure_kind == "action_failed"


@pytest.mark.parametrize("mode", ["graph", "multirobot"])
def test_timeout_is_planned_duration_times_factor(mode):
    d, sent, clock, state = make(mode, action_timeout_factor=1.5)
    d.start()
    assert d.next_wakeup() == pytest.approx(15.0)
    clock.t = 14.9
    d.tick()
    assert d.outcome == RUNNING
    clock.t = 15.0
    d.tick()
    assert d.outcome == FAILED and d.failure_kind == "timeout"


def test_dead_end_fails_instead_of_waiting_forever():
    d, sent, clock, state = make("graph")
    state.facts.discard(("unlock", "b", "wp3", "wp5", "wp8"))   # open_door can never start
    d.start()
    run_action(d, state, sent[0])
    run_action(d, state, sent[1])
    assert d.outcome == FAILED and d.failure_kind == "dead_end"
    assert "unlock b wp3 wp5 wp8" in d.failure


def test_concurrent_timed_fails_when_an_action_is_late():
    d, sent, clock, state = make("concurrent_timed", late_tolerance=0.5)
    d.start()
    assert d.next_wakeup() == pytest.approx(10.001)      # action 3's planned start
    clock.t = 10.4
    d.tick()
    assert d.failure_kind == ""
    clock.t = 10.5
    d.tick()
    assert d.failure_kind == "late"


def test_cancel_ends_the_dispatch():
    d, sent, clock, state = make()
    d.start()
    d.cancel()
    assert d.outcome == CANCELLED and d.finished
    assert d.feedback(0, fb.ENABLED) is False


def test_unknown_mode_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown dispatch mode 'fastest'"):
        make("fastest")


def make_cancelling(mode="multirobot", **options):
    cancelled = []
    d, sent, clock, state = make(mode, cancel_sink=cancelled.append, **options)
    return d, sent, clock, state, cancelled


def test_a_failed_action_cancels_the_running_ones_and_ends_the_plan_at_once():
    d, sent, clock, state, cancelled = make_cancelling()
    d.start()
    assert [i.action_id for i in sent] == [0, 1]
    run_action(d, state, sent[0], fb.FAILED)
    assert [i.action_id for i in cancelled] == [1]
    assert d.records[1].status == "cancelled"
    assert d.outcome == FAILED and d.failure_kind == "action_failed"
    assert d.feedback(1, fb.FAILED) is False     # its answer comes after the plan ended


def test_a_timeout_cancels_the_timed_out_action_and_the_others_once():
    d, sent, clock, state, cancelled = make_cancelling(action_timeout_factor=1.5)
    d.start()
    clock.t = 15.0
    d.tick()
    d.tick()
    assert sorted(i.action_id for i in cancelled) == [0, 1]
    assert d.cancelled_ids == [0, 1]
    assert d.outcome == FAILED and d.failure_kind == "timeout"
    assert d.records[0].status in ("timed_out", "cancelled")


def test_cancel_dispatch_cancels_the_running_actions():
    d, sent, clock, state, cancelled = make_cancelling()
    d.start()
    run_action(d, state, sent[0])
    assert [i.action_id for i in d.active_items()] == [1, 2]
    d.cancel()
    assert d.outcome == CANCELLED
    assert [i.action_id for i in cancelled] == [1, 2]
    assert [d.records[i].status for i in (0, 1, 2)] == ["done", "cancelled", "cancelled"]


def test_a_finished_action_is_not_cancelled():
    d, sent, clock, state, cancelled = make_cancelling()
    d.start()
    run_action(d, state, sent[1])                # action 1 done before action 0 fails
    run_action(d, state, sent[0], fb.FAILED)
    assert 1 not in d.cancelled_ids and d.records[1].status == "done"
