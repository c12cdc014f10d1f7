"""Capabilities are a planning fact (issue 27, item 4): a robot without an operator's interface
cannot be planned for it in the problem and domain the scenario tool generates."""
import os
import xml.etree.ElementTree as ET

import pytest

from rosplan_multirobot.pddl import PlanStep, load_domain, load_problem, parse_domain, validate_plan
from rosplan_multirobot.planning.planner import plan_problem
from rosplan_multirobot.scenario import generate, problem_text, scenario_from_dict
from rosplan_multirobot.scenario.capabilities import (
    constrained_domain_text,
    restrictions,
    scenario_capabilities,
)
from rosplan_multirobot.scenario.model import Robot

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOORS = os.path.join(ROOT, "domains", "doors", "domain.pddl")


def door_scenario(robot2_caps=None):
    """robot2 starts on door b's switch wp6 and must reach wp10 behind it; robot1 starts on door
    a's switch wp2 and could open b from wp6 (or wp3)."""
    robot2 = {"start": "wp6"}
    if robot2_caps is not None:
        robot2["capabilities"] = robot2_caps
    return scenario_from_dict({
        "name": "caps", "world": "worlds/doors.yaml", "domain": "domains/doors/domain.pddl",
        "robots": {"robot1": {"start": "wp2"}, "robot2": robot2},
        "goals": {"robots": {"robot2": "wp10"}}}, "caps.yaml", ROOT)


# robot2 opens b from where it stands and drives through
ROBOT2_OPENS = [PlanStep(0.0, "open_door", ("robot2", "b", "wp6", "wp5", "wp8"), 5.0),
                PlanStep(5.01, "goto_waypoint", ("robot2", "wp6", "wp5"), 10.0),
                PlanStep(15.02, "goto_waypoint", ("robot2", "wp5", "wp8"), 10.0),
                PlanStep(25.03, "goto_waypoint", ("robot2", "wp8", "wp10"), 10.0)]


def generated(scenario, tmp_path):
    paths = generate(scenario, str(tmp_path))
    domain_path = paths.get("domain", scenario.domain_path)
    domain = load_domain(domain_path)
    return paths, domain_path, domain, load_problem(paths["problem"], domain)


def test_goto_only_robot_cannot_open_the_door_in_the_generated_problem(tmp_path):
    paths, domain_path, domain, problem = generated(door_scenario(["goto_waypoint"]), tmp_path)
    assert domain_path == str(tmp_path / "domain.pddl")     # a copy: the user's file is untouched
    assert load_domain(DOORS).predicates.keys() == {"robot_at", "connected", "unlock", "lock",
                                                   "open", "close", "visited"}
    assert domain.predicates["can_open_door"] == [("v", "robot")]
    assert domain.predicates["can_close_door"] == [("v", "robot")]
    assert "can_goto_waypoint" not in domain.predicates    # every robot may drive
    caps = {f for f in problem.init.facts if f[0].startswith("can_")}
    assert caps == {("can_open_door", "robot1"), ("can_close_door", "robot1")}
    result = validate_plan(domain, problem, ROBOT2_OPENS)
    assert not result.ok
    assert "open_door robot2" in result.reason and "can_open_door robot2" in result.reason
    # the same plan is fine for robot1 from the same switch, and for robot2 in the user's domain
    robot1 = [PlanStep(0.0, "goto_waypoint", ("robot1", "wp2", "wp6"), 10.0)]
    robot1 += [PlanStep(10.01 + s.start, s.name, ("robot1",) + s.args[1:], s.duration)
               for s in ROBOT2_OPENS[:1]]
    robot1 += [PlanStep(15.02 + s.start, s.name, s.args, s.duration) for s in ROBOT2_OPENS[1:]]
    assert validate_plan(domain, problem, robot1).ok, validate_plan(domain, problem, robot1).reason
    # with every capability robot2 may open it: the user's domain and problem accept the plan
    free = generate(door_scenario(), str(tmp_path / "free"))
    users = load_domain(DOORS)
    assert validate_plan(users, load_problem(free["problem"], users), ROBOT2_OPENS).ok


def test_the_launch_loads_the_generated_domain(tmp_path):
    paths = generate(door_scenario(["goto_waypoint"]), str(tmp_path))
    root = ET.parse(paths["launch"]).getroot()
    defaults = {a.get("name"): a.get("default") for a in root.findall("arg")}
    assert defaults["domain"] == str(tmp_path / "domain.pddl")


def test_every_robot_capable_keeps_the_users_domain(tmp_path):
    scenario = door_scenario()
    paths = generate(scenario, str(tmp_path))
    assert "domain" not in paths and not (tmp_path / "domain.pddl").exists()
    root = ET.parse(paths["launch"]).getroot()
    assert {a.get("name"): a.get("default") for a in root.findall("arg")}["domain"] == scenario.domain_path
    assert "can_" not in problem_text(scenario)


def test_planner_gives_the_door_to_the_robot_that_has_its_interface(tmp_path):
    """A real planner on the generated files: robot2, on the switch, would open the door itself
    (it does with every capability); without open_door robot1 comes to open it."""
    def plan(scenario, out):
        paths, domain_path, domain, problem = generated(scenario, out)
        result = plan_problem(domain, problem, domain_path, paths["problem"], "portfolio", 60,
                              str(out))
        assert result.ok, result.reason
        return [(s.name, s.args[0]) for s in result.steps]

    restricted = plan(door_scenario(["goto_waypoint"]), tmp_path / "restricted")
    assert ("open_door", "robot2") not in restricted and ("open_door", "robot1") in restricted
    free = plan(door_scenario(), tmp_path / "free")
    assert ("open_door", "robot2") in free or ("open_door", "robot1") in free


NON_DURATIVE = """
(define (domain shop)
  (:requirements :strips :typing)
  (:types place - object bot - robot robot item - object)
  (:predicates (at_robot ?r - robot ?p - place) (holding ?r - robot ?i - item))
  (:action move :parameters (?v - bot ?a ?b - place)
    :precondition (at_robot ?v ?a)
    :effect (and (not (at_robot ?v ?a)) (at_robot ?v ?b)))
  (:action pick :parameters (?v - robot ?i - item)
    :effect (holding ?v ?i))
  (:action tidy :parameters (?i - item) :effect (and)))
"""


def test_non_durative_operators_get_a_precondition_and_names_do_not_clash(tmp_path):
    path = tmp_path / "shop.pddl"
    # a predicate already named can_pick: the capability predicate takes another name
    path.write_text(NON_DURATIVE.replace("(holding ?r - robot ?i - item))",
                                         "(holding ?r - robot ?i - item) (can_pick ?i - item))"))
    robots = [Robot("b1", "p1", 0, 0, 0, ("move", "pick"), "bot"),
              Robot("b2", "p2", 0, 0, 0, ("move",), "bot"),
              Robot("arm", "p3", 0, 0, 0, ("pick",), "robot")]
    caps = scenario_capabilities(str(path), robots)
    # move: only bots may fill ?v, and both bots list it; pick: b2 does not; tidy has no robot
    assert set(caps.restrictions) == {"pick"}
    assert caps.restrictions["pick"].predicate == "can_pick_"
    assert caps.restrictions["pick"].lacking == ("b2",)
    assert caps.facts == {("can_pick_", "b1"), ("can_pick_", "arm")}
    pick = caps.domain.actions["pick"]
    assert pick.conditions and "(can_pick_ ?v)" in pick.conditions[next(iter(pick.conditions))].to_pddl()
    def text(action):
        return {w: c.to_pddl() for w, c in action.conditions.items()}
    assert text(caps.domain.actions["move"]) == text(load_domain(str(path)).actions["move"])


def test_restricted_durative_operator_without_conditions_gets_one():
    text = """(define (domain d) (:requirements :typing :durative-actions) (:types robot)
      (:durative-action wave :parameters (?v - robot) :duration (= ?duration 1)
        :effect (and)))"""
    domain = parse_domain(text)
    rules = restrictions(domain, [Robot("r1", "w", 0, 0, 0, (), "robot")])
    out = parse_domain(constrained_domain_text(text, "d.pddl", rules))
    assert out.predicates == {"can_wave": [("v", "robot")]}
    assert "(can_wave ?v)" in out.actions["wave"].conditions[next(iter(out.actions["wave"].conditions))].to_pddl()


@pytest.mark.parametrize("name", ["warehouse16", "sim2"])
def test_shipped_goto_only_robots_get_no_door_facts(name):
    from rosplan_multirobot.scenario import load_scenario
    scenario = load_scenario(os.path.join(ROOT, "scenarios", name + ".yaml"))
    caps = scenario_capabilities(scenario.domain_path, scenario.robots.values())
    door_robots = {r.name for r in scenario.robots.values() if "open_door" in r.capabilities}
    assert {f[1] for f in caps.facts if f[0] == "can_open_door"} == door_robots
    assert set(caps.restrictions) == {"open_door", "close_door"}


def test_validate_says_which_operators_are_restricted(capsys):
    from rosplan_multirobot.scenario.__main__ import main as cli
    assert cli(["validate", os.path.join(ROOT, "scenarios", "warehouse12.yaml")]) == 0
    out = capsys.readouterr().out
    lacking = " ".join("robot%d" % i for i in range(1, 9))
    assert "  open_door: planned only for robots listing it in capabilities (not %s)" % lacking in out
    assert cli(["validate", os.path.join(ROOT, "scenarios", "sim1.yaml")]) == 0
    assert "planned only" not in capsys.readouterr().out
