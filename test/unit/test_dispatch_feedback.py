"""PlanDispatcher driven by hand: feedback handling, timeouts, dead ends, cancel."""
import logging

import pytest
from dispatch_helpers import load_seed, precedences_for

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.dispatch import (
    CANCELLED,
    FAILED,
    RUNNING,
    SUCCEEDED,
    FailureKind,
    ManualClock,
    PlanDispatcher,
    StateKnowledge,
    make_items,
)
from rosplan_multirobot.dispatch.knowledge import KnowledgeUnavailable
from rosplan_multirobot.pddl import ground_action
from rosplan_multirobot.planning.graph import build_plan_graph


def make(mode="multirobot", with_graph=False, **options):
    domain, problem, steps = load_seed("sim1")
    state = problem.init.copy()
    sent, clock = [], ManualClock()
    items = make_items(domain, problem, steps, ground_action)
    pre = precedences_for(domain, problem, steps) if mode == "graph" else None
    graph = build_plan_graph(domain, problem, steps) if with_graph else None
    d = PlanDispatcher(items, mode, StateKnowledge(state), sent.append, clock, precedences=pre,
                       goal=problem.goal, graph=graph, **options)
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
    assert d.next_wakeup() == pytest.approx(10.001)      # action 2's planned start
    sent[1].action.apply("at_start", state)
    d.feedback(1, fb.ENABLED)                              # robot2's goto runs late
    clock.t = 10.0
    run_action(d, state, sent[0])
    clock.t = 10.4
    d.tick()
    assert d.failure_kind is None and [i.action_id for i in sent] == [0, 1, 2, 3]
    clock.t = 10.5
    d.tick()
    assert d.failure_kind == "late" and "action 1 " in d.failure


@pytest.mark.parametrize("mode", ["concurrent_on_completion", "sequential_on_completion",
                                  "sequential_timed", "concurrent_timed"])
def test_rosplans_modes_check_the_conditions_before_dispatching(mode):
    d, sent, clock, state = make(mode)
    state.facts.discard(("robot_at", "robot1", "wp1"))      # action 0 cannot start
    d.start()
    assert 0 not in [i.action_id for i in sent]
    assert d.failure_kind == "precondition_false" and "(robot_at robot1 wp1)" in d.failure
    assert d.records[0].status == "failed"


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


def test_without_a_plan_graph_a_failed_action_cancels_every_running_one():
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


def test_a_failure_cancels_only_the_running_actions_that_depend_on_it():
    # sim1: robot1's goto (0) fails while robot2's goto (1) runs; 1 does not depend on 0
    d, sent, clock, state, cancelled = make_cancelling(with_graph=True)
    d.start()
    sent[1].action.apply("at_start", state)
    d.feedback(1, fb.ENABLED)
    run_action(d, state, sent[0], fb.FAILED)
    assert cancelled == [] and d.records[1].status == "executing"
    assert d.outcome == RUNNING and d.failure_kind == "action_failed"
    assert d.next_wakeup() is not None                   # its timeout still bounds the wait
    sent[1].action.apply("at_end", state)
    d.feedback(1, fb.SUCCEEDED)                          # it runs to its end
    assert d.outcome == FAILED and len(sent) == 2


def test_a_running_dependent_of_the_failed_action_is_cancelled():
    # open_door (2) and robot1's goto through it (3) run together; 3 depends on 2, robot2's
    # goto (4) waits for 2 and is never dispatched
    d, sent, clock, state, cancelled = make_cancelling(with_graph=True)
    d.start()
    run_action(d, state, sent[0])
    run_action(d, state, sent[1])
    sent[2].action.apply("at_start", state)
    d.feedback(2, fb.ENABLED)
    assert [i.action_id for i in sent] == [0, 1, 2, 3]
    d.feedback(2, fb.FAILED, reason="door stuck")
    assert [i.action_id for i in cancelled] == [3]
    assert "door stuck" in d.failure and d.outcome == FAILED


def test_a_timed_out_action_is_cancelled_with_its_dependents_only():
    d, sent, clock, state, cancelled = make_cancelling(with_graph=True, action_timeout_factor=1.5)
    d.start()
    sent[1].action.apply("at_start", state)
    d.feedback(1, fb.ENABLED)
    clock.t = 15.0
    d.tick()
    assert sorted(i.action_id for i in cancelled) == [0, 1]     # both timed out at 15 s
    assert d.outcome == FAILED and d.failure_kind == "timeout"


def test_an_action_nobody_accepted_times_out_with_the_diagnosis():
    d, sent, clock, state = make(action_timeout_factor=1.5,
                                 describe_unaccepted=lambda item: "refused by robotX/goto")
    d.start()
    clock.t = 15.0
    d.tick()
    assert "no interface accepted it; refused by robotX/goto" in d.failure


def test_a_lost_interface_fails_its_action_and_the_plan_ends_with_the_reason():
    d, sent, clock, state, cancelled = make_cancelling(with_graph=True)
    d.start()
    assert d.interface_lost(1, "node /robot2/goto is dead")
    assert d.records[1].status == "failed" and "dead" in d.failure
    assert d.failure_kind == "interface_lost" and d.outcome == RUNNING    # 0 still runs
    run_action(d, state, sent[0])
    assert d.outcome == FAILED


def test_abort_ends_the_plan_at_once_and_cancels_everything():
    d, sent, clock, state, cancelled = make_cancelling(with_graph=True)
    d.start()
    d.abort(FailureKind.KNOWLEDGE_BASE, "unreachable for 5 s")
    assert d.outcome == FAILED and [i.action_id for i in cancelled] == [0, 1]
    assert d.failure == "knowledge_base: unreachable for 5 s"


def test_feedback_with_plan_id_zero_counts_for_the_running_plan():
    d, sent, clock, state = make(plan_id=7)
    d.start()
    sent[0].action.apply("at_start", state)
    assert d.feedback(0, fb.ENABLED, plan_id=0)
    assert d.feedback(0, fb.ENABLED, plan_id=6) is False


def test_an_unknown_status_is_named_as_such(caplog):
    d, sent, clock, state = make()
    d.start()
    with caplog.at_level(logging.WARNING):
        assert d.feedback(0, 77) is False
    assert "unknown status 77" in caplog.text and "unknown action" not in caplog.text


def test_an_empty_plan_succeeds_at_once_with_the_goal_from_the_knowledge():
    domain, problem, _ = load_seed("sim1")
    d = PlanDispatcher([], "multirobot", StateKnowledge(problem.init.copy()), lambda i: None,
                       ManualClock(), goal=problem.goal)
    d.start()
    assert d.outcome == SUCCEEDED and d.goal_achieved is False


def test_a_finished_action_is_not_cancelled():
    d, sent, clock, state, cancelled = make_cancelling()
    d.start()
    run_action(d, state, sent[1])                # action 1 done before action 0 fails
    run_action(d, state, sent[0], fb.FAILED)
    assert 1 not in d.cancelled_ids and d.records[1].status == "done"


class FlakyKnowledge(StateKnowledge):
    """Knowledge that stops answering (a knowledge base that died) until `back` is set."""

    def __init__(self, state):
        super().__init__(state)
        self.down, self.calls = False, 0

    def state(self):
        self.calls += 1
        if self.down:
            raise KnowledgeUnavailable("rosplan_knowledge_base: connection refused")
        return super().state()


def test_knowledge_that_stops_answering_aborts_the_plan_after_the_timeout():
    domain, problem, steps = load_seed("sim1")
    knowledge = FlakyKnowledge(problem.init.copy())
    clock, cancelled = ManualClock(), []
    d = PlanDispatcher(make_items(domain, problem, steps, ground_action), "multirobot", knowledge,
                       lambda i: None, clock, goal=problem.goal, cancel_sink=cancelled.append,
                       knowledge_timeout=5.0)
    d.start()
    knowledge.down = True
    for t in (1.0, 3.0, 5.9):          # the first failed read is at 1.0
        clock.t = t
        d.tick()
        assert d.outcome == RUNNING and d.next_wakeup() <= t + 0.5    # retried, bounded
    clock.t = 6.0
    d.tick()
    assert d.outcome == FAILED and d.failure_kind == "knowledge_base"
    assert "unreadable for 5.0 s: rosplan_knowledge_base: connection refused" in d.failure
    assert [i.action_id for i in cancelled] == [0, 1]


def test_knowledge_back_in_time_keeps_the_plan_running():
    domain, problem, steps = load_seed("sim1")
    knowledge = FlakyKnowledge(problem.init.copy())
    clock = ManualClock()
    d = PlanDispatcher(make_items(domain, problem, steps, ground_action), "multirobot", knowledge,
                       lambda i: None, clock, goal=problem.goal, knowledge_timeout=5.0)
    d.start()
    knowledge.down = True
    clock.t = 4.0
    d.tick()
    knowledge.down = False
    clock.t = 6.0
    d.tick()
    clock.t = 9.5
    d.tick()
    assert d.outcome == RUNNING and d.knowledge_down_since is None
