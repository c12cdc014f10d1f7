"""Planner output readers: LPG-td files and stdout, POPF (last plan), Kairos."""
import os

import pytest

from rosplan_multirobot.planning import (
    PlanReadError,
    read_kairos_output,
    read_lpg_output,
    read_plan_output,
    read_popf_output,
)
from rosplan_multirobot.planning.readers import detect_format, parse_plan_line

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "planner_outputs")


def _text(name):
    with open(os.path.join(DATA, name)) as stream:
        return stream.read()


def _summary(lines):
    return [(line.start, line.name, line.args, line.duration) for line in lines]


def test_lpg_plan_file_lower_cases_names_and_drops_the_extra_parenthesis():
    lines = read_lpg_output(_text("lpg_sim1_n1.sol"))
    assert _summary(lines)[:2] == [
        (0.0002, "goto_waypoint", ("robot1", "wp1", "wp6"), 10.0),
        (10.0005, "open_door", ("robot1", "b", "wp6", "wp5", "wp8"), 5.0),
    ]
    assert len(lines) == 6


def test_lpg_plan_file_keeps_file_order_which_is_not_by_time():
    starts = [line.start for line in read_lpg_output(_text("lpg_sim1_n1.sol"))]
    assert starts != sorted(starts)


def test_lpg_stdout_reads_the_last_plan_computed_section_with_its_d_c_durations():
    lines = read_lpg_output(_text("lpg_sim1_quality_stdout.txt"))
    assert _summary(lines)[-1] == (25.0015, "close_door", ("robot1", "b", "wp6", "wp5", "wp8"), 5.0)
    assert len(lines) == 6


def test_lpg_stdout_with_two_plans_gives_the_later_one():
    text = ("Plan computed:\n   Time: (ACTION) [action Duration; action Cost]\n"
            " 0.0000: (a x) [D:1.00; C:1.00]\n 1.0000: (b x) [D:1.00; C:1.00]\n\nSolution number: 1\n"
            "Plan computed:\n   Time: (ACTION) [action Duration; action Cost]\n"
            " 0.0000: (c x) [D:2.00; C:1.00]\n\nSolution number: 2\n")
    assert _summary(read_lpg_output(text)) == [(0.0, "c", ("x",), 2.0)]


def test_popf_output_gives_the_last_of_several_plans():
    lines = read_popf_output(_text("popf_sim1_seed.txt"))
    assert len(lines) == 7
    assert _summary(lines)[5] == (25.002, "close_door", ("robot1", "b", "wp6", "wp5", "wp8"), 5.0)


def test_kairos_popf_format():
    lines = read_kairos_output(_text("kairos_sim1.txt"))
    assert [line.name for line in lines].count("goto_waypoint") == 4
    assert _summary(lines)[0] == (0.0, "goto_waypoint", ("robot2", "wp0", "wp5"), 10.0)


@pytest.mark.parametrize("name, expected", [("lpg_sim1_n1.sol", "lpg"),
                                            ("lpg_sim1_quality_stdout.txt", "lpg"),
                                            ("kairos_sim1.txt", "popf"),
                                            ("popf_sim1_seed.txt", "popf")])
def test_format_detection(name, expected):
    assert detect_format(_text(name)) == expected


def test_auto_reader_matches_the_specific_reader():
    text = _text("lpg_sim1_n1.sol")
    assert read_plan_output(text) == read_lpg_output(text)


def test_instantaneous_action_without_duration():
    assert parse_plan_line("3.5: (Press Button1)", 7).duration is None


def test_output_without_a_plan_is_a_specific_error():
    with pytest.raises(PlanReadError, match="no plan found in the POPF output"):
        read_popf_output(";; No solution found\n")


def test_lpg_header_without_plan_lines_is_an_error():
    with pytest.raises(PlanReadError, match="followed by no plan line"):
        read_lpg_output("Plan computed:\n   Time: (ACTION) [action Duration; action Cost]\n\n"
                        "Solution found:\n")


def test_bad_duration_names_the_line():
    with pytest.raises(PlanReadError, match=r"line 2: unreadable duration \[ten\]"):
        read_popf_output("; plan\n0.0: (goto r1 a b) [ten]\n")


def test_unknown_format_is_rejected():
    with pytest.raises(PlanReadError, match="unknown plan format 'fd'"):
        read_plan_output("0.0: (a) [1]", "fd")


# issue 31: a duration the float32 of ActionDispatch cannot hold broke rospy's latched
# publisher, and every plan after it was lost: every number is checked where it is read
@pytest.mark.parametrize("duration, why", [
    ("nan", "is not a number"), ("inf", "is infinite"), ("-inf", "is infinite"),
    ("1e999", "is infinite"), ("-5.0", "is negative"),
    ("1e39", "larger than the float32"), ("3.5e38", "larger than the float32"),
])
def test_a_duration_the_plan_messages_cannot_carry_names_the_line(duration, why):
    text = "; plan\n0.000: (move rover1 waypoint6 waypoint7) [%s]\n" % duration
    with pytest.raises(PlanReadError, match=r"line 2: duration .*%s.*move rover1" % why):
        read_popf_output(text)


def test_a_start_time_beyond_float32_names_the_line():
    with pytest.raises(PlanReadError, match=r"line 1: start time 1e\+40 is larger than the float32"):
        read_popf_output("1e40: (move rover1 waypoint6 waypoint7) [5.0]\n")


def test_an_lpg_duration_beyond_float32_is_refused():
    with pytest.raises(PlanReadError, match="line 1: duration 1e\\+39"):
        read_lpg_output("0.0003: (MOVE ROVER1 WAYPOINT6 WAYPOINT7) [D:1e39; C:0.1000]\n")


def test_the_largest_float32_and_zero_are_read():
    line = parse_plan_line("0.0: (wait r1) [3.4028234e38]", 1)
    assert line is not None and line.duration == pytest.approx(3.4028234e38)
    assert parse_plan_line("0.0: (wait r1) [0]", 1).duration == 0.0
