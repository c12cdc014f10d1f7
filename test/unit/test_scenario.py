"""Scenario model, validation, generators and CLI (no ROS)."""
import os
import xml.etree.ElementTree as ET

import pytest
import yaml

from rosplan_multirobot.pddl import PddlError, load_domain, load_problem, parse_problem
from rosplan_multirobot.scenario import (
    ScenarioError,
    generate,
    load_scenario,
    problem_text,
    reachable_waypoints,
    scenario_from_dict,
    scenario_to_dict,
)
from rosplan_multirobot.scenario.__main__ import main as cli
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOMAIN = os.path.join(ROOT, "domains", "doors", "domain.pddl")


def scenario_file(name):
    return os.path.join(ROOT, "scenarios", name + ".yaml")


def sim1_data(**changes):
    data = {"name": "sim1", "world": "worlds/doors.yaml", "domain": "domains/doors/domain.pddl",
            "robots": {"robot1": {"start": "wp1"}, "robot2": {"start": "wp0"}},
            "goals": {"robots": {"robot2": "wp10"}, "doors": {"b": "closed"}}}
    data.update(changes)
    return data


def from_data(data):
    return scenario_from_dict(data, "test.yaml", ROOT)


def same_meaning(generated_text, handwritten_path):
    domain = load_domain(DOMAIN)
    mine = parse_problem(generated_text, domain, "generated")
    theirs = load_problem(handwritten_path, domain)
    return mine, theirs


@pytest.mark.parametrize("name", ["sim1", "sim2"])
def test_generated_problem_equals_handwritten_in_meaning(name):
    mine, theirs = same_meaning(problem_text(load_scenario(scenario_file(name))),
                                os.path.join(ROOT, "domains", "doors", name + ".pddl"))
    assert mine.objects == theirs.objects
    assert mine.init.facts == theirs.init.facts
    assert mine.init.fluents == theirs.init.fluents
    assert mine.goal.holds(theirs.init) == theirs.goal.holds(theirs.init)
    assert sorted(a.to_pddl() for a in mine.goal.parts) == sorted(a.to_pddl() for a in theirs.goal.parts)


def test_sim3_problem_has_five_goto_goals():
    domain = load_domain(DOMAIN)
    problem = parse_problem(problem_text(load_scenario(scenario_file("sim3"))), domain)
    assert sorted(a.to_pddl() for a in problem.goal.parts) == [
        "(robot_at robot1 wp8_3)", "(robot_at robot2 wp3_5)", "(robot_at robot3 wp8_4)",
        "(robot_at robot4 wp2_1)", "(robot_at robot5 wp2_2)"]
    assert ("robot_at", "robot4", "wp5_7") in problem.init.facts


def test_extra_waypoint_is_connected_with_distance():
    s = from_data(sim1_data(waypoints={"wp11": {"cell": [3, 3]}, "wp12": {"position": [6.3, 4.3]}}))
    problem = parse_problem(problem_text(s), load_domain(DOMAIN))
    assert problem.objects["wp11"] == "waypoint"
    assert ("connected", "wp11", "wp0") in problem.init.facts        # open area
    assert problem.init.fluents[("distance", "wp11", "wp0")] == 1.118  # (1.75,1.75)-(0.75,1.25)
    assert s.extra_waypoints["wp12"] == (12, 8)                        # room A
    assert ("connected", "wp12", "wp9") in problem.init.facts
    assert ("connected", "wp12", "wp0") not in problem.init.facts      # behind closed door a


def test_initially_open_door_connects_only_its_between_pair():
    s = from_data(sim1_data(doors={"a": "open"}))
    problem = parse_problem(problem_text(s), load_domain(DOMAIN))
    facts = problem.init.facts
    assert ("open", "a") in facts and ("close", "a") not in facts
    assert ("connected", "wp4", "wp7") in facts and ("connected", "wp7", "wp4") in facts
    # close_door removes only connected(wp4, wp7): a pair like wp2-wp9 must not be in init
    assert ("connected", "wp2", "wp9") not in facts
    assert problem.init.fluents[("distance", "wp4", "wp7")] == 1.0


def test_robot_given_by_pose_gets_a_start_waypoint():
    s = from_data(sim1_data(robots={"robot1": {"start": "wp1"}, "robot2": {"start": "wp0"},
                                    "robot3": {"pose": [1.3, 4.2, "north"]}}))
    robot3 = s.robots["robot3"]
    assert robot3.start == "robot3_start" and s.world.waypoints["robot3_start"] == (2, 8)
    assert robot3.yaw == pytest.approx(1.5708, abs=1e-4)
    problem = parse_problem(problem_text(s), load_domain(DOMAIN))
    assert ("robot_at", "robot3", "robot3_start") in problem.init.facts


@pytest.mark.parametrize("changes, message", [
    ({"robots": {"robot1": {"start": "wp99"}}}, "test.yaml: robots.robot1.start: unknown waypoint 'wp99'"),
    ({"robots": {"robot1": {"pose": [0.2, 0.2]}}}, "test.yaml: robots.robot1: cell [0, 0] is a wall"),
    ({"robots": {"robot1": {"cell": [9, 8]}}}, "robots.robot1: cell [9, 8] is a cell of door a"),
    ({"robots": {"robot1": {"start": "wp1"}, "robot2": {"pose": [2.4, 2.6]}}},
     "robots.robot2: starts on cell [4, 5], where robot1 already starts (one robot per cell)"),
    ({"robots": {"robot1": {"start": "wp1", "capabilities": ["goto_waypoint"]},
                 "robot2": {"start": "wp0", "capabilities": ["goto_waypoint", "close_door"]}}},
     "goals.robots.robot2: wp10 is unreachable on the map from robot2's start wp0"),
    ({"goals": {"robots": {"robot3": "wp10"}}}, "goals.robots.robot3: unknown robot"),
    ({"goals": {"robots": {"robot2": "wp42"}}}, "goals.robots.robot2: unknown waypoint 'wp42'"),
    ({"goals": {"doors": {"c": "closed"}}}, "goals.doors.c: unknown door (world doors has a, b)"),
    ({"goals": {"doors": {"b": "ajar"}}}, "goals.doors.b: expected 'open' or 'closed', got 'ajar'"),
    ({"goals": {}}, "goals: empty"),
    ({"waypoints": {"wp11": {"cell": [9, 5]}}}, "waypoints.wp11: cell [9, 5] is a wall"),
    ({"waypoints": {"wp11": {"cell": [1, 2]}}}, "waypoints.wp11: cell [1, 2] already holds waypoint wp0"),
    ({"doors": {"z": "open"}}, "doors.z: unknown door"),
    ({"robots": {"robot1": {"start": "wp1", "capabilities": ["fly"]}, "robot2": {"start": "wp0"}}},
     "robots.robot1.capabilities: unknown action 'fly'"),
    ({"world": "worlds/nowhere.yaml"}, "key 'world':"),
    ({"colour": "red"}, "unknown key(s): colour"),
])
def test_invalid_scenarios_are_rejected_naming_the_key(changes, message):
    with pytest.raises(ScenarioError) as e:
        from_data(sim1_data(**changes))
    assert message in str(e.value)


def test_visit_goal_unreachable_when_nobody_can_open_the_door():
    data = sim1_data(robots={"robot1": {"start": "wp1", "capabilities": ["goto_waypoint"]}},
                     goals={"visit": ["wp9"]})
    with pytest.raises(ScenarioError, match=r"goals.visit\[0\]: no robot can reach wp9"):
        from_data(data)


def test_reachability_opens_doors_from_their_switches():
    reach = reachable_waypoints(load_scenario(scenario_file("sim1")))
    assert {"wp9", "wp10"} <= reach["robot2"]
    only_goto = from_data(sim1_data(
        robots={"robot1": {"start": "wp1", "capabilities": ["goto_waypoint"]}},
        goals={"robots": {"robot1": "wp6"}}))
    assert "wp10" not in reachable_waypoints(only_goto)["robot1"]


def test_generate_writes_launch_with_one_robot_group_per_robot(tmp_path):
    paths = generate(load_scenario(scenario_file("sim1")), str(tmp_path))
    assert sorted(os.path.basename(p) for p in paths.values()) == [
        "mission.launch", "problem.pddl", "scenario.yaml", "waypoints.yaml", "world.yaml"]
    root = ET.parse(paths["launch"]).getroot()
    includes = {}
    for inc in root.findall("include"):
        args = {a.get("name"): a.get("value") for a in inc.findall("arg")}
        includes.setdefault(os.path.basename(inc.get("file")), []).append(args)
    robots = includes["robot.launch"]   # robot.launch opens <group ns="robotN"> itself
    assert [r["robot_name"] for r in robots] == ["robot1", "robot2"]
    assert (robots[1]["initial_waypoint"], robots[1]["initial_yaw"], robots[1]["doors"],
            robots[1]["goto"], robots[1]["world"]) == ("wp0", "0.0", "true", "true", "$(arg world)")
    sim = includes["bullet_sim.launch"][0]
    assert yaml.safe_load(sim["robots"]) == [{"name": "robot1", "x": 2.25, "y": 2.75, "yaw": 0.0},
                                             {"name": "robot2", "x": 0.75, "y": 1.25, "yaw": 0.0}]
    assert includes["mission.launch"][0]["problem_path"] == "$(arg problem)"
    defaults = {a.get("name"): a.get("default") for a in root.findall("arg")}
    assert defaults["world"] == str(tmp_path / "world.yaml")
    assert defaults["problem"] == str(tmp_path / "problem.pddl")
    assert defaults["dispatch_mode"] == "multirobot" and defaults["record"] == "false"
    runner = root.find("node")
    assert runner.get("type") == "mission_runner" and runner.get("required") == "true"
    waits = {p.get("name"): p.get("value") for p in runner.findall("param")}["wait_for"].split()
    assert waits == ["/nav_multirobot/plan_path", "/robot1/goto_waypoint_interface/get_loggers",
                     "/robot2/goto_waypoint_interface/get_loggers"]


def test_sim2_robots_launch_goto_only():
    from rosplan_multirobot.scenario import launch_text
    root = ET.fromstring(launch_text(load_scenario(scenario_file("sim2")), "/tmp/sim2"))
    robots = [{a.get("name"): a.get("value") for a in inc.findall("arg")}
              for inc in root.findall("include") if inc.get("file").endswith("/robot.launch")]
    assert len(robots) == 8 and {(r["goto"], r["doors"]) for r in robots} == {("true", "false")}


def test_generated_world_and_waypoint_files_carry_extra_waypoints(tmp_path):
    s = from_data(sim1_data(waypoints={"wp11": {"cell": [3, 3]}}, doors={"a": "open"}))
    paths = generate(s, str(tmp_path))
    world = load_world(paths["world"])
    original = load_world(os.path.join(ROOT, "worlds", "doors.yaml"))
    assert world.waypoints["wp11"] == (3, 3)
    assert world.walls == original.walls and world.doors["a"].initially_open
    with open(paths["waypoints"]) as f:
        waypoints = yaml.safe_load(f)
    assert waypoints["wp11"] == [1.75, 1.75, 0.0] and waypoints["wp10"] == [6.75, 1.75, 0.0]


def test_scenario_dict_round_trip_gives_the_same_problem():
    s = from_data(sim1_data(waypoints={"wp11": {"cell": [3, 3]}},
                            robots={"robot1": {"start": "wp1"}, "robot2": {"start": "wp0"},
                                    "robot3": {"pose": [1.25, 4.25, 0.5]}}))
    again = from_data(scenario_to_dict(s))
    assert problem_text(again) == problem_text(s)
    assert again.robots["robot3"].yaw == 0.5


def test_generate_failure_leaves_out_dir_untouched(tmp_path):
    s = load_scenario(scenario_file("sim1"))
    s.domain_path = os.path.join(ROOT, "domains", "rover", "domain.pddl")  # the wrong domain
    with pytest.raises(PddlError, match="undefined type 'door'"):
        generate(s, str(tmp_path / "out"))
    assert not (tmp_path / "out").exists()


def test_cli_generate_and_invalid(tmp_path, capsys):
    assert cli(["generate", scenario_file("sim2"), "--out", str(tmp_path)]) == 0
    assert "problem   %s" % (tmp_path / "problem.pddl") in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(sim1_data(robots={"robot1": {"start": "wp99"}})))
    assert cli(["validate", str(bad)]) == 2
    assert "robots.robot1.start: unknown waypoint 'wp99'" in capsys.readouterr().err
