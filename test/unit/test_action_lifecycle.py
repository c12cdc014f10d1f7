"""The action lifecycle core: what an interface takes, checks, applies and undoes."""
import pytest

from rosplan_multirobot.actions.feedback import Feedback
from rosplan_multirobot.actions.lifecycle import (
    ActionLifecycle,
    Applied,
    Change,
    Dispatch,
    GroundActionModel,
    OperatorModel,
    StateStore,
    StoreError,
    Verdict,
)
from rosplan_multirobot.pddl import State

GOTO = ["v", "from", "to"]


def goto_model(v="robot1", frm="wp1", to="wp2"):
    return OperatorModel(
        conditions={"at_start": {(True, ("robot_at", v, frm))},
                    "over_all": {(False, ("blocked", to))}, "at_end": set()},
        effects={"at_start": (set(), {("robot_at", v, frm)}),
                 "at_end": ({("robot_at", v, to), ("visited", to)}, set())})


def dispatch(plan_id=1, action_id=0, name="goto_waypoint", **params):
    params = params or {"v": "robot1", "from": "wp1", "to": "wp2"}
    return Dispatch(plan_id, action_id, name, tuple(params.items()), 10.0, 0.0)


def lifecycle(state=None, **options):
    state = state if state is not None else State({("robot_at", "robot1", "wp1")}, {})
    options.setdefault("robot_name", "robot1")
    options.setdefault("action_names", ["goto_waypoint"])
    return ActionLifecycle(StateStore(state), **options), state


def test_a_dispatch_for_this_robot_is_accepted_with_its_bindings():
    life, _ = lifecycle()
    d = life.on_dispatch(dispatch(), GOTO)
    assert d.verdict == Verdict.ACCEPTED and d.answer is None
    assert d.goal.bindings == {"v": "robot1", "from": "wp1", "to": "wp2"}
    assert life.running() == [d.goal]


def test_other_action_names_and_other_robots_are_not_addressed_here():
    life, _ = lifecycle()
    assert life.on_dispatch(dispatch(name="open_door"), GOTO).verdict == Verdict.OTHER_ACTION
    d = life.on_dispatch(dispatch(v="robot2", **{"from": "wp0", "to": "wp5"}), GOTO)
    assert d.verdict == Verdict.OTHER_ROBOT and not d.addressed_here
    assert "robot2" in d.reason and d.answer is None
    assert life.running() == []


def test_an_incomplete_dispatch_addressed_here_is_answered_action_failed_with_the_reason():
    life, _ = lifecycle()
    d = life.on_dispatch(dispatch(v="robot1", **{"from": "wp1"}), GOTO)
    assert d.verdict == Verdict.INCOMPLETE and d.answer == Feedback.FAILED
    assert "to" in d.reason
    assert life.running() == []


def test_a_duplicate_is_refused_while_the_first_runs():
    life, _ = lifecycle()
    first = life.on_dispatch(dispatch(), GOTO)
    assert life.on_dispatch(dispatch(), GOTO).verdict == Verdict.DUPLICATE
    assert life.running() == [first.goal]


def test_a_newer_plan_supersedes_only_actions_this_interface_serves():
    life, _ = lifecycle()
    old = life.on_dispatch(dispatch(plan_id=1), GOTO).goal
    # plan 2 for an action name this node does not serve, and for another robot: no effect
    life.on_dispatch(dispatch(plan_id=2, name="undock", v="robot1"), ["v"])
    life.on_dispatch(dispatch(plan_id=2, v="robot2", **{"from": "wp0", "to": "wp5"}), GOTO)
    assert not old.cancelled.is_set()
    d = life.on_dispatch(dispatch(plan_id=2, action_id=3), GOTO)
    assert d.superseded == [old] and old.cancelled.is_set()


def test_plan_id_zero_supersedes_nothing():
    life, _ = lifecycle()
    old = life.on_dispatch(dispatch(plan_id=0, action_id=1), GOTO).goal
    life.on_dispatch(dispatch(plan_id=0, action_id=2), GOTO)
    assert not old.cancelled.is_set()


def test_cancel_action_marks_the_goal_of_that_action_id():
    life, _ = lifecycle()
    g = life.on_dispatch(dispatch(plan_id=4, action_id=7), GOTO).goal
    assert life.on_cancel(4, 6) == [] and life.on_cancel(3, 7) == []
    assert life.on_cancel(0, 7) == [g] and g.cancelled.is_set()


def test_start_checks_conditions_then_applies_the_at_start_effects():
    life, state = lifecycle()
    g = life.on_dispatch(dispatch(), GOTO).goal
    assert life.start(g, goto_model()).status == Feedback.ENABLED
    assert ("robot_at", "robot1", "wp1") not in state.facts
    assert life.finish(g, goto_model(), True).status == Feedback.SUCCEEDED
    assert {("robot_at", "robot1", "wp2"), ("visited", "wp2")} <= state.facts
    assert life.running() == []


def test_a_false_start_condition_is_precondition_false_and_changes_nothing():
    state = State({("robot_at", "robot1", "wp1"), ("blocked", "wp2")}, {})
    life, _ = lifecycle(state)
    before = set(state.facts)
    g = life.on_dispatch(dispatch(), GOTO).goal
    out = life.start(g, goto_model())
    assert out.status == Feedback.PRECONDITION_FALSE and "(not (blocked wp2))" in out.reason
    assert state.facts == before and life.running() == []


def test_a_failure_undoes_exactly_what_the_start_changed():
    # the start adds (busy robot1) and (lamp on); (lamp on) was already true: the rollback keeps
    # it; it deletes (robot_at robot1 wp1) and (charging robot1); charging was false: never re-added
    model = OperatorModel({"at_start": set(), "over_all": set(), "at_end": set()},
                          {"at_start": ({("busy", "robot1"), ("lamp", "on")},
                                        {("robot_at", "robot1", "wp1"), ("charging", "robot1")}),
                           "at_end": (set(), set())})
    state = State({("robot_at", "robot1", "wp1"), ("lamp", "on")}, {})
    life, _ = lifecycle(state)
    g = life.on_dispatch(dispatch(), GOTO).goal
    life.start(g, model)
    assert state.facts == {("busy", "robot1"), ("lamp", "on")}
    out = life.finish(g, model, False, "stuck")
    assert out.status == Feedback.FAILED and out.reason == "stuck"
    assert state.facts == {("robot_at", "robot1", "wp1"), ("lamp", "on")}


def test_a_false_end_condition_fails_the_action_and_rolls_back():
    model = goto_model()
    model.conditions["at_end"] = {(True, ("door_open", "d1"))}
    life, state = lifecycle()
    g = life.on_dispatch(dispatch(), GOTO).goal
    life.start(g, model)
    out = life.finish(g, model, True)
    assert out.status == Feedback.FAILED and "(door_open d1)" in out.reason
    assert state.facts == {("robot_at", "robot1", "wp1")}


def test_a_cancelled_goal_that_reports_success_fails():
    life, state = lifecycle()
    g = life.on_dispatch(dispatch(), GOTO).goal
    life.start(g, goto_model())
    life.on_cancel(1, 0)
    out = life.finish(g, goto_model(), True)
    assert out.status == Feedback.FAILED and out.reason == "cancelled"
    assert state.facts == {("robot_at", "robot1", "wp1")}


def test_without_the_effects_the_interface_checks_and_reports_only():
    life, state = lifecycle(owns_effects=False)
    g = life.on_dispatch(dispatch(), GOTO).goal
    assert life.start(g, goto_model()).status == Feedback.ENABLED
    assert life.finish(g, goto_model(), True).status == Feedback.SUCCEEDED
    assert state.facts == {("robot_at", "robot1", "wp1")}


def test_no_rollback_when_the_subclass_restores_the_state_itself():
    life, state = lifecycle(rollback_on_failure=False)
    g = life.on_dispatch(dispatch(), GOTO).goal
    life.start(g, goto_model())
    life.finish(g, goto_model(), False, "drive failed")
    assert ("robot_at", "robot1", "wp1") not in state.facts


class BrokenStore(StateStore):
    def write(self, applied, fluents):
        raise StoreError("knowledge base unreachable")


def test_a_store_that_refuses_the_start_effects_fails_the_action():
    life = ActionLifecycle(BrokenStore(State({("robot_at", "robot1", "wp1")}, {})),
                           robot_name="robot1")
    g = life.on_dispatch(dispatch(), GOTO).goal
    out = life.start(g, goto_model())
    assert out.status == Feedback.FAILED and "unreachable" in out.reason
    assert life.running() == []


def test_apply_records_fluents_and_revert_restores_them():
    state = State(set(), {("energy", "r1"): 10.0})
    store = StateStore(state)
    applied = store.apply(Change(fluents={("energy", "r1"): 4.0}))
    assert applied == Applied(fluents_before={("energy", "r1"): 10.0})
    store.revert(applied)
    assert state.fluents[("energy", "r1")] == 10.0


def test_an_add_and_delete_of_one_atom_at_one_instant_leaves_it_true():
    state = State({("a",)}, {})
    applied = StateStore(state).apply(Change(adds=frozenset({("a",)}), deletes=frozenset({("a",)})))
    assert state.facts == {("a",)} and not applied


@pytest.fixture()
def rover():
    from dispatch_helpers import load_seed
    return load_seed("rover")


def test_a_ground_action_model_checks_and_applies_numeric_parts(rover):
    domain, problem, steps = rover
    from rosplan_multirobot.pddl import ground_action
    step = steps[0]
    action = ground_action(domain, problem, step.name, step.args)
    state = problem.init.copy()
    life = ActionLifecycle(StateStore(state))
    g = life.on_dispatch(Dispatch(1, 0, step.name, tuple((str(i), a) for i, a in enumerate(step.args)), step.duration), None).goal
    model = GroundActionModel(action, step.duration)
    assert life.start(g, model).status == Feedback.ENABLED
    life.finish(g, model, False, "failed")
    assert state == problem.init
