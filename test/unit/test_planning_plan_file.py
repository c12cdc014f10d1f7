"""read_plan_file: what a parsing request names is read only when it is a regular file within
the size limit; everything else is a PlanReadError at once (issue 31: a FIFO blocked the parser)."""
import os
import threading

import pytest

from rosplan_multirobot.planning import PlanReadError
from rosplan_multirobot.planning.plan_file import read_plan_file


def _answers_within(seconds, call):
    """call()'s exception (or None), failing the test if it does not return in time."""
    outcome = {}

    def run():
        try:
            call()
            outcome["error"] = None
        except Exception as e:   # noqa: BLE001 - handed back to the test
            outcome["error"] = e
    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(seconds)
    assert not worker.is_alive(), "read_plan_file blocked"
    return outcome["error"]


def test_a_regular_plan_file_is_read(tmp_path):
    path = tmp_path / "plan.pddl"
    path.write_text("0.000: (goto_waypoint robot1 wp0 wp1) [10.000]\n")
    assert "goto_waypoint" in read_plan_file(str(path), 1000)


def test_a_nul_byte_in_the_path_is_refused_with_the_byte_shown(tmp_path):
    with pytest.raises(PlanReadError, match=r"holds a NUL byte") as info:
        read_plan_file(str(tmp_path) + "/plan\0.pddl", 1000)
    assert "\\x00" in str(info.value) and "\0" not in str(info.value)


def test_a_fifo_is_refused_at_once(tmp_path):
    path = str(tmp_path / "plan.fifo")
    os.mkfifo(path)
    error = _answers_within(2.0, lambda: read_plan_file(path, 1000))
    assert isinstance(error, PlanReadError) and "is a FIFO" in str(error)


def test_a_link_to_a_fifo_is_refused_at_once(tmp_path):
    fifo = str(tmp_path / "plan.fifo")
    os.mkfifo(fifo)
    link = str(tmp_path / "plan.pddl")
    os.symlink(fifo, link)
    error = _answers_within(2.0, lambda: read_plan_file(link, 1000))
    assert isinstance(error, PlanReadError) and "is a FIFO" in str(error)


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(PlanReadError, match="is a directory: only regular files are read"):
        read_plan_file(str(tmp_path), 1000)


def test_a_device_is_refused():
    with pytest.raises(PlanReadError, match="is not a regular file"):
        read_plan_file("/dev/zero", 1000)


def test_a_file_over_the_limit_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "plan.pddl"
    path.write_text("x" * 101)
    with pytest.raises(PlanReadError, match="has 101 bytes, more than the limit of 100"):
        read_plan_file(str(path), 100)
    with pytest.raises(PlanReadError, match="more than ~max_plan_bytes 100"):
        read_plan_file(str(path), 100, "~max_plan_bytes")


def test_a_missing_file_names_the_file(tmp_path):
    with pytest.raises(PlanReadError, match="cannot read .*nothing.pddl: No such file"):
        read_plan_file(str(tmp_path / "nothing.pddl"), 100)


def test_bytes_that_are_not_utf8_name_the_line(tmp_path):
    path = tmp_path / "plan.pddl"
    path.write_bytes(b"0.0: (a) [1]\n0.1: (b\xff) [1]\n")
    with pytest.raises(PlanReadError, match=r"plan.pddl:2:\d+: not valid UTF-8"):
        read_plan_file(str(path), 1000)
