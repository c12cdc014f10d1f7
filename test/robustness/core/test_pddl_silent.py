"""What used to load silently: negative durations are refused (at load when constant, when the
action is grounded otherwise); a parent type never declared (VAL and the planners would take it as a
subtype of object) is refused naming the file, line and type."""
import pytest
from kb_fixtures import DOORS

from rosplan_multirobot.pddl import (
    GroundActionError,
    PddlError,
    State,
    load_domain,
    parse_domain,
    parse_problem,
)
from rosplan_multirobot.pddl.grounding import ground_action


def doors_text():
    with open(DOORS) as f:
        return f.read()


@pytest.mark.parametrize("duration,shown", [
    ("(= ?duration -5)", "-5"), ("(= ?duration (- 5))", "(- 5)"), ("(<= ?duration (- 2 7))", "(- 2 7)"),
    ("(= ?duration (* 3 -1))", "(* 3 -1)"),
])
def test_a_negative_constant_duration_is_refused_at_load(duration, shown):
    text = doors_text().replace("(= ?duration 10)", duration, 1)
    with pytest.raises(PddlError) as info:
        parse_domain(text, "neg.pddl")
    assert "duration %s is negative" % shown in info.value.message
    assert info.value.file == "neg.pddl" and info.value.line > 0


def test_a_constant_duration_dividing_by_zero_is_refused():
    with pytest.raises(PddlError, match="divides by zero"):
        parse_domain(doors_text().replace("(= ?duration 10)", "(= ?duration (/ 1 0))", 1))


def test_a_lower_bound_below_zero_is_harmless_and_accepted():
    parse_domain(doors_text().replace("(= ?duration 10)", "(>= ?duration -1)", 1))


def test_a_duration_read_from_a_negative_fluent_is_refused_when_grounded():
    domain = parse_domain(doors_text().replace("(= ?duration 10)", "(= ?duration (distance ?from ?to))", 1))
    problem = parse_problem("(define (problem p) (:domain turtlebot_doors) (:objects a b - waypoint r - robot)"
                            " (:init (robot_at r a) (connected a b) (= (distance a b) -3)) (:goal (robot_at r b)))",
                            domain)
    step = ground_action(domain, problem, "goto_waypoint", ["r", "a", "b"])
    with pytest.raises(GroundActionError, match="duration of \\(goto_waypoint r a b\\) is -3: a duration cannot be negative"):
        step.duration(problem.init)
    assert step.duration_ok(State(), -1.0) == "duration -1 is negative"


def test_an_undeclared_parent_type_is_refused_naming_file_line_and_type(tmp_path):
    text = doors_text().replace("(:types waypoint robot door)", "(:types waypoint door robot - object\n    turtlebot - robt)")
    with pytest.raises(PddlError) as info:
        parse_domain(text, "parent.pddl")
    assert (info.value.file, info.value.line, info.value.column) == ("parent.pddl", 5, 17)
    assert "'robt'" in info.value.message
    path = tmp_path / "parent.pddl"       # the knowledge base's loader: the same error, its file
    path.write_text(text)
    with pytest.raises(PddlError) as info:
        load_domain(str(path))
    assert (info.value.file, info.value.line) == (str(path), 5)


def test_declared_parents_give_no_warning():
    text = doors_text().replace("(:types waypoint robot door)", "(:types waypoint door robot - object\n    turtlebot - robot)")
    assert parse_domain(text).warnings == []
