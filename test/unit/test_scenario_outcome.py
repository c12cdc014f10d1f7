"""A run that explains itself (issue 27 item 7): `scenario run` records a bag for its analysis, its
default timeout follows the plan, and a failed or timed-out run names what failed and why."""
import json
import os
import sys
from pathlib import Path

import pytest

from rosplan_multirobot.scenario import generate, load_scenario
from rosplan_multirobot.scenario.__main__ import ROS_RUNNER
from rosplan_multirobot.scenario.__main__ import main as cli
from rosplan_multirobot.scenario.outcome import (
    RunDeadline,
    explain,
    launch_values,
    makespan,
    with_recording,
)
from rosplan_multirobot.scenario.progress import (
    ACTION_ENABLED,
    ACTION_FAILED,
    ACTION_SUCCEEDED,
    MissionProgress,
)
from rosplan_multirobot.scenario.runner import write_summary

ROOT = Path(__file__).resolve().parents[2]
CLINIC = str(ROOT / "docs" / "examples" / "clinic" / "scenario.yaml")

PLAN = [  # the clinic's names: robot key r, drive move, the gate opened by push_open
    {"action_id": 0, "name": "move", "params": {"r": "porter", "a": "desk", "b": "switch"},
     "dispatch_time": 0.0, "duration": 6.0},
    {"action_id": 1, "name": "push_open",
     "params": {"r": "porter", "g": "w", "s": "switch", "a": "hall_gate", "b": "ward_gate"},
     "dispatch_time": 6.0, "duration": 4.0},
    {"action_id": 2, "name": "move", "params": {"r": "bot2", "a": "hall_gate", "b": "ward_gate"},
     "dispatch_time": 10.0, "duration": 10.0},
]


def progress():
    p = MissionProgress({"bot2": "ward_gate"}, robot_key="r", drive="move", to_key="b")
    p.on_plan(0, PLAN)
    return p


def test_run_records_a_bag_unless_told_not_to_and_hands_no_timeout_over(tmp_path, monkeypatch):
    assert with_recording(["real_time_factor:=5"], {}) == ["real_time_factor:=5", "record:=true"]
    assert with_recording(["record:=false"], {}) == ["record:=false"]
    assert with_recording([], {"record": False}) == []
    handed = []
    monkeypatch.setattr(os, "execv", lambda exe, argv: handed.append(argv))
    out = str(tmp_path / "run")
    cli(["run", CLINIC, "--out", out, "real_time_factor:=5"])
    assert handed == [[sys.executable, "-m", ROS_RUNNER, CLINIC, "--launch",
                       os.path.join(out, "mission.launch"), "--out", out, "--port", "0",
                       "real_time_factor:=5.0", "record:=true"]]


def test_launch_values_are_the_generated_defaults_with_the_pairs_applied(tmp_path):
    paths = generate(load_scenario(CLINIC), str(tmp_path))
    values = launch_values(paths["launch"], ["cancel_wait:=7", "record:=true"])
    assert float(values["action_timeout_factor"]) >= 1.0        # derived from the world
    assert (values["cancel_wait"], values["record"]) == ("7", "true")
    assert values["bag"] == os.path.join(str(tmp_path), "clinic.bag")


def test_a_fixed_timeout_is_wall_time():
    d = RunDeadline(3.0, fixed=42.0)
    p = progress()
    assert d.check(p, 100.0, 0.0) is None and d.check(p, 142.0, 0.0) is None
    assert d.check(p, 142.5, 0.0) == "the mission did not end within 42 s (--timeout)"


def test_the_default_timeout_follows_the_plan():
    p = MissionProgress({"bot2": "ward_gate"}, robot_key="r", drive="move", to_key="b")
    d = RunDeadline(3.0, cancel_wait=5.0)
    assert d.check(p, 0.0, 0.0) is None
    assert d.check(p, 300.5, 0.0) == "no plan was dispatched within 300 s (waiting for a plan)"
    p = progress()
    # path_timeout_factor 3, path_timeout_margin 20 s: the porter's two actions are the chain
    d = RunDeadline(3.0, 20.0, cancel_wait=5.0, robot_key="r")
    assert makespan(p.history[-1]) == 20.0 and d.chain(p.history[-1]) == 2
    assert d.budget(p.history[-1]) == 20.0 * 3 + 2 * 20.0 + 60.0
    assert RunDeadline(3.0, 20.0, 100.0, robot_key="r").budget(p.history[-1]) == 20 + 2 * 100 + 60
    d.check(p, 0.0, 0.0)
    p.on_dispatch(0, 0, "move", PLAN[0]["params"], 10.0)       # sim time 10
    assert d.check(p, 1.0, 10.0) is None
    assert d.check(p, 50.0, 169.0) is None                     # within 10 + 160
    assert d.check(p, 51.0, 170.5) == ("plan 1 did not end within 160 s of sim time (its "
                                       "makespan 20.0 s x 3 + 2 action(s) x 20 s + 60 s)")


def test_sim_time_standing_still_and_a_plan_that_is_never_followed_end_the_run():
    p = progress()
    d = RunDeadline(3.0, cancel_wait=5.0)
    p.on_dispatch(0, 0, "move", PLAN[0]["params"], 10.0)
    assert d.check(p, 0.0, 10.0) is None and d.check(p, 120.0, 10.0) is None
    assert d.check(p, 120.5, 10.0) == "simulated time stood still for 120 s while plan 1 ran"
    p = progress()
    d = RunDeadline(3.0, cancel_wait=5.0)
    p.on_dispatch(0, 0, "move", PLAN[0]["params"], 10.0)
    assert d.check(p, 0.0, 10.0) is None
    p.on_feedback(0, 0, ACTION_FAILED, 11.0, "blocked")
    assert d.check(p, 1.0, 11.0) is None                       # the plan is over: planning again
    assert d.check(p, 305.0, 11.0) is None                     # plan_wait + cancel_wait
    assert d.check(p, 306.5, 11.0) == ("plan 1 ended and no new plan was dispatched within "
                                       "305 s (dispatching plan 0)")
    p.on_plan(1, PLAN[1:])                                     # a new plan: a new wait
    assert d.check(p, 307.0, 12.0) is None


def test_a_failed_run_names_the_action_its_robot_and_why_and_what_still_runs():
    p = progress()
    p.on_dispatch(0, 0, "move", PLAN[0]["params"], 1.0)
    p.on_feedback(0, 0, ACTION_ENABLED, 1.0)
    p.on_feedback(0, 0, ACTION_SUCCEEDED, 7.0)
    p.on_dispatch(0, 1, "push_open", PLAN[1]["params"], 7.0)
    p.on_feedback(0, 1, ACTION_FAILED, 9.0, "gate w did not open within 4.0 s")
    p.on_dispatch(0, 2, "move", PLAN[2]["params"], 7.0)
    p.on_feedback(0, 2, ACTION_ENABLED, 7.5)
    p.on_status("dispatch", False, False, False, "action 1 (push_open) failed")
    assert explain(p, 20.0) == [
        "failed: plan 1 action 1 (push_open porter w switch hall_gate ward_gate) of porter: "
        "gate w did not open within 4.0 s",
        "still running: plan 1 action 2 (move bot2 hall_gate ward_gate) of bot2 for 12.5 s "
        "(planned 10.0 s)",
        "mission: action 1 (push_open) failed"]
    p.on_status("dispatch", False, False, True, "3 replans: gate w did not open")
    assert explain(p)[0].endswith("gate w did not open within 4.0 s")
    assert not any(line.startswith("mission:") for line in explain(p))   # the verdict says it
    q = progress()
    q.on_dispatch(0, 0, "move", PLAN[0]["params"], 1.0)
    q.on_feedback(0, 0, ACTION_FAILED, 2.0)
    assert explain(q) == ["failed: plan 1 action 0 (move porter desk switch) of porter: no "
                          "reason given by its interface",
                          "not dispatched yet: 2 action(s) of plan 1, first (push_open porter w "
                          "switch hall_gate ward_gate)"]


def test_a_timed_out_summary_counts_replans_from_the_plans_seen(tmp_path):
    p = progress()
    p.on_plan(1, PLAN)
    path = str(tmp_path / "summary.json")
    s = write_summary(path, p.snapshot(), None, {"robot_robot": 0, "robot_wall": 0}, 12.0,
                      "plan 2 did not end", ["still running: x"])
    assert (s["replans"], s["timed_out"], s["explanation"]) == (1, "plan 2 did not end",
                                                                ["still running: x"])
    with open(path) as f:
        assert json.load(f)["replans"] == 1
    assert write_summary(path, p.snapshot(), {"replans": 3}, {}, 1.0)["replans"] == 3


def test_a_refusal_repeated_with_a_new_step_each_time_is_one_line_per_period():
    pytest.importorskip("rospy")                    # log_limit logs through rospy
    from rosplan_multirobot.ros.adapters.log_limit import KeyedThrottle
    now, lines = [0.0], []
    throttle = KeyedThrottle(5.0, clock=lambda: now[0], log=lines.append, max_keys=3)
    for step in range(100):                         # a heartbeat every 0.1 s
        now[0] = step * 0.1
        throttle.warn(("robot1", "cannot have reached step #"), "robot1 cannot have reached step %d", step)
    throttle.warn(("robot2", "cannot have reached step #"), "robot2 cannot have reached step %d", 7)
    assert lines == ["robot1 cannot have reached step 0",
                     "robot1 cannot have reached step 50 (and 49 more like it in the last 5 s)",
                     "robot2 cannot have reached step 7"]
    for name in ("a", "b", "c", "d"):               # beyond max_keys: one shared key
        throttle.warn(name, "flood %s", name)
    assert lines[-2:] == ["flood a", "flood b"]      # c and d held back with b
    assert len(throttle.last) == 4
