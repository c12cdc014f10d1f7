"""Planner portfolios: which member's plan is chosen, members running side by side, failures,
and the default planner being the portfolio everywhere (planner interface, launch files)."""
import os
import re
import sys
import textwrap
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import Tuple

import pytest

from rosplan_multirobot.pddl import Domain, Problem, load_domain, load_problem
from rosplan_multirobot.planning import DEFAULT_COMMAND, plan_problem, planner_names
from rosplan_multirobot.planning.commands import TEMPLATES
from rosplan_multirobot.planning.portfolio import (
    PORTFOLIOS,
    Candidate,
    Portfolio,
    best_candidate,
    portfolio_named,
    summary,
)
from rosplan_multirobot.planning.trust import request_refusal
from rosplan_multirobot.scenario.launch_args import LAUNCH_ARGS

ROOT = Path(__file__).resolve().parents[2]
DOORS = str(ROOT / "domains" / "doors" / "domain.pddl")
SIM1 = str(ROOT / "domains" / "doors" / "sim1.pddl")
POPF_SIM1 = ROOT / "test" / "unit" / "data" / "planner_outputs" / "popf_sim1_seed.txt"


@pytest.fixture(scope="module")
def sim1() -> Tuple[Domain, Problem]:
    domain = load_domain(DOORS)
    return domain, load_problem(SIM1, domain)


def fake_planner(tmp_path: Path, name: str, body: str) -> str:
    """A planner command whose program is a small Python script."""
    script = tmp_path / (name + ".py")
    script.write_text(textwrap.dedent(body))
    return "%s %s DOMAIN PROBLEM" % (sys.executable, script)


def sim1_plan(delay: float = 0.0) -> str:
    """POPF's valid plan of sim1 in the test data (makespan 35.003), every action started later
    by ``delay`` (still valid, makespan 35.003 + delay)."""
    def later(match: re.Match) -> str:
        return "%.3f:" % (float(match.group(1)) + delay)
    return re.sub(r"^(\d+\.\d+):", later, POPF_SIM1.read_text(), flags=re.MULTILINE)


def printing(tmp_path: Path, name: str, text: str, wait_for: str = "") -> str:
    """A fake planner printing ``text``; with ``wait_for`` it first announces itself by a file
    and waits (10 s at most) until the file of that other member exists."""
    (tmp_path / (name + ".plan")).write_text(text)
    return fake_planner(tmp_path, name, """
        import os, sys, time
        here = %r
        open(os.path.join(here, %r), "w").close()
        other = %r
        deadline = time.monotonic() + 10
        while other and not os.path.exists(os.path.join(here, other)):
            if time.monotonic() > deadline:
                sys.exit(3)
            time.sleep(0.01)
        print(open(os.path.join(here, %r)).read())
        """ % (str(tmp_path), name + ".started", wait_for + ".started" if wait_for else "",
               name + ".plan"))


def test_the_shortest_valid_plan_wins_and_ties_go_to_the_member_listed_first() -> None:
    candidates = [Candidate("a", True, 40.0, 0.1), Candidate("b", False, 0.0, 0.1, "no plan"),
                  Candidate("c", True, 30.0, 2.0), Candidate("d", True, 30.0 + 1e-9, 0.5)]
    assert best_candidate(candidates) == 2
    assert best_candidate([Candidate("x", True, 20.0, 1.0), Candidate("y", True, 20.0, 0.1)]) == 0
    assert best_candidate([Candidate("x", False, 0.0, 1.0, "crashed")]) is None
    assert best_candidate([]) is None


def test_the_summary_names_the_chosen_member_and_every_outcome() -> None:
    line = summary([Candidate("kairos_first", True, 20.0, 1.5),
                    Candidate("lpg_bounded", False, 0.0, 3.0, "planner found no plan")], 0)
    assert line == ("kairos_first (chosen): makespan 20.000 s in 1.50 s; "
                    "lpg_bounded: no plan (planner found no plan)")


def test_a_portfolio_name_is_not_a_template() -> None:
    assert portfolio_named("portfolio") is PORTFOLIOS["portfolio"]
    assert portfolio_named(" portfolio ") is PORTFOLIOS["portfolio"]
    assert portfolio_named("lpg") is None and portfolio_named("") is None
    assert all(member in TEMPLATES for member in PORTFOLIOS["portfolio"].members)


def test_the_shorter_plan_is_chosen_though_it_finished_last(sim1, tmp_path, monkeypatch) -> None:
    domain, problem = sim1
    slow_short = printing(tmp_path, "short", sim1_plan(), wait_for="long")
    fast_long = printing(tmp_path, "long", sim1_plan(delay=5.0))
    monkeypatch.setitem(PORTFOLIOS, "test_pair", Portfolio((fast_long, slow_short)))
    result = plan_problem(domain, problem, DOORS, SIM1, "test_pair", 20, str(tmp_path))
    assert result.ok, result.reason
    assert result.chosen == slow_short and result.command == "test_pair"
    assert abs(result.makespan - 35.003) < 1e-9
    assert [c.ok for c in result.candidates] == [True, True]
    assert abs(result.candidates[0].makespan - 40.003) < 1e-9
    assert "(chosen)" in result.portfolio_summary.split(";")[1]


def test_members_run_side_by_side(sim1, tmp_path, monkeypatch) -> None:
    domain, problem = sim1
    # each member waits for the other to have started: run one after the other, both fail
    first = printing(tmp_path, "first", sim1_plan(), wait_for="second")
    second = printing(tmp_path, "second", sim1_plan(delay=1.0), wait_for="first")
    monkeypatch.setitem(PORTFOLIOS, "test_pair", Portfolio((first, second)))
    result = plan_problem(domain, problem, DOORS, SIM1, "test_pair", 20, str(tmp_path))
    assert result.ok, result.reason
    assert [c.ok for c in result.candidates] == [True, True] and result.chosen == first


def test_an_invalid_plan_is_never_chosen(sim1, tmp_path, monkeypatch) -> None:
    domain, problem = sim1
    invalid = printing(tmp_path, "invalid", "0.000: (goto_waypoint robot2 wp5 wp8)  [1.000]\n")
    valid = printing(tmp_path, "valid", sim1_plan(delay=5.0))
    monkeypatch.setitem(PORTFOLIOS, "test_pair", Portfolio((invalid, valid)))
    result = plan_problem(domain, problem, DOORS, SIM1, "test_pair", 20, str(tmp_path))
    assert result.ok and result.chosen == valid
    assert not result.candidates[0].ok
    assert result.candidates[0].reason.startswith("the planner's plan is invalid")


def test_without_any_valid_plan_every_reason_is_given_and_the_fallback_plans(
        sim1, tmp_path, monkeypatch) -> None:
    domain, problem = sim1
    empty = fake_planner(tmp_path, "empty", "print('no solution')")
    crash = fake_planner(tmp_path, "crash", "import os, signal; os.kill(os.getpid(), 11)")
    monkeypatch.setitem(PORTFOLIOS, "test_pair", Portfolio((empty, crash)))
    failed = plan_problem(domain, problem, DOORS, SIM1, "test_pair", 20, str(tmp_path))
    assert not failed.ok and failed.chosen == ""
    assert failed.reason.startswith(empty + ": planner found no plan")
    assert (crash + ": planner crashed (signal 11)") in failed.reason
    rescued = plan_problem(domain, problem, DOORS, SIM1, "test_pair", 20, str(tmp_path),
                           fallback_command="lpg_first")
    assert rescued.ok and rescued.command == "lpg_first"
    assert rescued.fallback_reason.startswith("'test_pair': ")


def test_the_default_portfolio_plans_sim1_with_a_validated_plan(sim1, tmp_path) -> None:
    domain, problem = sim1
    result = plan_problem(domain, problem, DOORS, SIM1, DEFAULT_COMMAND, 60, str(tmp_path))
    assert result.ok, result.reason
    assert result.chosen in PORTFOLIOS[DEFAULT_COMMAND].members
    assert len(result.candidates) == len(PORTFOLIOS[DEFAULT_COMMAND].members)
    assert result.makespan == min(c.makespan for c in result.candidates if c.ok)


@pytest.mark.parametrize("folder, lpg_quality_makespan", [("blocks2", 28.002), ("rover", 80.207)])
def test_the_default_plans_no_worse_than_lpg_quality(folder, lpg_quality_makespan, tmp_path) -> None:
    """LPG -quality's makespans on these shipped problems (the former default, `lpg`); both
    members of the default end their searches by themselves, so the plan is the same on every
    run and machine load."""
    domain_path = str(ROOT / "domains" / folder / "domain.pddl")
    problem_path = str(ROOT / "domains" / folder / "problem.pddl")
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    result = plan_problem(domain, problem, domain_path, problem_path, DEFAULT_COMMAND, 60,
                          str(tmp_path))
    assert result.ok, result.reason
    assert result.makespan <= lpg_quality_makespan + 0.001, result.portfolio_summary


def test_the_default_is_the_portfolio_in_the_interface_the_launch_files_and_scenarios() -> None:
    assert DEFAULT_COMMAND == "portfolio" and "portfolio" in planner_names()
    assert LAUNCH_ARGS["planner"].default == DEFAULT_COMMAND
    assert "portfolio" in LAUNCH_ARGS["planner"].choices
    defaults = {}
    for path in sorted((ROOT / "launch").glob("*.launch")):
        for arg in ElementTree.parse(path).getroot().iter("arg"):
            if arg.get("name") in ("planner", "planner_command") and arg.get("default"):
                defaults[path.name] = arg.get("default")
    assert defaults and set(defaults.values()) == {DEFAULT_COMMAND}, defaults


def test_an_untrusted_request_may_name_the_portfolio(tmp_path) -> None:
    roots = {"data_path": [str(tmp_path)]}
    assert request_refusal("portfolio", {}, ["lpg"], roots) == ""
    assert request_refusal("portfolio2", {}, ["lpg"], roots) != ""
    assert os.path.isdir(tmp_path)
