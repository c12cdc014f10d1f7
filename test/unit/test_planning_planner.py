"""Planner commands, the subprocess runner and plan acceptance (real LPG and fake planners)."""
import copy
import os
import sys
import textwrap

import pytest

from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.planning import (
    PlannerCommandError,
    PlanReadError,
    build_argv,
    lpg_binary,
    plan_problem,
    run_planner,
    to_plan_steps,
)
from rosplan_multirobot.planning.readers import PlanLine

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOORS = os.path.join(ROOT, "domains", "doors", "domain.pddl")
SIM1 = os.path.join(ROOT, "domains", "doors", "sim1.pddl")
POPF_SEED = os.path.join(ROOT, "test", "unit", "data", "planner_outputs", "popf_sim1_seed.txt")


@pytest.fixture(scope="module")
def sim1():
    domain = load_domain(DOORS)
    return domain, load_problem(SIM1, domain)


def fake_planner(tmp_path, body):
    """A planner command whose program is a small Python script."""
    script = tmp_path / "fake_planner.py"
    script.write_text(textwrap.dedent(body))
    return "%s %s DOMAIN PROBLEM" % (sys.executable, script)


def test_template_substitutes_whole_words_and_resolves_lpg():
    argv = build_argv("lpg", "/d/my domain.pddl", "/p.pddl", "/data/plan.txt")
    assert argv[0] == lpg_binary() and os.path.isfile(argv[0])
    assert argv[1:5] == ["-o", "/d/my domain.pddl", "-f", "/p.pddl"]
    assert "-seed" in argv and argv[-2:] == ["-out", "/data/plan.txt"]


def test_lpg_without_an_output_file_is_told_not_to_write_beside_the_problem():
    argv = build_argv("LPG -o DOMAIN -f PROBLEM -n 1", "/d.pddl", "/p.pddl")
    assert argv[-1] == "-noout"


def test_template_without_problem_placeholder_is_rejected():
    with pytest.raises(PlannerCommandError, match="no PROBLEM placeholder"):
        build_argv("popf DOMAIN", "d", "p")


def test_template_with_unbalanced_quote_is_rejected():
    with pytest.raises(PlannerCommandError, match="cannot be split"):
        build_argv("popf 'DOMAIN PROBLEM", "d", "p")


def test_runner_reports_a_missing_planner():
    run = run_planner(["/nonexistent/popf", "d", "p"], timeout=5)
    assert run.failure == "planner not found: /nonexistent/popf"


def test_runner_kills_a_planner_that_runs_too_long():
    run = run_planner([sys.executable, "-c", "import time; time.sleep(30)"], timeout=0.3)
    assert run.failure == "planner timed out after 0.3 s" and run.elapsed < 5


def test_lpg_plans_sim1_and_the_plan_is_validated_and_sorted(sim1, tmp_path):
    domain, problem = sim1
    result = plan_problem(domain, problem, DOORS, SIM1, "lpg_first", 30, str(tmp_path))
    assert result.ok, result.reason
    starts = [step.start for step in result.steps]
    assert starts == sorted(starts)
    assert result.steps[-1].name in ("goto_waypoint", "close_door")
    assert "; Version LPG-td" in result.output   # the plan file, not the stdout
    assert 30.0 < result.makespan < 40.0


def test_lpg_with_fixed_seed_is_reproducible(sim1, tmp_path):
    domain, problem = sim1
    first = plan_problem(domain, problem, DOORS, SIM1, "lpg_first", 30, str(tmp_path))
    second = plan_problem(domain, problem, DOORS, SIM1, "lpg_first", 30, str(tmp_path))
    assert first.steps == second.steps


def test_a_stale_plan_file_is_not_taken_for_a_new_plan(sim1, tmp_path):
    domain, problem = sim1
    (tmp_path / "planner_plan.txt").write_text("0.0: (goto_waypoint robot1 wp1 wp3) [10]\n")
    command = fake_planner(tmp_path, "import sys; print('no solution'); sys.exit(0)") + " -out PLAN"
    result = plan_problem(domain, problem, DOORS, SIM1, command, 10, str(tmp_path))
    assert not result.ok and "no plan found" in result.reason


def test_planner_output_in_popf_format_is_read_from_stdout(sim1, tmp_path):
    domain, problem = sim1
    command = fake_planner(tmp_path, "print(open(%r).read())" % POPF_SEED)
    result = plan_problem(domain, problem, DOORS, SIM1, command, 10, str(tmp_path))
    assert result.ok, result.reason
    assert len(result.steps) == 7 and abs(result.makespan - 35.003) < 1e-9


def test_crashing_planner(sim1, tmp_path):
    domain, problem = sim1
    command = fake_planner(tmp_path, "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)")
    result = plan_problem(domain, problem, DOORS, SIM1, command, 10, str(tmp_path))
    assert not result.ok and result.reason.startswith("planner crashed (signal 11)")


def test_planner_failing_with_an_exit_code(sim1, tmp_path):
    domain, problem = sim1
    command = fake_planner(tmp_path, "import sys; sys.stderr.write('parse error in domain\\n'); sys.exit(2)")
    result = plan_problem(domain, problem, DOORS, SIM1, command, 10, str(tmp_path))
    assert result.reason == "planner exited with code 2 and no plan: parse error in domain"


def test_planner_timeout_through_plan_problem(sim1, tmp_path):
    domain, problem = sim1
    command = fake_planner(tmp_path, "import time; time.sleep(30)")
    result = plan_problem(domain, problem, DOORS, SIM1, command, 0.5, str(tmp_path))
    assert result.reason == "planner timed out after 0.5 s"


def test_invalid_plan_is_refused_with_the_validator_reason(sim1, tmp_path):
    domain, problem = sim1
    # robot2 is at wp0, not wp5: the first action's condition is false
    command = fake_planner(tmp_path, "print('0.000: (goto_waypoint robot2 wp5 wp8)  [10.000]')")
    result = plan_problem(domain, problem, DOORS, SIM1, command, 10, str(tmp_path))
    assert not result.ok and result.reason.startswith("the planner's plan is invalid")
    assert "robot_at robot2 wp5" in result.reason


def test_plan_naming_an_unknown_action_is_refused(sim1, tmp_path):
    domain, problem = sim1
    command = fake_planner(tmp_path, "print('0.000: (fly robot2 wp0 wp5)  [10.000]')")
    result = plan_problem(domain, problem, DOORS, SIM1, command, 10, str(tmp_path))
    assert "the domain has no action 'fly'" in result.reason


def test_missing_planner_through_plan_problem(sim1, tmp_path):
    domain, problem = sim1
    result = plan_problem(domain, problem, DOORS, SIM1, "/no/such/popf DOMAIN PROBLEM", 10, str(tmp_path))
    assert result.reason == "planner not found: /no/such/popf"


def test_to_plan_steps_checks_arity(sim1):
    domain, problem = sim1
    with pytest.raises(PlanReadError, match="goto_waypoint takes 3 parameters, the plan gives 2"):
        to_plan_steps(domain, problem, [PlanLine(0.0, "goto_waypoint", ("robot1", "wp1"), 10.0, 4)])


def test_an_empty_plan_file_falls_back_to_the_plan_on_stdout(sim1, tmp_path):
    domain, problem = sim1
    command = fake_planner(tmp_path, """
        import sys
        open(sys.argv[sys.argv.index('-out') + 1], 'w').write('; Version LPG-td-1.4\\n; MetricValue -65.00\\n')
        print(open(%r).read())
        """ % POPF_SEED) + " -out PLAN"
    result = plan_problem(domain, problem, DOORS, SIM1, command, 10, str(tmp_path), plan_format="popf")
    assert result.ok, result.reason
    assert len(result.steps) == 7


def test_kairos_plans_sim1_in_popf_format(sim1, tmp_path):
    domain, problem = sim1
    result = plan_problem(domain, problem, DOORS, SIM1, "kairos", 30, str(tmp_path))
    assert result.ok, result.reason
    assert result.output.lstrip().startswith(";;;; Solution Found")
    assert {step.name for step in result.steps} == {"goto_waypoint", "open_door", "close_door"}


def test_a_planner_that_gives_no_plan_gets_one_try_with_the_fallback(sim1, tmp_path):
    domain, problem = sim1
    empty = fake_planner(tmp_path, "print('Plan computed:')")
    result = plan_problem(domain, problem, DOORS, SIM1, empty, 10, str(tmp_path),
                          fallback_command="lpg_first")
    assert result.ok, result.reason
    assert result.run.argv[0].endswith("lpg")


def test_the_fallback_is_tried_after_a_timeout_but_not_for_a_missing_planner(sim1, tmp_path):
    domain, problem = sim1
    slow = fake_planner(tmp_path, "import time; time.sleep(30)")
    result = plan_problem(domain, problem, DOORS, SIM1, slow, 1.0, str(tmp_path),
                          fallback_command="lpg_first")
    assert result.ok, result.reason
    missing = plan_problem(domain, problem, DOORS, SIM1, "no-such-planner DOMAIN PROBLEM", 1.0,
                           str(tmp_path), fallback_command="lpg_first")
    assert not missing.ok and "planner not found" in missing.reason and "fallback" not in missing.reason


def test_a_failed_fallback_reports_both_reasons(sim1, tmp_path):
    domain, problem = sim1
    empty = fake_planner(tmp_path, "print('no solution')")
    result = plan_problem(domain, problem, DOORS, SIM1, empty, 10, str(tmp_path),
                          fallback_command=empty + " --again")
    assert not result.ok
    assert result.reason.count("no plan found") == 2 and "fallback" in result.reason


def test_a_missing_planner_behind_timeout_is_an_error_not_a_fallback(sim1, tmp_path):
    # ROSPlan's default form: the wrapper exists, the planner it runs does not
    domain, problem = sim1
    result = plan_problem(domain, problem, DOORS, SIM1, "timeout 10 /no/such/popf DOMAIN PROBLEM",
                          10, str(tmp_path), fallback_command="lpg_first")
    assert not result.ok and result.reason == "planner not found: /no/such/popf"
    assert result.run is not None and result.run.returncode is None


def test_wrapped_program_skips_the_wrappers_options():
    from rosplan_multirobot.planning.runner import wrapped_program
    assert wrapped_program(["timeout", "10", "/x/popf", "D", "P"]) == "/x/popf"
    assert wrapped_program(["timeout", "-k", "5", "10s", "popf"]) == "popf"
    assert wrapped_program(["nice", "-n", "5", "env", "A=1", "lpg", "-o"]) == "lpg"
    assert wrapped_program(["/usr/bin/popf", "D"]) == "/usr/bin/popf"


def test_a_plan_from_the_fallback_says_so_with_the_first_reason(sim1, tmp_path):
    domain, problem = sim1
    empty = fake_planner(tmp_path, "print('Plan computed:')")
    result = plan_problem(domain, problem, DOORS, SIM1, empty, 10, str(tmp_path),
                          fallback_command="lpg_first")
    assert result.ok and result.command == "lpg_first"
    assert "no plan" in result.fallback_reason and empty in result.fallback_reason
    assert result.note.startswith("planned by the fallback 'lpg_first' after: ")


def test_a_goal_that_holds_gets_the_empty_plan_without_running_the_planner(sim1, tmp_path):
    from rosplan_multirobot.planning import EMPTY_PLAN_OUTPUT, read_plan_steps
    domain, problem = sim1
    reached = problem.init.copy()
    for literal in problem.goal.literals():
        positive, atom = literal
        (reached.facts.add if positive else reached.facts.discard)(atom)
    done = copy.copy(problem)
    done.init = reached
    crash = fake_planner(tmp_path, "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)")
    result = plan_problem(domain, done, DOORS, SIM1, crash, 10, str(tmp_path))
    assert result.ok and result.steps == [] and result.run is None
    assert read_plan_steps(domain, done, EMPTY_PLAN_OUTPUT) == []
    with pytest.raises(PlanReadError, match="no plan found"):
        read_plan_steps(domain, problem, EMPTY_PLAN_OUTPUT)
