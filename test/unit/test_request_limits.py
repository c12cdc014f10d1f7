"""What a request may name and how big a plan may be: paths under the configured roots, the
objects a problem leaves out, bounded plan texts."""
import os

import pytest

from rosplan_multirobot.pddl import State, load_domain, load_problem
from rosplan_multirobot.planning import PlanReadError, read_plan_steps
from rosplan_multirobot.planning.trust import plan_roots, request_refusal, split_roots, under
from rosplan_multirobot.ros.nodes.problem_interface import without_objects

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_a_path_is_under_a_root_only_inside_it(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    assert under(str(data / "plan.pddl"), [str(data)])
    assert under(str(data), [str(data)])
    assert not under(str(tmp_path / "data2" / "x"), [str(data)])     # a sibling with the prefix
    assert not under(str(data / ".." / "elsewhere"), [str(data)])
    assert not under("/etc/passwd", [str(data), ""])
    os.symlink("/etc", data / "etc")
    assert not under(str(data / "etc" / "passwd"), [str(data)])      # links are followed


def test_excluded_objects_leave_with_every_fact_that_names_them():
    objects = {"rover1": "rover", "rover2": "rover", "wp1": "waypoint"}
    state = State({("at", "rover1", "wp1"), ("at", "rover2", "wp1"), ("visible", "wp1")},
                  {("energy", "rover2"): 5.0, ("energy", "rover1"): 7.0})
    goals = [(True, ("visible", "wp1"))]
    kept, kept_state, _ = without_objects(objects, state, goals, ["rover2", "nobody"])
    assert kept == {"rover1": "rover", "wp1": "waypoint"}
    assert kept_state.facts == {("at", "rover1", "wp1"), ("visible", "wp1")}
    assert kept_state.fluents == {("energy", "rover1"): 7.0}


def test_a_goal_that_needs_an_excluded_object_is_refused_with_the_reason():
    with pytest.raises(ValueError, match="the goal needs rover2"):
        without_objects({"rover2": "rover"}, State(), [(True, ("at", "rover2", "wp1"))], ["rover2"])


@pytest.fixture(scope="module")
def sim1():
    domain = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))
    return domain, load_problem(os.path.join(ROOT, "domains", "doors", "sim1.pddl"), domain)


def test_a_plan_text_over_the_byte_limit_is_refused_before_it_is_read(sim1):
    domain, problem = sim1
    text = "0.000: (goto_waypoint robot1 wp1 wp3) [10.000]\n" * 100
    with pytest.raises(PlanReadError, match="more than the limit of 1000"):
        read_plan_steps(domain, problem, text, max_bytes=1000)


def test_a_plan_over_the_action_limit_is_refused(sim1):
    domain, problem = sim1
    text = "".join("%d.000: (goto_waypoint robot1 wp1 wp3) [10.000]\n" % i for i in range(50))
    with pytest.raises(PlanReadError, match="the plan has 50 actions, more than the limit of 20"):
        read_plan_steps(domain, problem, text, max_actions=20)


def test_an_untrusted_request_may_name_only_configured_planners(tmp_path):
    roots = {"data_path": [str(tmp_path)], "problem_path": [str(tmp_path)]}
    assert request_refusal("", {}, ["lpg"], roots) == ""
    assert request_refusal("lpg_first", {}, ["lpg"], roots) == ""
    assert request_refusal("my planner DOMAIN PROBLEM", {}, ["my planner DOMAIN PROBLEM"], roots) == ""
    why = request_refusal("/bin/sh -c 'id > /tmp/x' DOMAIN PROBLEM", {}, ["lpg"], roots)
    assert "is not a configured planner" in why and "~trust_requests" in why


def test_an_untrusted_request_may_write_only_under_the_data_directory(tmp_path):
    roots = {"data_path": [str(tmp_path)], "problem_path": [str(tmp_path)]}
    assert request_refusal("", {"data_path": str(tmp_path / "run1")}, [], roots) == ""
    why = request_refusal("", {"data_path": "/etc/cron.d"}, [], roots)
    assert why.startswith("data_path '/etc/cron.d' is outside")
    assert "problem_path" in request_refusal("", {"problem_path": "/root/p.pddl"}, [], roots)


def test_plan_roots_are_the_listed_ones_the_data_path_and_the_problem_directory(tmp_path):
    assert split_roots("/a:/b") == ["/a", "/b"] and split_roots(["/a", ""]) == ["/a"]
    assert split_roots(None) == [] and split_roots("") == []
    problem = str(tmp_path / "problems" / "p.pddl")
    roots = plan_roots("/srv/plans", str(tmp_path / "data"), problem)
    assert roots == ["/srv/plans", str(tmp_path / "data"), str(tmp_path / "problems")]
    assert plan_roots([], "", "") == []
    assert request_refusal("", {"plan_path": str(tmp_path / "data" / "plan.pddl")}, [],
                           {"plan_path": roots}) == ""
    why = request_refusal("", {"plan_path": "/etc/shadow"}, [], {"plan_path": roots})
    assert why.startswith("plan_path '/etc/shadow' is outside")
