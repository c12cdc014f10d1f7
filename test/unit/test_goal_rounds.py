"""Planning rounds of goal orders (issue 30): spliced into a running plan from its projection,
dispatched alone when none runs, an order with no plan fails alone, a refused splice is planned
again from the state then."""
import pytest

from rosplan_multirobot.dispatch.goal_rounds import GoalRounds, Projection, RoundStages, Splice
from rosplan_multirobot.dispatch.goal_stream import GoalState, GoalStream


class FakeFleet:
    """The mission's services: a planner that fails on any goal set holding an unplannable fact."""

    def __init__(self, running=False, unplannable=(), splice_refusals=0, robots=(), idle_fail=False):
        self.running, self.unplannable = running, set(unplannable)
        self.robots, self.idle_fail, self.excluded = list(robots), idle_fail, []
        self.splice_refusals = splice_refusals
        self.goals, self.assumed, self.calls = [], None, []

    def stages(self):
        return RoundStages(
            project=lambda: Projection(self.running, 7, ["robot_at r1 b1"], ["robot_at r1 s1"], ["r1"])
            if self.running else Projection(False),
            set_goals=self.set_goals, assume=self.assume,
            generate=lambda: self.stage("problem"), plan=self.plan, parse=lambda: self.stage("parse"),
            splice=self.splice, dispatch=self.dispatch, robots=lambda: self.robots,
            exclude=self.excluded.append)

    def set_goals(self, facts):
        self.goals = list(facts)
        return True, ""

    def assume(self, added, deleted):
        self.assumed = (list(added), list(deleted))

    def stage(self, name):
        self.calls.append(name)
        return True, ""

    def plan(self):
        self.calls.append("plan %s" % " ".join(self.goals))
        if self.idle_fail and self.excluded and self.excluded[-1]:
            return False, "the idle robots cannot reach it"
        bad = self.unplannable & set(self.goals)
        return (False, "no plan for %s" % sorted(bad)[0]) if bad else (True, "")

    def splice(self):
        self.calls.append("splice")
        if self.splice_refusals:
            self.splice_refusals -= 1
            self.running = False          # the plan ended meanwhile
            return Splice(False, 0, "plan 7 has ended (succeeded)")
        return Splice(True, 7, "2 actions")

    def dispatch(self):
        self.calls.append("dispatch")
        return True, 9, ""


def stream():
    return GoalStream(clock=lambda: 0.0, check=lambda f: f)


def test_no_plan_running_dispatches_the_queued_orders_together():
    s, fleet = stream(), FakeFleet()
    a, b = s.add(["(robot_at r1 s1)"]), s.add(["(robot_at r2 s2)", "(visited s2)"], priority=5)
    result = GoalRounds(s, fleet.stages()).run()
    assert fleet.goals == ["(robot_at r2 s2)", "(visited s2)", "(robot_at r1 s1)"]   # priority first
    assert fleet.assumed == ([], []) and fleet.calls[-1] == "dispatch"
    assert result.planned == [b.id, a.id] and result.plan_id == 9 and not result.spliced
    assert {s.get(a.id).state, s.get(b.id).state} == {GoalState.RUNNING}


def test_a_running_plan_gets_the_new_one_spliced_in_from_its_projection():
    s, fleet = stream(), FakeFleet(running=True)
    a = s.add(["(robot_at r1 s2)"])
    result = GoalRounds(s, fleet.stages()).run()
    assert fleet.assumed == (["robot_at r1 b1"], ["robot_at r1 s1"])
    assert fleet.calls[-1] == "splice" and "dispatch" not in fleet.calls
    assert result.spliced and s.get(a.id).plan == 7 and s.get(a.id).state is GoalState.RUNNING


def test_the_idle_robots_plan_first_the_busy_ones_only_when_they_have_no_plan():
    s, fleet = stream(), FakeFleet(running=True, robots=["r1", "r2", "r3"])
    s.add(["(robot_at r2 s2)"])
    GoalRounds(s, fleet.stages()).run()
    assert fleet.excluded == [["r1"]]                 # r1 busy with the running plan: left out
    s2, fleet2 = stream(), FakeFleet(running=True, robots=["r1", "r2"], idle_fail=True)
    a = s2.add(["(robot_at r1 s2)"])
    GoalRounds(s2, fleet2.stages()).run()
    assert fleet2.excluded == [["r1"], []] and s2.get(a.id).state is GoalState.RUNNING
    # nobody busy, or nobody idle: one try with everybody
    s3, fleet3 = stream(), FakeFleet(running=True, robots=["r1"])
    s3.add(["(robot_at r1 s2)"])
    GoalRounds(s3, fleet3.stages()).run()
    assert fleet3.excluded == [[]]


def test_an_order_with_no_plan_fails_alone_and_the_others_go_on():
    s, fleet = stream(), FakeFleet(unplannable=["(robot_at r1 nowhere)"])
    bad = s.add(["(robot_at r1 nowhere)"], priority=9)
    good = s.add(["(robot_at r2 s2)"])
    result = GoalRounds(s, fleet.stages()).run()
    assert s.get(bad.id).state is GoalState.FAILED
    assert "no plan for it: planning failed: no plan for (robot_at r1 nowhere)" in s.get(bad.id).reason
    assert s.get(good.id).state is GoalState.RUNNING and result.planned == [good.id]
    assert result.failed == [bad.id]


def test_orders_that_conflict_are_planned_one_by_one():
    """Two orders with no plan together: the first goes alone, the other waits (queued)."""
    s = stream()
    first, second = s.add(["(robot_at r1 s1)"]), s.add(["(robot_at r1 s2)"])

    class Conflicting(FakeFleet):
        def plan(self):
            self.calls.append("plan")
            return (len(self.goals) == 1, "" if len(self.goals) == 1 else "contradictory goals")

    fleet = Conflicting()
    result = GoalRounds(s, fleet.stages()).run()
    assert result.planned == [first.id] and "1 other order waits" in result.detail
    assert s.get(second.id).state is GoalState.QUEUED and result.failed == []


def test_a_refused_splice_is_planned_again_and_dispatched():
    s, fleet = stream(), FakeFleet(running=True, splice_refusals=1)
    a = s.add(["(robot_at r1 s2)"])
    result = GoalRounds(s, fleet.stages()).run()
    assert fleet.calls.count("splice") == 1 and fleet.calls[-1] == "dispatch"
    assert fleet.assumed == ([], [])       # the second plan is from the state then, not projected
    assert result.plan_id == 9 and s.get(a.id).state is GoalState.RUNNING


def test_nothing_queued_plans_nothing():
    s, fleet = stream(), FakeFleet()
    assert GoalRounds(s, fleet.stages()).run().planned == [] and fleet.calls == []


def test_a_dispatch_that_cannot_start_leaves_the_orders_queued_with_the_reason():
    s = stream()

    class Dead(FakeFleet):
        def dispatch(self):
            return False, 0, "the dispatcher did not start plan 3 within 10 s"

    a, b = s.add(["(robot_at r1 s1)"]), s.add(["(robot_at r2 s2)"])
    result = GoalRounds(s, Dead().stages()).run()
    assert [s.get(a.id).state, s.get(b.id).state] == [GoalState.QUEUED] * 2
    assert s.get(a.id).reason == "waiting: the dispatch did not start: the dispatcher did not start plan 3 within 10 s"
    assert result.planned == [] and result.failed == []


def test_a_pipeline_that_is_not_up_plans_nothing_and_fails_nothing():
    s, fleet = stream(), FakeFleet()
    stages = fleet.stages()
    stages.ready = lambda: "/rosplan_planner_interface/planning_server_params is not up"
    a = s.add(["(robot_at r1 s1)"])
    result = GoalRounds(s, stages).run()
    assert fleet.calls == [] and s.get(a.id).state is GoalState.QUEUED
    assert s.get(a.id).reason == "waiting: /rosplan_planner_interface/planning_server_params is not up"
    assert result.detail.startswith("no round")


@pytest.mark.parametrize("text", ["(robot_at robot1)", "(not (robot_at robot1 wp1))", "(flying robot1)"])
def test_fact_checker_names_what_is_wrong(text):
    import os

    from rosplan_multirobot.dispatch.goal_rounds import fact_checker
    from rosplan_multirobot.pddl import load_domain
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    check = fact_checker(load_domain(os.path.join(root, "domains", "doors", "domain.pddl")),
                         {"robot1": "robot", "wp1": "waypoint"})
    assert check("(ROBOT_AT robot1 wp1)") == "(robot_at robot1 wp1)"
    with pytest.raises(ValueError, match="arguments|expected one atom|unknown predicate"):
        check(text)


def test_problem_interface_assumes_the_projected_facts():
    from rosplan_multirobot.pddl import State
    from rosplan_multirobot.ros.nodes.problem_interface import with_facts
    state = State({("robot_at", "Robot1", "b1")}, {("charge", "Robot1"): 3.0})
    objects, predicates = {"Robot1": "robot", "b1": "waypoint", "s1": "waypoint"}, {"robot_at", "visited"}
    assumed = with_facts(state, ["VISITED s1", "robot_at robot1 s1"], objects, predicates)
    assert assumed.facts == {("robot_at", "Robot1", "b1"), ("visited", "s1"), ("robot_at", "Robot1", "s1")}
    assert len(state.facts) == 1 and with_facts(state, [], objects, predicates) is state
    with pytest.raises(ValueError, match="unknown object nowhere"):
        with_facts(state, ["robot_at robot1 nowhere"], objects, predicates)
    with pytest.raises(ValueError, match="not a fact of a known predicate"):
        with_facts(state, ["flying robot1"], objects, predicates)
    with pytest.raises(ValueError, match="must be a list"):
        with_facts(state, "visited s1", objects, predicates)
    # a fact of a robot left out of the problem (busy with the running plan) goes with it
    kept = with_facts(state, ["robot_at robot2 s1", "visited s1"], objects, predicates, excluded=["robot2"])
    assert ("visited", "s1") in kept.facts and not any("robot2" in f for f in kept.facts)
