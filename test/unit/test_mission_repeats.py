"""Replans learn (issue 26): a plan that repeats the ground action the previous plan failed on,
for a cause that still holds, is planned again with a change or not dispatched at all."""
from rosplan_multirobot.dispatch.mission_loop import MissionLoop
from rosplan_multirobot.dispatch.repeats import RepeatMemory, blocking_facts, failure_of

A = ("goto_waypoint", "robot15", "pick_5_12", "corr_w")
B = ("goto_waypoint", "robot15", "pick_5_12", "aisle_3")
PICK = ("pick", "robot3", "item1", "pick_5_12")
CAUSE = ("no path for robot15 to corr_w: the goal cell is held for good by parked robot robot9")
FAILED_ON_A = ("action_failed: action 4 (goto_waypoint robot15 pick_5_12 corr_w): action failed (%s)"
               % CAUSE)
STATE = frozenset({("robot_at", "robot15", "pick_5_12"), ("robot_at", "robot9", "corr_w"),
                   ("robot_at", "robot3", "pick_5_12"), ("connected", "pick_5_12", "corr_w"),
                   ("connected", "pick_5_12", "aisle_3"), ("item_at", "item1", "shelf")})


class Script:
    """Stages of a mission: the planner returns the scripted plans in turn (the last one again
    when they run out); every dispatched plan is recorded, and dispatch answers in turn."""

    def __init__(self, plans, dispatch_answers):
        self.plans, self.answers = list(plans), list(dispatch_answers)
        self.current = None
        self.dispatched, self.changes, self.restored = [], [], 0
        self.state = STATE

    def plan(self):
        self.current = self.plans.pop(0) if len(self.plans) > 1 else self.plans[0]
        return True, "plan found"

    def dispatch(self):
        self.dispatched.append(list(self.current))
        return self.answers.pop(0) if len(self.answers) > 1 else self.answers[0]

    def avoid(self, repeat, n):
        self.changes.append((repeat.failure.action, n))
        return "with seed %d" % (16 + n)

    def restore(self):
        self.restored += 1

    def loop(self, **kw):
        ok = lambda: (True, "")
        return MissionLoop(ok, self.plan, ok, self.dispatch, plan_actions=lambda: self.current,
                           state=lambda: self.state, avoid=self.avoid, restore=self.restore, **kw)


def test_a_plan_repeating_the_failed_action_is_planned_again_and_the_change_named():
    script = Script([[A, PICK], [A, PICK], [B, PICK]],
                    [(False, False, FAILED_ON_A), (True, True, "")])
    result = script.loop(max_replans=3).run()
    assert result.succeeded
    assert len(script.dispatched) == 2
    assert A not in script.dispatched[1] and B in script.dispatched[1]
    assert script.changes == [(A, 1)] and script.restored == 1
    change = result.attempts[1].changes[0]
    assert change == ("plan 2 repeated goto_waypoint robot15 pick_5_12 corr_w, which failed in "
                      "attempt 0 (action failed (%s)): planned again with seed 17" % CAUSE)
    assert result.changes == [change]
    assert change in result.attempts[1].detail
    assert not result.attempts[0].changes


def test_a_planner_that_only_repeats_it_ends_the_mission_naming_the_repeat():
    script = Script([[A, PICK]], [(False, False, FAILED_ON_A), (True, True, "")])
    reports = []
    result = script.loop(max_replans=5, max_avoid=2, max_repeats=0,
                         report=lambda a, final: reports.append((a.stage, final))).run()
    assert not result.succeeded
    assert script.dispatched == [[A, PICK]]           # A is never dispatched a second time
    assert [n for _, n in script.changes] == [1, 2] and script.restored == 1
    last = result.last
    assert last.stage == "planning" and not last.ok and reports[-1] == ("planning", True)
    assert "plan 4 repeated goto_waypoint robot15 pick_5_12 corr_w, which failed in attempt 0" in last.detail
    assert "no different plan after 2 changes, not dispatched again" in last.detail
    assert len(result.changes) == 2 and result.replans == 1


def test_no_change_available_ends_at_once_without_a_second_dispatch():
    script = Script([[A]], [(False, False, FAILED_ON_A)])
    script.avoid = lambda repeat, n: ""
    result = script.loop(max_replans=3, max_repeats=0).run()
    assert script.dispatched == [[A]] and script.restored == 0
    assert result.last.detail.endswith("no different plan, not dispatched again")


def test_with_no_different_plan_a_repeat_is_dispatched_again_max_repeats_times():
    """The robot in the way may move on: without a change, A goes out once more (the
    default), and the mission ends naming it when that fails too."""
    script = Script([[A]], [(False, False, FAILED_ON_A)])
    script.avoid = lambda repeat, n: ""
    result = script.loop(max_replans=5).run()
    assert script.dispatched == [[A], [A]]
    assert result.attempts[1].changes == [
        "plan 2 repeated goto_waypoint robot15 pick_5_12 corr_w, which failed in attempt 0 "
        "(action failed (%s)): no different plan, dispatched again (repeat 1 of at most 1)" % CAUSE]
    assert not result.succeeded and result.replans == 2
    assert result.last.detail.endswith("no different plan, not dispatched again")
    assert "which failed in attempt 1" in result.last.detail


def test_a_repeat_dispatched_again_may_succeed():
    script = Script([[A]], [(False, False, FAILED_ON_A), (True, True, "")])
    script.avoid = lambda repeat, n: ""
    result = script.loop(max_replans=5, max_repeats=2).run()
    assert result.succeeded and script.dispatched == [[A], [A]]


def run_with_states(second_state):
    """A fails in attempt 0; attempt 1 dispatches B, which times out; attempt 2 plans A again
    from `second_state`."""
    script = Script([[A], [B], [A]], [(False, False, FAILED_ON_A),
                                 (False, False, "timeout: action 9 (load robot3 item1)"),
                                 (True, True, "")])
    script.avoid = lambda repeat, n: ""
    loop = script.loop(max_replans=3, max_repeats=0)
    states = iter([STATE, second_state])
    loop.state = lambda: next(states)
    return script, loop.run()


def test_the_same_action_is_dispatched_again_once_its_cause_changed():
    moved = (STATE - {("robot_at", "robot9", "corr_w")}) | {("robot_at", "robot9", "dock")}
    script, result = run_with_states(moved)
    assert result.succeeded and script.dispatched == [[A], [B], [A]]   # robot9 left corr_w
    script, result = run_with_states(STATE)
    assert not result.succeeded and script.dispatched == [[A], [B]]    # robot9 is still there
    assert "repeated goto_waypoint robot15 pick_5_12 corr_w" in result.last.detail
    memory = RepeatMemory()
    memory.remember(failure_of(FAILED_ON_A), 0)
    memory.observe(STATE)
    assert memory.repeated([A], STATE) is not None and memory.repeated([B], STATE) is None
    # a fact naming none of A's arguments nor robot9 does not bring A back
    assert memory.repeated([A], STATE | {("item_at", "item2", "dock")}) is not None


def test_a_failure_naming_nothing_in_the_way_may_be_retried():
    # ACTION_FAILED alone, a simulated failure, a timeout: the cause names no object but the
    # action's own arguments, so the same action is dispatched again (it may be transient)
    for cause in ("ACTION_FAILED", "ACTION_FAILED (simulated failure (~fail_count))",
                  "no result within 310 s: robot15 did not reach corr_w"):
        detail = "action_failed: action 4 (goto_waypoint robot15 pick_5_12 corr_w): %s" % cause
        script = Script([[A]], [(False, False, detail), (True, True, "")])
        result = script.loop(max_replans=3).run()
        assert result.succeeded and script.dispatched == [[A], [A]] and not script.changes, cause
    memory = RepeatMemory()
    memory.remember(failure_of("timeout: action 1 (goto_waypoint robot15 pick_5_12 corr_w): "
                               "blocked by robot9"), 0)
    memory.observe(STATE)
    assert memory.repeated([A], STATE) is not None      # robot9 is named: something in the way


def test_other_failures_keep_the_former_replanning():
    for detail in ("precondition_false: action 2 (goto_waypoint robot15 pick_5_12 corr_w) not "
                   "dispatched: false condition(s): (free corr_w)",
                   "node_lost: required node /nav is dead", "action failed"):
        script = Script([[A]], [(False, False, detail), (True, True, "")])
        result = script.loop(max_replans=3).run()
        assert result.succeeded and script.dispatched == [[A], [A]] and not script.changes


def test_failure_of_reads_the_dispatchers_reason():
    f = failure_of(FAILED_ON_A + "; then cancelled")
    assert f.action == A and f.cause == "action failed (%s)" % CAUSE
    t = failure_of("timeout: action 7 (Load R1 Box): still running after 30.0 s")
    assert t.action == ("load", "r1", "box")
    assert failure_of("dead_end: no action can start") is None
    assert failure_of("action_failed: something without an action") is None


def test_blocking_facts_are_the_static_conditions_of_the_failed_action():
    conditions = [(True, "robot_at", ["?r", "?from"]), (True, "connected", ["?from", "?to"]),
                  (False, "occupied", ["?to"]), (True, "can_enter", ["?r", "?to"])]
    changed = {"robot_at", "occupied"}
    facts = STATE | {("can_enter", "robot15", "corr_w")}
    got = blocking_facts(["?r", "?from", "?to"], conditions, changed, A, facts)
    assert got == [("can_enter", "robot15", "corr_w"), ("connected", "pick_5_12", "corr_w")]
    assert blocking_facts(["?r", "?from", "?to"], conditions, changed | {"can_enter", "connected"},
                          A, facts) == []
    assert blocking_facts(["?r"], conditions, changed, A, facts) == []   # arity mismatch


def test_without_plan_actions_the_loop_behaves_as_before():
    dispatched = []

    def dispatch():
        dispatched.append(1)
        return (False, False, FAILED_ON_A) if len(dispatched) == 1 else (True, True, "")
    ok = lambda: (True, "")
    result = MissionLoop(ok, ok, ok, dispatch, max_replans=2).run()
    assert result.succeeded and len(dispatched) == 2 and result.changes == []


def test_the_problem_interface_leaves_excluded_facts_out_of_the_initial_state():
    import pytest

    from rosplan_multirobot.pddl import State
    from rosplan_multirobot.ros.nodes.problem_interface import without_facts
    state = State({("connected", "pick_5_12", "corr_w"), ("connected", "corr_w", "pick_5_12")},
                  {("charge", "robot15"): 3.0})
    kept = without_facts(state, ["Connected pick_5_12 corr_w"])
    assert kept.facts == {("connected", "corr_w", "pick_5_12")} and kept.fluents == state.fluents
    assert len(state.facts) == 2                        # the snapshot itself is not changed
    assert without_facts(state, []) is state
    with pytest.raises(ValueError, match="excluded_facts"):
        without_facts(state, "connected pick_5_12 corr_w")


def test_the_mission_node_excludes_the_repeated_actions_static_condition(monkeypatch):
    """The mission's ReplanChanges.avoid on the doors domain's goto_waypoint, with the knowledge base stubbed:
    the static condition (connected) grounded with the failed arguments is excluded, robot_at
    (changed by effects) never is; restore clears it."""
    from types import SimpleNamespace

    import rospy

    from rosplan_multirobot.dispatch.repeats import Remembered
    from rosplan_multirobot.pddl import State
    from rosplan_multirobot.ros.adapters.mission_replan import ReplanChanges
    from rosplan_multirobot.ros.convert.knowledge_msgs import OperatorEffects
    goto = OperatorEffects(["v", "from", "to"], [], [("robot_at", ["v", "from"])],
                           [("robot_at", ["v", "to"]), ("visited", ["to"])], [], False,
                           {"at_start": [(True, "robot_at", ["v", "from"])],
                            "over_all": [(True, "connected", ["from", "to"])], "at_end": []})

    class Knowledge:
        def operator(self, name):
            return goto if name == "goto_waypoint" else None

        def call(self, name, srv_type):
            assert name == "domain/operators"
            return SimpleNamespace(operators=[SimpleNamespace(name="goto_waypoint")])

        def state(self):
            return State(STATE)
    params = {}
    monkeypatch.setattr(rospy, "set_param", lambda k, v: params.__setitem__(k, v))
    monkeypatch.setattr(rospy, "logwarn", lambda *a: None)
    node = ReplanChanges(Knowledge(), "/rosplan_problem_interface")
    repeat = Remembered(failure_of(FAILED_ON_A), 0)
    assert node.avoid(repeat, 1) == "without (connected pick_5_12 corr_w) in the problem"
    assert params["/rosplan_problem_interface/excluded_facts"] == ["connected pick_5_12 corr_w"]
    assert node.avoid(repeat, 2) == ""                  # nothing else static to leave out
    node.restore()
    assert params["/rosplan_problem_interface/excluded_facts"] == []
