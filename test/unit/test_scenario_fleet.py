"""The scenario tool for fleets: every launch argument of the generated launch settable from the
scenario file and the command line (an unknown one is an error naming the known ones), timeouts
from the plan and the world rather than fixed, per-robot speed perturbation, injected failures,
and the shipped warehouse scenarios."""
import os
import xml.etree.ElementTree as ET

import pytest
import yaml

from rosplan_multirobot.execution.repair import fail_drive_for, path_timeout
from rosplan_multirobot.scenario import generate, load_scenario
from rosplan_multirobot.scenario.__main__ import check_cli_launch_args, launch_arguments
from rosplan_multirobot.scenario.__main__ import main as cli
from rosplan_multirobot.scenario.generate import longest_waypoint_path, speed_factor
from rosplan_multirobot.scenario.model import ScenarioError

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def scenario_file(name):
    return os.path.join(ROOT, "scenarios", name + ".yaml")


def robot_args(launch_path):
    root = ET.parse(launch_path).getroot()
    out = {}
    for inc in root.findall("include"):
        if inc.get("file").endswith("/robot.launch"):
            args = {a.get("name"): a.get("value") for a in inc.findall("arg")}
            out[args["robot_name"]] = args
    return out


def defaults(launch_path):
    return {a.get("name"): a.get("default") for a in ET.parse(launch_path).getroot().findall("arg")}


@pytest.mark.parametrize("name", ["warehouse12", "warehouse16"])
def test_the_warehouse_scenarios_validate_and_generate(name, tmp_path):
    scenario = load_scenario(scenario_file(name))
    robots = len(scenario.robots)
    assert robots == int(name[-2:])
    ends = list(scenario.goals.robots.values())
    assert ends.count("dock") == 3                              # three robots to one waypoint
    swaps = [(r, w) for r, w in scenario.goals.robots.items()
             if any(scenario.robots[o].start == w and scenario.goals.robots.get(o) ==
                    scenario.robots[r].start for o in scenario.robots)]
    assert len(swaps) >= 8                                      # swaps across the aisles
    assert not scenario.doors_open["dock_door"]                 # a door to open
    paths = generate(scenario, str(tmp_path))
    assert len(robot_args(paths["launch"])) == robots


def test_a_scenario_file_sets_timeouts_perturbation_and_backend(tmp_path):
    with open(scenario_file("warehouse12")) as f:
        data = yaml.safe_load(f)
    data["launch"] = {"path_timeout": 45, "path_timeout_factor": 2.5, "nav_backend": "roadmap",
                      "speed_perturbation": 0.3, "action_timeout_factor": 12}
    path = tmp_path / "w.yaml"
    path.write_text(yaml.safe_dump(data))
    out = generate(load_scenario(str(path)), str(tmp_path / "out"))
    d = defaults(out["launch"])
    assert (d["path_timeout"], d["path_timeout_factor"], d["nav_backend"],
            d["speed_perturbation"], d["action_timeout_factor"]) == (
        "45.0", "2.5", "roadmap", "0.3", "12.0")
    speeds = {r: a["max_linear_speed"] for r, a in robot_args(out["launch"]).items()}
    # each robot its own fixed factor k in [-1, 1]
    assert speeds["robot1"] == "$(eval 0.5 * (1.0 + speed_perturbation * %s))" % speed_factor(0)
    assert len(set(speeds.values())) == len(speeds)
    assert all(-1 <= speed_factor(i) <= 1 for i in range(32))
    for args in robot_args(out["launch"]).values():
        assert args["path_timeout_factor"] == "$(arg path_timeout_factor)"
        assert args["fail_drives"] == "$(arg fail_drives)"


def test_the_action_timeout_follows_the_world_unless_given(tmp_path):
    out = generate(load_scenario(scenario_file("warehouse16")), str(tmp_path))
    factor = float(defaults(out["launch"])["action_timeout_factor"])
    # the longest path between two waypoints, a turn per cell, 2 s a step, x3 + 20 s, twice,
    # over goto's 10 s: far more than the old fixed factor 4
    assert longest_waypoint_path(load_scenario(scenario_file("warehouse16")).world) == 30
    assert factor == (2 * (60 * 2.0 * 3 + 20)) / 10


def test_the_mission_waits_for_cancelled_actions_to_record_their_robots(tmp_path):
    """Replanning before a cancelled goto answered leaves its robot out of the problem (no
    robot_at while it drives to a waypoint): the mission waits ~cancel_wait wall seconds."""
    out = generate(load_scenario(scenario_file("warehouse16")), str(tmp_path))
    assert float(defaults(out["launch"])["cancel_wait"]) >= 30.0
    mission = [inc for inc in ET.parse(out["launch"]).getroot().findall("include")
               if inc.get("file").endswith("/mission.launch")]
    args = {a.get("name"): a.get("value") for a in mission[0].findall("arg")}
    assert args["cancel_wait"] == "$(arg cancel_wait)"


def test_path_timeouts_follow_the_planned_duration():
    assert path_timeout(40.0, 3.0, 20.0) == 140.0
    assert path_timeout(40.0, 0.0, 20.0) == 0.0                 # no limit


def test_injected_failures_name_a_robot_and_a_drive():
    assert fail_drive_for("robot3:1 robot10:2", "robot10") == 2
    assert fail_drive_for("robot3:1", "robot1") == 0
    assert fail_drive_for("robot3:x", "robot3") == 0


def test_unknown_launch_arguments_on_the_command_line_are_errors(tmp_path, capsys):
    out = generate(load_scenario(scenario_file("warehouse12")), str(tmp_path))
    known = launch_arguments(out["launch"])
    for name in ("speed_perturbation", "nav_backend", "path_timeout", "duration_noise",
                 "real_time_factor", "dispatch_mode", "action_timeout_factor", "fail_drives"):
        assert name in known
    assert check_cli_launch_args(["speed_perturbation:=0.3", "nav_backend:=roadmap"], known) == [
        "speed_perturbation:=0.3", "nav_backend:=roadmap"]
    with pytest.raises(ScenarioError, match="unknown launch argument 'speed_pertubation'") as e:
        check_cli_launch_args(["speed_pertubation:=0.3"], known)
    assert "speed_perturbation" in str(e.value)                 # names the known ones
    with pytest.raises(ScenarioError, match="nav_backend"):
        check_cli_launch_args(["nav_backend:=teleport"], known)
    with pytest.raises(ScenarioError, match="fail_drives"):
        check_cli_launch_args(["fail_drives:=robot3"], known)
    # the tool stops before roslaunch: exit status 2, the error on stderr
    assert cli(["run", scenario_file("warehouse12"), "--out", str(tmp_path / "run"),
                "nav_bakend:=roadmap"]) == 2
    assert "unknown launch argument 'nav_bakend'" in capsys.readouterr().err


def test_move_distances_go_around_walls():
    from rosplan_multirobot.world import parse_world
    world = parse_world({"resolution": 1.0, "grid": ["...", ".#.", ".#."],
                         "waypoints": {"a": [0, 0], "b": [2, 0]}})
    dist = world.move_distances((0, 0))
    assert dist[(2, 0)] == 6            # up the left column, across the top row, down again
    assert (1, 0) not in dist and (1, 1) not in dist   # walls are never reached
    assert dist[(0, 0)] == 0 and len(dist) == 7


def test_run_hands_the_checked_files_over_to_the_ros_runner(tmp_path, monkeypatch):
    import os
    import sys

    from rosplan_multirobot.scenario.__main__ import ROS_RUNNER
    handed = []
    monkeypatch.setattr(os, "execv", lambda exe, argv: handed.append((exe, argv)))
    out = str(tmp_path / "run")
    cli(["run", scenario_file("warehouse12"), "--out", out, "--timeout", "42", "nav_backend:=roadmap"])
    assert handed == [(sys.executable, [
        sys.executable, "-m", ROS_RUNNER, scenario_file("warehouse12"), "--launch",
        os.path.join(out, "mission.launch"), "--out", out, "--port", "0", "--timeout", "42.0",
        "nav_backend:=roadmap", "record:=true"])]


def test_nav_pauses_the_simulation_only_when_the_scenario_says_so(tmp_path):
    import xml.etree.ElementTree as ET
    with open(scenario_file("warehouse12")) as f:
        data = yaml.safe_load(f)
    for value, text in ((None, "false"), (True, "true")):
        if value is not None:
            data["launch"] = {"nav_pauses_simulation": value}
        path = tmp_path / ("w%s.yaml" % text)
        path.write_text(yaml.safe_dump(data))
        out = generate(load_scenario(str(path)), str(tmp_path / text))
        assert defaults(out["launch"])["nav_pauses_simulation"] == text
        nav = [inc for inc in ET.parse(out["launch"]).getroot().iter("include")
               if inc.get("file", "").endswith("nav_multirobot.launch")]
        pause = {a.get("name"): a.get("value") for a in nav[0].iter("arg")}["pause_simulator"]
        assert pause == "$(eval '/bullet_sim' if arg('nav_pauses_simulation') else '')"
