"""A new plan spliced into the running one (issue 30): idle robots start at once, busy ones
finish their running actions first, the projection is the state the running plan leaves, and a
splice the dispatcher cannot take changes nothing."""
import os

import pytest

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.dispatch import SUCCEEDED, ManualClock, PlanDispatcher, StateKnowledge, make_items
from rosplan_multirobot.dispatch.plan import ActionStatus
from rosplan_multirobot.dispatch.splice import fact_texts, state_delta
from rosplan_multirobot.pddl import PlanStep, ground_action, load_domain, parse_problem
from rosplan_multirobot.planning.graph import build_plan_graph, end_node_id, start_node_id

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOMAIN = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))
PROBLEM_TEXT = """(define (problem splice) (:domain turtlebot_doors)
  (:objects r1 r2 - robot b1 b2 s1 s2 - waypoint)
  (:init (robot_at r1 b1) (robot_at r2 b2)
         (connected b1 s1) (connected s1 b1) (connected b2 s2) (connected s2 b2))
  (:goal (and (visited s1) (robot_at r1 b1))))"""
PROBLEM = parse_problem(PROBLEM_TEXT, DOMAIN)
# the goal of both plans once the new one is spliced in
BOTH = parse_problem(PROBLEM_TEXT.replace("(visited s1) (robot_at r1 b1)", "(visited s2) (robot_at r1 s1)"),
                     DOMAIN).goal
RUNNING = [PlanStep(0.0, "goto_waypoint", ("r1", "b1", "s1"), 10.0),
           PlanStep(10.001, "goto_waypoint", ("r1", "s1", "b1"), 10.0)]
# planned from the projection: r1 is back at b1 then; r2 was idle all along
NEW = [PlanStep(0.0, "goto_waypoint", ("r2", "b2", "s2"), 10.0),
       PlanStep(0.0, "goto_waypoint", ("r1", "b1", "s1"), 10.0)]


def running(mode="multirobot"):
    state = PROBLEM.init.copy()
    sent, clock = [], ManualClock()
    d = PlanDispatcher(make_items(DOMAIN, PROBLEM, RUNNING, ground_action), mode, StateKnowledge(state),
                       sent.append, clock, goal=PROBLEM.goal, graph=build_plan_graph(DOMAIN, PROBLEM, RUNNING))
    d.start()
    return d, sent, clock, state


def new_plan(state):
    items = make_items(DOMAIN, PROBLEM, NEW, ground_action)
    return items, build_plan_graph(DOMAIN, PROBLEM, NEW)


def run(d, state, item, clock):
    item.action.apply("at_start", state, item.step.duration)
    assert d.feedback(item.action_id, fb.ENABLED)
    clock.t += item.step.duration
    item.action.apply("at_end", state, item.step.duration)
    assert d.feedback(item.action_id, fb.SUCCEEDED)


def test_projection_is_the_state_the_running_plan_leaves():
    d, sent, clock, state = running()
    assert [i.action_id for i in sent] == [0]
    now, after, busy = d.projection()
    added, deleted = state_delta(now, after)
    assert busy == ["r1"]
    # r1 ends back at b1 having visited s1: robot_at r1 b1 is deleted then added again
    assert ("visited", "s1") in added and ("robot_at", "r1", "b1") in after.facts
    assert ("robot_at", "r1", "s1") not in after.facts
    assert fact_texts([("visited", "s1")]) == ["visited s1"]
    assert deleted == [] and state == now      # the projection changed no state


def test_a_dispatched_action_not_yet_accepted_is_projected_from_its_start():
    """Dispatched, no ACTION_ENABLED yet: its at-start effects are not in the knowledge base, so
    the projection applies them: r1 is at s1 then, not at b1 and s1 both."""
    state = PROBLEM.init.copy()
    one = RUNNING[:1]
    d = PlanDispatcher(make_items(DOMAIN, PROBLEM, one, ground_action), "multirobot", StateKnowledge(state),
                       [].append, ManualClock(), goal=PROBLEM.goal, graph=build_plan_graph(DOMAIN, PROBLEM, one))
    d.start()
    assert d.records[0].status is ActionStatus.DISPATCHED and d.records[0].enable_time is None
    _, after, _ = d.projection()
    assert sorted(f for f in after.facts if f[:2] == ("robot_at", "r1")) == [("robot_at", "r1", "s1")]
    d.items[0].action.apply("at_start", state, 10.0)       # the interface starts it
    assert d.feedback(0, fb.ENABLED)
    _, after, _ = d.projection()
    assert sorted(f for f in after.facts if f[:2] == ("robot_at", "r1")) == [("robot_at", "r1", "s1")]


def test_idle_robot_starts_at_once_busy_one_after_its_own_actions():
    d, sent, clock, state = running()
    clock.t += 3.0
    items, graph = new_plan(state)
    added = d.extend(items, graph, goal=BOTH)
    assert [i.action_id for i in added] == [2, 3]
    assert added[0].step.start == pytest.approx(3.0)           # planned times moved to now
    assert [i.action_id for i in sent] == [0, 2]               # r2 went at once, r1's new one waits
    # the graph orders r1's new action after r1's running ones, and only that one
    edges = {(e.source, e.sink) for e in d.graph.edges}
    assert (end_node_id(1), start_node_id(3)) in edges and (end_node_id(0), start_node_id(3)) in edges
    assert not any(sink == start_node_id(2) and source != 0 for source, sink in edges)
    assert 3 in d.dependents(0)                                 # a failure of r1's run reaches it
    run(d, state, d.items[0], clock)
    assert [i.action_id for i in sent] == [0, 2, 1]
    run(d, state, d.items[1], clock)
    assert [i.action_id for i in sent] == [0, 2, 1, 3]
    run(d, state, d.items[2], clock)
    run(d, state, d.items[3], clock)
    assert d.outcome == SUCCEEDED and d.goal_achieved
    assert all(r.status is ActionStatus.DONE for r in d.records)


def test_feedback_of_a_spliced_action_is_this_plans():
    d, sent, clock, state = running()
    d.extend(*new_plan(state))
    assert d.feedback(2, fb.ENABLED, plan_id=0)
    assert d.records[2].status is ActionStatus.EXECUTING


def test_refused_splices_change_nothing():
    d, sent, clock, state = running("concurrent_timed")
    with pytest.raises(ValueError, match="concurrent_timed runs actions at planned times"):
        d.extend(*new_plan(state))
    assert len(d.items) == 2 and len(d.records) == 2

    d, sent, clock, state = running()
    d.extend(*new_plan(state))             # r2's action runs on while r1's fails
    d.feedback(0, fb.FAILED)
    with pytest.raises(ValueError, match="is failing"):
        d.extend(*new_plan(state))
    assert len(d.items) == 4

    d, sent, clock, state = running()
    run(d, state, d.items[0], clock)
    run(d, state, d.items[1], clock)
    with pytest.raises(ValueError, match="has ended"):
        d.extend(*new_plan(state))

    d, sent, clock, state = running()
    items, graph = new_plan(state)
    with pytest.raises(ValueError, match="number its actions"):
        d.extend(items[1:], None)
    assert len(d.items) == 2 and [i.action_id for i in sent] == [0]
