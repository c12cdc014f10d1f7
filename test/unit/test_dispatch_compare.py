"""The offline dispatch comparison on a domain the project never shipped (courier: three carriers
and a door opener, robot parameter ?agent, not always the first), and the robot rule it shares
with the dispatcher and the offline simulator."""
import os

import pytest

from rosplan_multirobot.dispatch.compare import compare, load_case, main, robots_of
from rosplan_multirobot.dispatch.plan import PlanItem, operators_for_robot, robot_of
from rosplan_multirobot.dispatch.simulation import DispatchSimulation
from rosplan_multirobot.pddl import ground_action, load_domain

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "courier")
DOMAIN, PROBLEM, PLAN = (os.path.join(DATA, f) for f in ("domain.pddl", "problem.pddl", "kairos.plan"))


def test_robot_rule_reads_the_named_parameter_never_the_first():
    case = load_case(DOMAIN, PROBLEM, PLAN, robot_key="agent")
    pick = case.steps[0]
    assert (pick.name, pick.args) == ("pick", ("p3", "c3", "hall"))
    action = ground_action(case.domain, case.problem, pick.name, pick.args)
    assert PlanItem(0, pick, action, robot_key="agent").robot == "c3"
    assert PlanItem(0, pick, action).robot is None          # no ?v: no robot, not the package
    assert robot_of({"p": "p3", "agent": "c3"}, "agent") == "c3"
    assert robots_of(case) == ["c3", "o1", "c1", "c2"]


def test_operators_for_robot_follow_the_type_hierarchy():
    domain = load_domain(DOMAIN)
    assert operators_for_robot(domain, "carrier", "agent") == ["move", "move_through", "pick", "drop"]
    assert operators_for_robot(domain, "opener", "agent") == ["move", "open_door"]
    assert operators_for_robot(domain, "robot", "agent") == ["move"]
    assert operators_for_robot(domain, "carrier", "v") == []


def test_idle_time_is_counted_per_robot_of_the_key():
    case = load_case(DOMAIN, PROBLEM, PLAN, robot_key="agent")
    result = DispatchSimulation(case.domain, case.problem, case.steps, "multirobot", ground_action,
                                robot_key="agent").run()
    # multirobot starts each action as soon as it may: the planner's 0.001 s gaps vanish
    assert result.succeeded and result.makespan == pytest.approx(26.0, abs=1e-6)
    # idle within 26 s: c3 14, c1 4, c2 0, o1 12 (the packages and the door are no robots)
    assert result.idle_time == pytest.approx(30.0, abs=1e-6)


def test_compare_rows_for_every_mode_and_noise():
    case = load_case(DOMAIN, PROBLEM, PLAN, robot_key="agent")
    rows = compare(case, (0.0, 0.3), runs=5, modes=["multirobot", "graph"])
    assert [(r["noise"], r["mode"]) for r in rows] == [
        ("exact", "multirobot"), ("exact", "graph"),
        ("uniform[0.7,1.3]", "multirobot"), ("uniform[0.7,1.3]", "graph")]
    assert rows[0]["success_rate"] == 1.0 and rows[0]["makespan_mean"] == pytest.approx(26.0)
    assert all(r["runs"] == 5 for r in rows[2:])


def test_cli_prints_the_table_for_a_user_domain(capsys, tmp_path):
    out = tmp_path / "rows.json"
    assert main([DOMAIN, PROBLEM, "--plan", PLAN, "--robot-key", "agent", "--runs", "4",
                 "--noise", "0.5", "--modes", "multirobot,concurrent_timed", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    header = text.splitlines()[0].split()
    assert header[:4] == ["scenario", "noise", "mode", "ok"]
    assert "courier/courier3  uniform[0.5,1.5]  multirobot" in text
    assert "robots (?agent) c3, o1, c1, c2; 4 runs per noisy row" in text
    assert out.exists()


def test_the_v_variant_needs_no_key(tmp_path, capsys):
    domain = tmp_path / "domain.pddl"
    domain.write_text(open(DOMAIN).read().replace("?agent", "?v"))
    assert main([str(domain), PROBLEM, "--plan", PLAN, "--runs", "2", "--modes", "graph"]) == 0
    assert "robots (?v) c3, o1, c1, c2" in capsys.readouterr().out


def test_a_plan_that_is_not_utf8_names_its_line(tmp_path, capsys):
    plan = tmp_path / "p.plan"
    plan.write_bytes(open(PLAN, "rb").read() + b"; caf\xe9\n")
    lines = open(PLAN, "rb").read().count(b"\n") + 1
    assert main([DOMAIN, PROBLEM, "--plan", str(plan), "--runs", "1", "--robot-key", "agent"]) != 0
    err = capsys.readouterr().err
    assert "cannot read plan %s:%d:6: not valid UTF-8 (byte 0xe9)" % (plan, lines) in err and "Traceback" not in err


@pytest.mark.parametrize("args, message", [
    (["--plan", "/nonexistent.plan"], "cannot read plan /nonexistent.plan"),
    (["--plan", PLAN, "--modes", "fastest"], "unknown dispatch mode(s) fastest"),
    (["--plan", PLAN, "--noise", "1.5"], "noise must be in [0, 1)"),
])
def test_cli_errors_are_clear(args, message, capsys):
    assert main([DOMAIN, PROBLEM, "--robot-key", "agent"] + args) == 2
    assert message in capsys.readouterr().err


def test_a_robot_key_no_operator_has_is_an_error_before_planning(capsys):
    # courier's operators name their robot ?agent: with the default key nothing would be
    # attributed to a robot; the CLI says so and runs nothing
    assert main([DOMAIN, PROBLEM, "--plan", PLAN, "--runs", "1", "--robot-key", "rr"]) == 2
    err = capsys.readouterr().err
    assert "no operator of domain courier has a parameter ?rr (the robot key)" in err
    assert "?agent - robot" in err and "give --robot-key" in err


def test_an_operator_misspelling_the_robot_key_is_named(tmp_path, capsys):
    domain = tmp_path / "domain.pddl"
    text = open(DOMAIN).read()
    # one operator (the first with ?agent) misspells it as ?agnt
    head, sep, rest = text.partition("(:action")
    if not sep:
        head, sep, rest = text.partition("(:durative-action")
    first, sep2, others = rest.partition("(:")
    domain.write_text(head + sep + first.replace("?agent", "?agnt") + sep2 + others)
    main([str(domain), PROBLEM, "--plan", PLAN, "--runs", "1", "--modes", "graph",
          "--robot-key", "agent"])
    err = capsys.readouterr().err
    assert "operator move has no parameter ?agent but ?agnt is of a robot type (carrier/opener)" in err
