"""The analysis by the plan, not by motion (issue 27 item 5): an action's role is its operator's in
the domain's vocabulary; a robot's last goal is its last drive's destination (the vocabulary's
to_key); a robot on a slot of that waypoint has arrived (nav/slots.py, as the scenario tool)."""
from pathlib import Path

import pytest

pytest.importorskip("rosbags")
from test_analysis_robots import Bag  # noqa: E402

from rosplan_multirobot.analysis.__main__ import domain_vocabulary, main, summary  # noqa: E402
from rosplan_multirobot.analysis.bag import read_bag  # noqa: E402
from rosplan_multirobot.analysis.metrics import compute_metrics  # noqa: E402
from rosplan_multirobot.scenario import load_scenario  # noqa: E402
from rosplan_multirobot.world import load_world  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CLINIC = ROOT / "docs" / "examples" / "clinic"


class ReasonBag(Bag):
    def failed(self, t, plan, action, reason):
        KV = self.t["diagnostic_msgs/msg/KeyValue"]
        self.put("/kcl_rosplan/action_feedback", "rosplan_dispatch_msgs/msg/ActionFeedback", t,
                 self.t["rosplan_dispatch_msgs/msg/ActionFeedback"](
                     action, plan, 10, [KV("robot", "x"), KV("reason", reason)]))


def doors_close_door_bag(path):
    """The issue's case: porter1 drives to wp6 (its last goal), then closes door b, whose `to`
    is wp8; during close_door nav plans a path for it and it moves 0.2 m aside and back."""
    world = load_world(str(ROOT / "worlds" / "doors.yaml"))
    b = Bag(path)
    b.robot_key(99.0, "v")
    b.dispatch(100.0, 0, 0, "goto_waypoint", {"v": "porter1", "from": "wp1", "to": "wp6"})
    b.feedback(100.1, 0, 0, 1)
    start, goal = world.waypoint_position("wp1"), world.waypoint_position("wp6")
    b.path(100.2, "porter1", [start, goal])
    for k in range(51):
        u = k / 50
        b.pose("porter1", 100.0 + 0.1 * k, start[0] + u * (goal[0] - start[0]),
               start[1] + u * (goal[1] - start[1]))
    b.feedback(105.1, 0, 0, 2)
    b.dispatch(105.2, 0, 1, "close_door",
               {"v": "porter1", "d": "b", "w": "wp6", "from": "wp5", "to": "wp8"})
    b.feedback(105.3, 0, 1, 1)
    b.path(105.4, "porter1", [goal, (goal[0] + 0.2, goal[1])])      # a shuffle aside
    b.pose("porter1", 106.0, goal[0] + 0.2, goal[1])
    b.pose("porter1", 107.0, goal[0], goal[1])
    b.feedback(107.5, 0, 1, 2)
    b.close()
    return world


def test_a_door_action_the_robot_moved_during_is_no_drive_and_no_goal(tmp_path, capsys):
    bag = str(tmp_path / "porter.bag")
    world = doors_close_door_bag(bag)
    m = compute_metrics(read_bag(bag), world=world)
    assert [(a["name"], a["role"]) for a in m["actions"]] == [("goto_waypoint", "drive"),
                                                             ("close_door", "door")]
    a = m["arrivals"]["porter1"]
    assert (a["goal"], a["arrived"], a["at"], a["distance"]) == ("wp6", True, "wp6", 0.0)
    assert "porter1    arrived at wp6" in summary(m)
    assert "pharmacy" not in summary(m) and "NOT at" not in summary(m)


def clinic_bag(path, scenario):
    """docs/examples/clinic (robot key r, drive move to ?b, door push_open): bot2 ends on a slot
    of bed1 beside its cell, the porter on a slot of switch after pushing the gate open (a path
    planned during push_open), bot3 a metre short of desk; push_open of plan 0 first failed with
    the interface's reason."""
    world = scenario.world
    b = ReasonBag(path)
    b.robot_key(99.0, "r")
    b.dispatch(100.0, 0, 0, "move", {"r": "porter", "a": "desk", "b": "switch"})
    b.dispatch(100.0, 0, 1, "move", {"r": "bot2", "a": "entrance", "b": "bed1"})
    b.dispatch(100.0, 0, 2, "move", {"r": "bot3", "a": "lift", "b": "desk"})
    for i in range(3):
        b.feedback(100.1, 0, i, 1)
    slot = world.cell_center((12, 7))                  # beside bed1 (11, 7): one of its slots
    porter = world.cell_center((5, 7))                 # beside switch (6, 7)
    desk = world.waypoint_position("desk")
    for k in range(11):
        t = 100.2 + k
        b.pose("bot2", t, slot[0], slot[1])
        b.pose("porter", t, porter[0], porter[1])
        b.pose("bot3", t, desk[0] + 1.0, desk[1] - 1.0)
    for i in range(3):
        b.feedback(104.0, 0, i, 2)
    b.dispatch(104.1, 0, 3, "push_open",
               {"r": "porter", "g": "w", "s": "switch", "a": "hall_gate", "b": "ward_gate"})
    b.feedback(104.2, 0, 3, 1)
    b.path(104.3, "porter", [porter, world.waypoint_position("ward_gate")])
    b.failed(105.0, 0, 3, "gate w did not open within 4.0 s")
    b.dispatch(106.0, 1, 0, "push_open",
               {"r": "porter", "g": "w", "s": "switch", "a": "hall_gate", "b": "ward_gate"})
    b.feedback(106.1, 1, 0, 1)
    b.feedback(109.0, 1, 0, 2)
    b.close()


def test_a_domain_of_its_own_by_its_vocabulary_and_slots(tmp_path):
    scenario = load_scenario(str(CLINIC / "scenario.yaml"))
    bag = str(tmp_path / "clinic.bag")
    clinic_bag(bag, scenario)
    m = compute_metrics(read_bag(bag), world=scenario.world, vocabulary=scenario.vocabulary)
    assert {a["name"]: a["role"] for a in m["actions"]} == {"move": "drive", "push_open": "door"}
    arr = m["arrivals"]
    assert (arr["bot2"]["goal"], arr["bot2"]["arrived"], arr["bot2"]["distance"]) == ("bed1", True, 0.0)
    assert (arr["porter"]["goal"], arr["porter"]["arrived"]) == ("switch", True)
    assert (arr["bot3"]["goal"], arr["bot3"]["arrived"], arr["bot3"]["at"]) == ("desk", False, None)
    assert arr["bot3"]["distance"] > 0.25
    assert m["robots_arrived"] == 2 and m["arrival_tolerance"] == 0.25     # half a 0.5 m cell
    failed = [a for a in m["actions"] if a["outcome"] == "failed"]
    assert [(a["robot"], a["reason"]) for a in failed] == [("porter", "gate w did not open within 4.0 s")]
    text = summary(m)
    assert "failed: porter p0 3 (push_open porter w switch hall_gate ward_gate): gate w did not open" in text
    assert "bot3       NOT at desk" in text and "its last drive (move bot3 lift desk)" in text


def test_without_the_vocabulary_a_foreign_drive_is_named_not_guessed(tmp_path):
    scenario = load_scenario(str(CLINIC / "scenario.yaml"))
    bag = str(tmp_path / "clinic.bag")
    clinic_bag(bag, scenario)
    m = compute_metrics(read_bag(bag), world=scenario.world)     # the doors domain's names
    assert m["arrivals"] == {} and not m["drive_in_plan"]
    assert "no goto_waypoint action in the plan" in summary(m)


def test_cli_takes_the_vocabulary_from_the_scenario_or_the_domain(tmp_path, capsys):
    scenario = load_scenario(str(CLINIC / "scenario.yaml"))
    bag = str(tmp_path / "clinic.bag")
    clinic_bag(bag, scenario)
    assert main([bag, "--out", str(tmp_path / "a"), "--scenario", str(CLINIC / "scenario.yaml"),
                 "--no-plots"]) == 0
    by_scenario = capsys.readouterr().out
    assert "robots arrived: 2/3 within 0.25 m of their last goal" in by_scenario
    assert main([bag, "--out", str(tmp_path / "b"), "--domain", str(CLINIC / "domain.pddl"),
                 "--world", str(CLINIC / "world.yaml"), "--no-plots"]) == 0
    assert "robots arrived: 2/3 within 0.25 m of their last goal" in capsys.readouterr().out
    vocab = domain_vocabulary(str(CLINIC / "domain.pddl"), "r")
    assert (vocab.drive, vocab.to_key, vocab.robot_type) == ("move", "b", "bot")
    assert main([bag, "--out", str(tmp_path / "c"), "--domain", str(CLINIC / "domain.pddl"),
                 "--robot-key", "v", "--no-plots"]) == 2
    assert "no operator has a parameter ?v" in capsys.readouterr().err
