"""The makespan lower bound of a problem, and the default portfolio stopping members once a
plan at that bound settles its choice."""
import importlib.util
import sys
import textwrap
import time
from pathlib import Path
from typing import Tuple

import pytest

from rosplan_multirobot.pddl import (
    Domain,
    Problem,
    load_domain,
    load_problem,
    parse_domain,
    parse_problem,
)
from rosplan_multirobot.planning import plan_problem
from rosplan_multirobot.planning.bounds import NO_BOUND, MakespanBound, makespan_lower_bound
from rosplan_multirobot.planning.portfolio import (
    PORTFOLIOS,
    Candidate,
    Portfolio,
    best_candidate,
    settled,
)
from rosplan_multirobot.planning.runner import STOPPED

ROOT = Path(__file__).resolve().parents[2]
DOORS = str(ROOT / "domains" / "doors" / "domain.pddl")

# two robots, three stations to visit: one robot drives twice, so no plan is shorter than 20 s
THREE_STATIONS = """
(define (problem three_stations) (:domain turtlebot_doors)
  (:objects dock1 dock2 s1 s2 s3 - waypoint robot1 robot2 - robot)
  (:init (robot_at robot1 dock1) (robot_at robot2 dock2)
         (connected dock1 s1) (connected s1 s2) (connected dock2 s3))
  (:goal (and (visited s1) (visited s2) (visited s3))))
"""
AT_BOUND = ("0.000: (goto_waypoint robot1 dock1 s1)  [10.000]\n"
            "10.001: (goto_waypoint robot1 s1 s2)  [10.000]\n"
            "0.000: (goto_waypoint robot2 dock2 s3)  [10.000]\n")        # makespan 20.001


def later(plan: str, delay: float) -> str:
    """The same plan with every action started ``delay`` s later."""
    return "".join("%.4f:%s\n" % (float(line.split(":", 1)[0]) + delay, line.split(":", 1)[1])
                   for line in plan.splitlines())


@pytest.fixture()
def three_stations(tmp_path: Path) -> Tuple[Domain, Problem, str]:
    path = tmp_path / "three_stations.pddl"
    path.write_text(THREE_STATIONS)
    domain = load_domain(DOORS)
    return domain, load_problem(str(path), domain), str(path)


def member(tmp_path: Path, name: str, plan: str, sleep: float = 0.0) -> str:
    """A fake planner that sleeps ``sleep`` s, then prints ``plan``."""
    (tmp_path / (name + ".plan")).write_text(plan)
    script = tmp_path / (name + ".py")
    script.write_text(textwrap.dedent("""
        import time
        time.sleep(%r)
        print(open(%r).read())
        """ % (sleep, str(tmp_path / (name + ".plan")))))
    return "%s %s DOMAIN PROBLEM" % (sys.executable, script)


def warehouse(robots: int) -> Tuple[Domain, Problem]:
    spec = importlib.util.spec_from_file_location(
        "warehouse_generate", ROOT / "domains" / "warehouse" / "generate.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    domain = load_domain(DOORS)
    return domain, parse_problem(module.warehouse_problem(robots), domain)


def test_robots_driving_one_leg_at_a_time_bound_the_makespan(three_stations) -> None:
    domain, problem, _path = three_stations
    assert makespan_lower_bound(domain, problem) == MakespanBound(20.0, 2)


@pytest.mark.parametrize("robots", [8, 16, 32])
def test_the_generated_warehouses_need_two_legs_per_robot(robots: int) -> None:
    domain, problem = warehouse(robots)
    assert makespan_lower_bound(domain, problem) == MakespanBound(20.0, 2)


def test_a_plan_reaches_the_bound_up_to_one_separation_per_leg() -> None:
    bound = MakespanBound(20.0, 2)
    assert bound.reached(20.0) and bound.reached(20.001) and bound.reached(20.002)
    assert not bound.reached(20.003) and not NO_BOUND.reached(0.0)


def test_no_bound_when_another_action_adds_the_token(three_stations) -> None:
    domain, problem, _path = three_stations
    text = Path(DOORS).read_text().rstrip().rstrip(")") + """
  (:durative-action teleport
    :parameters (?v - robot ?to - waypoint)
    :duration (= ?duration 1)
    :condition (and)
    :effect (and (at end (robot_at ?v ?to)) (at end (visited ?to)))))
"""
    teleporting = parse_domain(text)
    assert makespan_lower_bound(teleporting, parse_problem(THREE_STATIONS, teleporting)) == NO_BOUND


def test_no_bound_when_a_robot_starts_in_two_places(three_stations) -> None:
    domain, _problem, _path = three_stations
    twice = parse_problem(THREE_STATIONS.replace("(robot_at robot2 dock2)",
                                                 "(robot_at robot1 dock2)"), domain)
    assert makespan_lower_bound(domain, twice) == NO_BOUND


@pytest.mark.parametrize("folder", ["blocks2", "rover"])
def test_no_bound_where_no_token_covers_the_goal(folder: str) -> None:
    domain = load_domain(str(ROOT / "domains" / folder / "domain.pddl"))
    problem = load_problem(str(ROOT / "domains" / folder / "problem.pddl"), domain)
    assert makespan_lower_bound(domain, problem) == NO_BOUND


def test_plans_at_the_bound_are_equally_short_and_the_first_listed_wins() -> None:
    bound = MakespanBound(20.0, 2)
    candidates = [Candidate("a", True, 20.0015, 2.0), Candidate("b", True, 20.0002, 9.0)]
    assert best_candidate(candidates, bound) == 0
    assert best_candidate(candidates) == 1


def test_the_choice_is_settled_once_every_member_before_the_one_at_the_bound_ended() -> None:
    bound = MakespanBound(20.0, 2)
    at_bound, above = Candidate("a", True, 20.001, 1.0), Candidate("b", True, 30.0, 1.0)
    assert settled([at_bound, None], bound) == 0
    assert settled([None, at_bound], bound) is None
    assert settled([above, at_bound], bound) == 1
    assert settled([above, None], bound) is None
    assert settled([at_bound, None], NO_BOUND) is None


def test_a_member_still_running_is_stopped_once_a_plan_at_the_bound_settles_it(
        three_stations, tmp_path, monkeypatch) -> None:
    domain, problem, path = three_stations
    fast = member(tmp_path, "fast", AT_BOUND)
    stuck = member(tmp_path, "stuck", AT_BOUND, sleep=30.0)
    monkeypatch.setitem(PORTFOLIOS, "test_pair", Portfolio((fast, stuck)))
    began = time.monotonic()
    result = plan_problem(domain, problem, DOORS, path, "test_pair", 60, str(tmp_path))
    assert time.monotonic() - began < 10.0
    assert result.ok and result.chosen == fast
    assert result.candidates[1].reason == STOPPED
    assert "no plan is shorter than 20.000 s" in result.portfolio_summary


def test_a_member_listed_first_is_waited_for_and_wins_at_the_bound(
        three_stations, tmp_path, monkeypatch) -> None:
    domain, problem, path = three_stations
    slow = member(tmp_path, "slow", later(AT_BOUND, 0.0008), sleep=1.0)   # makespan 20.0018
    quick = member(tmp_path, "quick", AT_BOUND)                          # makespan 20.001
    monkeypatch.setitem(PORTFOLIOS, "test_pair", Portfolio((slow, quick)))
    result = plan_problem(domain, problem, DOORS, path, "test_pair", 60, str(tmp_path))
    assert result.ok and result.chosen == slow
    assert [c.ok for c in result.candidates] == [True, True]


def test_a_plan_above_the_bound_stops_nobody(three_stations, tmp_path, monkeypatch) -> None:
    domain, problem, path = three_stations
    above = member(tmp_path, "above", later(AT_BOUND, 5.0))
    better = member(tmp_path, "better", AT_BOUND, sleep=1.5)
    monkeypatch.setitem(PORTFOLIOS, "test_pair", Portfolio((above, better)))
    result = plan_problem(domain, problem, DOORS, path, "test_pair", 60, str(tmp_path))
    assert result.ok and result.chosen == better


def test_an_lpg_run_that_reports_a_solution_but_prints_no_plan_is_run_again(
        three_stations, tmp_path) -> None:
    domain, problem, path = three_stations
    lpg = tmp_path / "lpg"
    lpg.write_text(textwrap.dedent("""\
        #!%s
        import os
        first = not os.path.exists(%r)
        open(%r, "a").close()
        print("Solution found:")
        print("Plan computed:")
        print("   Time: (ACTION) [action Duration; action Cost]")
        if not first:
            print(%r)
        """ % (sys.executable, str(tmp_path / "ran"), str(tmp_path / "ran"),
               "".join(" %s: (%s) [D:10.0000; C:1.0000]\n" % (start, body.upper())
                       for start, body in (("0.0000", "goto_waypoint robot1 dock1 s1"),
                                           ("10.0010", "goto_waypoint robot1 s1 s2"),
                                           ("0.0000", "goto_waypoint robot2 dock2 s3"))))))
    lpg.chmod(0o755)
    result = plan_problem(domain, problem, DOORS, path, "%s DOMAIN PROBLEM" % lpg, 20,
                          str(tmp_path))
    assert result.ok, result.reason
    assert abs(result.makespan - 20.001) < 1e-9


def test_a_plan_file_cut_short_is_read_from_its_sol_copy(three_stations, tmp_path) -> None:
    domain, problem, path = three_stations
    script = tmp_path / "writes_sol.py"
    script.write_text(textwrap.dedent("""
        import sys
        plan = %r
        open(sys.argv[3], "w").write(plan.splitlines()[0] + "\\n")
        open(sys.argv[3] + ".SOL", "w").write(plan)
        """ % AT_BOUND))
    result = plan_problem(domain, problem, DOORS, path,
                          "%s %s DOMAIN PROBLEM PLAN" % (sys.executable, script), 20,
                          str(tmp_path))
    assert result.ok, result.reason
    assert len(result.steps) == 3
