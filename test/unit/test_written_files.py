"""Files a planning node may write: configured ones, new ones, its own; never someone else's
file beside them (a bag, master.log) nor through a symbolic link; and a parameter changed at
run time counts as a request field."""
import os

import pytest

from rosplan_multirobot.planning.planner import planner_files
from rosplan_multirobot.planning.trust import WrittenFiles, changed_settings


def test_a_new_file_is_written_and_then_may_be_written_again(tmp_path):
    files = WrittenFiles()
    path = tmp_path / "problem.pddl"
    files.write(str(path), "(define (problem a))")
    files.write(str(path), "(define (problem b))")
    assert path.read_text() == "(define (problem b))"


def test_a_file_the_node_did_not_write_is_never_overwritten(tmp_path):
    log = tmp_path / "master.log"
    log.write_text("the master's log")
    files = WrittenFiles(configured_files=[str(tmp_path / "problem.pddl")])
    assert files.refusal(str(log))
    with pytest.raises(ValueError):
        files.write(str(log), "(define (problem x))")
    assert log.read_text() == "the master's log"


def test_the_configured_file_and_the_configured_directory_may_be_overwritten(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    (data / "plan.pddl").write_text("old plan")
    (tmp_path / "problem.pddl").write_text("old problem")
    files = WrittenFiles(configured_files=[str(tmp_path / "problem.pddl")], configured_dirs=[str(data)])
    files.write(str(data / "plan.pddl"), "new plan")
    files.write(str(tmp_path / "problem.pddl"), "new problem")
    assert (data / "plan.pddl").read_text() == "new plan"
    assert (tmp_path / "problem.pddl").read_text() == "new problem"
    # a subdirectory of the configured one is not the configured one
    (data / "sub").mkdir()
    (data / "sub" / "keep.bag").write_text("bag")
    assert files.refusal(str(data / "sub" / "keep.bag"))


def test_a_symbolic_link_or_a_fifo_is_never_written(tmp_path):
    target = tmp_path / "target"
    target.write_text("keep")
    os.symlink(target, tmp_path / "link.pddl")
    os.mkfifo(tmp_path / "fifo.pddl")
    files = WrittenFiles(configured_dirs=[str(tmp_path)])
    assert files.refusal(str(tmp_path / "link.pddl"))
    assert files.refusal(str(tmp_path / "fifo.pddl"))
    assert target.read_text() == "keep"


def test_trusted_writes_as_upstream_does(tmp_path):
    other = tmp_path / "other.txt"
    other.write_text("x")
    WrittenFiles().write(str(other), "y", trusted=True)
    assert other.read_text() == "y"


def test_a_claimed_planner_file_may_be_replaced(tmp_path):
    path = tmp_path / "planner_plan.txt"
    path.write_text("written by the planner this node ran")
    files = WrittenFiles()
    assert files.refusal(str(path))
    files.claim(str(path))
    assert files.refusal(str(path)) == ""


def test_planner_files_name_every_portfolio_members_plan_and_lpg_sol():
    names = {os.path.basename(p) for p in planner_files("/data")}
    assert {"planner_plan.txt", "planner_plan.txt.SOL", "planner_plan_0.txt", "planner_plan_1.txt.SOL"} <= names
    assert all(os.path.dirname(p) == "/data" for p in planner_files("/data"))


def test_only_settings_changed_since_start_up_are_returned():
    configured = {"planner_command": "portfolio", "data_path": "/d"}
    assert changed_settings({"planner_command": "portfolio", "data_path": "/d"}, configured) == {}
    assert changed_settings({"planner_command": "/bin/sh -c id DOMAIN PROBLEM", "data_path": "/d"},
                            configured) == {"planner_command": "/bin/sh -c id DOMAIN PROBLEM"}
