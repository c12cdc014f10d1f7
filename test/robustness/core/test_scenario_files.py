"""Scenario files through the scenario tool's own entry points: whatever `validate` accepts,
`generate` writes; every bad file is exit status 2 with one line naming file and key, never a
traceback."""
import os
import time

import pytest
import yaml

from rosplan_multirobot.scenario.__main__ import main
from rosplan_multirobot.scenario.load import load_scenario
from rosplan_multirobot.scenario.model import ScenarioError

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


# ---- issue 31: the files themselves (aliases, encoding, odd files) ---------------------------
DATA = os.path.join(ROOT, "test", "robustness", "data")


def refused_by_the_tool(capsys, path, expected, longest=600):
    """validate and generate both exit 2 with one short line holding `expected`, and write nothing."""
    for argv in (["validate", path], ["generate", path, "--out", os.path.join(os.path.dirname(path), "out")]):
        start = time.monotonic()
        assert main(argv) == 2
        assert time.monotonic() - start < 5.0
        err = capsys.readouterr().err
        assert "Traceback" not in err and expected in err, err
        assert err.count("\n") == 1 and len(err) < longest, err
    assert not os.path.exists(os.path.join(os.path.dirname(path), "out"))


HOSTILE = [
    ("alias bomb (a 205 MB error before)", "alias_bomb_scenario.yaml", ":6:8: YAML alias *a refused"),
    ("bytes that are not UTF-8", "not_utf8_scenario.yaml", ":7:28: not valid UTF-8 (byte 0xff)"),
    ("a world that is not UTF-8", "not_utf8_world_scenario.yaml",
     "key 'world': %s:1:41: not valid UTF-8 (byte 0xe9)" % os.path.join(DATA, "not_utf8_world.yaml")),
]


@pytest.mark.parametrize("name,expected", [h[1:] for h in HOSTILE], ids=[h[0] for h in HOSTILE])
def test_a_hostile_scenario_file_is_refused_naming_file_and_line(tmp_path, capsys, name, expected):
    path = str(tmp_path / name)              # a copy: generate must not write next to the repository's
    with open(os.path.join(DATA, name), "rb") as src, open(path, "wb") as dst:
        dst.write(src.read().replace(b"world: not_utf8_world.yaml",
                                     b"world: " + os.path.join(DATA, "not_utf8_world.yaml").encode()))
    refused_by_the_tool(capsys, path, expected if expected.startswith("key") else path + expected)


def test_a_world_that_is_an_alias_bomb_is_refused_naming_the_world(tmp_path, capsys):
    world = os.path.join(DATA, "alias_bomb_world.yaml")
    refused_by_the_tool(capsys, scenario(tmp_path, world=world), "key 'world': %s:7:8: YAML alias *a refused" % world)


TEXTS = [
    ("merge key in a robot", b"robots:\n  robot1: {start: wp1}\n  robot2:\n    <<: *r\n",
     ":8:9: YAML alias *r refused"),
    ("NUL character", b"robots: {robot1: {start: wp1\x00}}\n", ":5:29: character #x0000 is not allowed in YAML"),
    ("Latin-1 name", b"robots: {robot1: {start: wp1}}\n# r\xe9sum\xe9\n", ":6:4: not valid UTF-8 (byte 0xe9)"),
    ("200-deep nesting", b"robots: " + b"[" * 200 + b"]" * 200 + b"\n", ":5:72: nested deeper than 64 levels"),
]


@pytest.mark.parametrize("text,expected", [t[1:] for t in TEXTS], ids=[t[0] for t in TEXTS])
def test_yaml_the_reader_refuses_names_the_line(tmp_path, capsys, text, expected):
    path = tmp_path / "probe.yaml"
    head = ("name: probe\nworld: %s\nextra: &r {start: wp0}\ngoals: {robots: {robot1: wp10}}\n" % WORLD).encode()
    path.write_bytes(head + text)
    refused_by_the_tool(capsys, str(path), str(path) + expected)


def test_a_fifo_or_a_directory_is_refused_without_blocking(tmp_path, capsys):
    fifo = str(tmp_path / "probe.yaml")
    os.mkfifo(fifo)
    refused_by_the_tool(capsys, fifo, "%s: scenario file is not a regular file" % fifo)
    refused_by_the_tool(capsys, str(tmp_path), "%s: scenario file is not a regular file" % tmp_path)


@pytest.mark.parametrize("changes", [
    {"robots": {"robot1": {"start": "wp1"}, "r" * 1_000_000: {"start": "wp1"}}},
    {"goals": {"robots": {"robot2": "w" * 1_000_000}}},
    {"name": "n" * 1_000_000},
], ids=["robot name", "goal waypoint", "scenario name"])
def test_a_huge_value_in_an_error_is_clipped(tmp_path, capsys, changes):
    refused_by_the_tool(capsys, scenario(tmp_path, **changes), "characters in all)", longest=2200)


@pytest.mark.parametrize("changes,key", [
    ({"name": "a" * 101}, "key 'name'"),
    ({"name": "sim1\n"}, "key 'name'"),                # '$' alone would take it
    ({"robots": {"robot1": {"start": "wp1"}, "r" * 101: {"start": "wp0"}}}, "robots.rrr"),
    ({"waypoints": {"w" * 101: {"cell": [3, 3]}}}, "waypoints.www"),
], ids=["scenario name", "name with a newline", "robot name", "waypoint name"])
def test_names_past_100_characters_or_with_a_newline_are_refused(tmp_path, changes, key):
    with pytest.raises(ScenarioError, match="safe") as info:
        load_scenario(scenario(tmp_path, **changes))
    assert key in str(info.value)
