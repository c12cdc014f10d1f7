"""Scenario files through the scenario tool's own entry points: whatever `validate` accepts,
`generate` writes; every bad file is exit status 2 with one line naming file and key, never a
traceback."""
import os

import pytest
import yaml

from rosplan_multirobot.scenario.__main__ import main
from rosplan_multirobot.scenario.model import ScenarioError, load_scenario

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
WORLD = os.path.join(ROOT, "worlds", "doors.yaml")


def scenario(tmp_path, **changes):
    data = {"name": "probe", "world": WORLD, "robots": {"robot1": {"start": "wp1"}, "robot2": {"start": "wp0"}},
            "goals": {"robots": {"robot2": "wp10"}}}
    for key, value in changes.items():
        data[key] = value
    path = tmp_path / "probe.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def world_file(tmp_path, edit):
    with open(WORLD) as f:
        data = yaml.safe_load(f)
    edit(data)
    path = tmp_path / "world.yaml"
    path.write_text(yaml.dump(data, Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper)))
    return str(path)


BAD = [
    ("upper-case extra waypoint", {"waypoints": {"WP11": {"cell": [3, 3]}}}, "waypoints.WP11: 'WP11' is not a lower-case PDDL name"),
    ("waypoint clashing after lower-casing", {"waypoints": {"WP1": {"cell": [3, 3]}}}, "waypoints.WP1"),
    ("upper-case robot", {"robots": {"Robot1": {"start": "wp1"}}, "goals": {"robots": {"Robot1": "wp3"}}},
     "robots.Robot1: 'Robot1' is not a lower-case PDDL name"),
    ("robot named like a placeholder waypoint", {"robots": {"robot1": {"start": "wp1"}, "wp3": {"cell": [3, 3]}}},
     "name clashes with a waypoint"),
    ("nested list in goals.visit", {"goals": {"visit": [["wp3"]]}}, "goals.visit[0]: unknown waypoint ['wp3']"),
    ("list as a goal waypoint", {"goals": {"robots": {"robot2": ["wp10"]}}}, "goals.robots.robot2: unknown waypoint ['wp10']"),
    ("list as a start", {"robots": {"robot1": {"start": ["wp1"]}}}, "robots.robot1.start: unknown waypoint ['wp1']"),
    ("mapping as a start", {"robots": {"robot1": {"start": {"wp": 1}}}}, "robots.robot1.start: unknown waypoint"),
    ("NaN pose", {"robots": {"robot1": {"pose": [float("nan"), 1.0]}}}, "robots.robot1.pose[0]: expected a number"),
    ("inf pose", {"robots": {"robot1": {"pose": [1.0, float("inf"), 0.0]}}}, "robots.robot1.pose[1]: expected a number"),
    ("pose off the map", {"robots": {"robot1": {"pose": [1e300, 1.0]}}}, "is off the 16x11 grid"),
]


@pytest.mark.parametrize("changes,message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_a_bad_scenario_is_refused_by_validate_and_generate(tmp_path, capsys, changes, message):
    path = scenario(tmp_path, **changes)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert message in str(info.value) and str(info.value).startswith(path)
    for argv in (["validate", path], ["generate", path, "--out", str(tmp_path / "out")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and message in err


BAD_WORLDS = [
    ("NaN resolution", lambda d: d.update(resolution=float("nan")), "key 'resolution'"),
    ("inf resolution", lambda d: d.update(resolution=float("inf")), "key 'resolution'"),
    ("NaN origin", lambda d: d.update(origin=[float("nan"), 0.0]), "key 'origin'"),
    ("inf origin", lambda d: d.update(origin=[0.0, float("-inf")]), "key 'origin'"),
    ("a 10^7-wide grid", lambda d: d.update(grid=["." * 10_000_000]), "more than the 4194304 a world may have"),
    ("waypoint name with a space", lambda d: d["waypoints"].update({"wp 11": [3, 3]}), "is not a usable name"),
    ("door far from its waypoints", lambda d: d["doors"]["a"].update(between=["wp4", "wp10"]),
     "doors.a.between: waypoint wp10 is not beside the door"),
    ("switch far from its door", lambda d: d["doors"]["b"].update(operated_from=["wp9"]),
     "doors.b.operated_from: waypoint wp9 is not beside the door"),
]


@pytest.mark.parametrize("edit,message", [b[1:] for b in BAD_WORLDS], ids=[b[0] for b in BAD_WORLDS])
def test_a_bad_world_is_refused_by_the_scenario_tool_naming_world_and_key(tmp_path, capsys, edit, message):
    path = scenario(tmp_path, world=world_file(tmp_path, edit))
    assert main(["validate", path]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and message in err and "world.yaml" in err


def test_what_validate_accepts_generate_writes(tmp_path, capsys):
    path = scenario(tmp_path, waypoints={"wp_11": {"cell": [3, 3]}}, goals={"visit": ["wp_11"]})
    assert main(["validate", path]) == 0
    assert main(["generate", path, "--out", str(tmp_path / "out")]) == 0
    assert os.path.exists(tmp_path / "out" / "problem.pddl")
