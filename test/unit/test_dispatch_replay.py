"""Replaying recorded dispatches and feedback on the PDDL semantics finds actions that started
with a false condition."""
from types import SimpleNamespace

from dispatch_helpers import load_seed

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.dispatch.replay import events_of, replay


def kv(key, value):
    return SimpleNamespace(key=key, value=value)


def dispatch(domain, step, action_id, plan_id=1):
    operator = domain.actions[step.name]
    return SimpleNamespace(plan_id=plan_id, action_id=action_id, name=step.name,
                           duration=step.duration,
                           parameters=[kv(p, a) for (p, _), a in zip(operator.parameters, step.args,
                                                                     strict=True)])


def fbk(action_id, status, plan_id=1):
    return SimpleNamespace(plan_id=plan_id, action_id=action_id, status=status)


def test_a_run_in_plan_order_has_no_violation_and_reaches_the_goal():
    domain, problem, steps = load_seed("sim1")
    events, t = [], 0.0
    for i, step in enumerate(steps):
        events += [(t, "dispatch", dispatch(domain, step, i)), (t, "feedback", fbk(i, fb.ENABLED)),
                   (t + 1, "feedback", fbk(i, fb.SUCCEEDED, plan_id=0))]   # upstream's plan_id 0
        t += 2
    result = replay(domain, problem, events)
    assert result.violations == [] and result.starts == len(steps) == result.successes
    assert problem.goal.holds(result.state)


def test_an_action_started_before_its_condition_holds_is_a_violation():
    domain, problem, steps = load_seed("sim1")
    # open_door (2) needs robot1 at wp3, which goto (0) only gives at its end
    events = [(0.0, "dispatch", dispatch(domain, steps[0], 0)), (0.0, "feedback", fbk(0, fb.ENABLED)),
              (0.1, "dispatch", dispatch(domain, steps[2], 2)), (0.1, "feedback", fbk(2, fb.ENABLED))]
    result = replay(domain, problem, events)
    assert [(v.action_id, v.false_conditions) for v in result.violations] == [
        (2, ("(robot_at robot1 wp3)",))]


def test_a_failed_action_puts_back_what_its_start_changed():
    domain, problem, steps = load_seed("sim1")
    events = [(0.0, "dispatch", dispatch(domain, steps[0], 0)), (0.0, "feedback", fbk(0, fb.ENABLED)),
              (1.0, "feedback", fbk(0, fb.FAILED))]
    assert replay(domain, problem, events).state == problem.init


def test_events_are_merged_in_time_with_a_dispatch_before_its_feedback():
    d, f = SimpleNamespace(name="d"), SimpleNamespace(name="f")
    assert [k for _, k, _ in events_of([(1.0, d)], [(1.0, f), (0.5, f)])] == [
        "feedback", "dispatch", "feedback"]
