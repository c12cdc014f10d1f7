"""The domain drives everything (issue 27, items 1 and 3): the vocabulary read from a user's own
domain (pddl/vocabulary.py), and a scenario on it (docs/examples/clinic: type bot, robot
parameter ?r, drive move, predicates at_bot/link/opened/shut, function dist) validated and
generated with nothing hand-written."""
import os
import xml.etree.ElementTree as ET

import pytest

from rosplan_multirobot.pddl import load_domain, parse_domain, parse_problem
from rosplan_multirobot.pddl.vocabulary import DEFAULT, VocabularyError, resolve, robot_key_problems
from rosplan_multirobot.scenario import (
    ScenarioError,
    generate,
    load_scenario,
    problem_text,
    scenario_from_dict,
)
from rosplan_multirobot.scenario.__main__ import main as scenario_main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLINIC = os.path.join(ROOT, "docs", "examples", "clinic")
CLINIC_SCENARIO = os.path.join(CLINIC, "scenario.yaml")
CLINIC_DOMAIN = os.path.join(CLINIC, "domain.pddl")
DOORS = os.path.join(ROOT, "domains", "doors", "domain.pddl")


def clinic_data(**changes):
    data = {"name": "clinic", "world": "world.yaml", "domain": "domain.pddl",
            "robots": {"porter": {"start": "desk", "type": "bot",
                                  "capabilities": ["move", "push_open", "pull_shut"]},
                       "bot2": {"start": "entrance", "type": "bot", "capabilities": ["move"]}},
            "goals": {"robots": {"bot2": "bed1"}}}
    data.update(changes)
    return data


def clinic(**changes):
    return scenario_from_dict(clinic_data(**changes), "clinic.yaml", CLINIC)


# ---------------------------------------------------------------- the vocabulary itself
def test_the_doors_domain_gives_the_default_vocabulary():
    assert resolve(load_domain(DOORS)) == DEFAULT


def test_a_users_domain_is_read_from_its_operators():
    vocab = resolve(load_domain(CLINIC_DOMAIN), robot_types=["bot"])
    assert (vocab.robot_key, vocab.drive, vocab.at, vocab.connected, vocab.distance) == \
        ("r", "move", "at_bot", "link", "dist")
    assert (vocab.from_key, vocab.to_key, vocab.waypoint_type, vocab.robot_type) == ("a", "b", "place", "bot")
    assert (vocab.open_door, vocab.close_door, vocab.door_key, vocab.door_type) == \
        ("push_open", "pull_shut", "g", "gate")
    assert (vocab.door_open, vocab.door_closed, vocab.unlock, vocab.lock) == \
        ("opened", "shut", "opens_from", "shuts_from")
    assert [vocab.role(op) for op in ("move", "push_open", "pull_shut", "pick")] == \
        ["drive", "door", "door", "act"]


TWO_DRIVES = """(define (domain two) (:requirements :strips :typing)
  (:types spot bot)
  (:predicates (on ?r - bot ?s - spot) (near ?a ?b - spot))
  (:action walk :parameters (?r - bot ?x ?y - spot)
    :precondition (and (on ?r ?x) (near ?x ?y)) :effect (and (not (on ?r ?x)) (on ?r ?y)))
  (:action jump :parameters (?r - bot ?x ?y - spot)
    :precondition (on ?r ?x) :effect (and (not (on ?r ?x)) (on ?r ?y))))"""


def test_an_ambiguous_drive_names_the_candidates_and_the_key_to_set():
    domain = parse_domain(TWO_DRIVES, "two.pddl")
    with pytest.raises(VocabularyError) as e:
        resolve(domain, robot_types=["bot"], doors=False)
    assert "vocabulary.drive:" in str(e.value) and "(jump, walk)" in str(e.value)
    assert "vocabulary: {drive: OPERATOR}" in str(e.value)
    vocab = resolve(domain, {"drive": "walk"}, robot_types=["bot"], doors=False)
    assert (vocab.drive, vocab.robot_key, vocab.at, vocab.connected, vocab.distance) == \
        ("walk", "r", "on", "near", "")
    assert (vocab.open_door, vocab.close_door) == ("", "")


@pytest.mark.parametrize("given, message", [
    ({"drive": "fly"}, "vocabulary.drive: domain clinic has no operator 'fly' (its operators: move, pull_shut, push_open)"),
    ({"robot_key": "v"}, "vocabulary.robot_key: the drive move has no parameter ?v (its parameters: ?a, ?b, ?r)"),
    ({"robot_key": "a"}, "vocabulary.robot_key: ?a of move is a place, which no robot of the scenario (bot) is"),
    ({"at": "robot_at"}, "vocabulary.at: domain clinic has no predicate 'robot_at'"),
    ({"at": "link"}, "vocabulary.at: move never deletes (link ?r ?from) and adds (link ?r ?to)"),
    ({"distance": "distance"}, "vocabulary.distance: domain clinic has no function 'distance' (its functions: dist)"),
    ({"colour": "red"}, "vocabulary: unknown key(s) colour"),
])
def test_a_name_that_does_not_fit_the_domain_is_refused_naming_its_key(given, message):
    with pytest.raises(VocabularyError) as e:
        resolve(load_domain(CLINIC_DOMAIN), given, robot_types=["bot"])
    assert message in str(e.value)


def test_robot_key_problems_name_a_missing_key_and_a_misspelt_operator():
    domain = load_domain(CLINIC_DOMAIN)
    errors, warnings = robot_key_problems(domain, "v")
    assert errors and "no operator of domain clinic has a parameter ?v" in errors[0]
    assert "?r - bot" in errors[0]
    assert robot_key_problems(domain, "r") == ([], [])
    text = open(CLINIC_DOMAIN).read().replace("(?r - bot ?g - gate ?s ?a ?b - place)\n    :duration (= ?duration 4)\n"
                                              "    :condition (and\n      (at start (opens_from",
                                              "(?rr - bot ?g - gate ?s ?a ?b - place)\n    :duration (= ?duration 4)\n"
                                              "    :condition (and\n      (at start (opens_from")
    text = text.replace("(at start (at_bot ?r ?s))\n      (at start (shut ?g))",
                        "(at start (at_bot ?rr ?s))\n      (at start (shut ?g))")
    errors, warnings = robot_key_problems(parse_domain(text, "misspelt.pddl"), "r")
    assert errors == []
    assert warnings == ["operator push_open has no parameter ?r but ?rr is of a robot type (bot): "
                        "misspelt? its actions belong to no robot"]


# ---------------------------------------------------------------- a scenario on the user's domain
def test_the_clinic_scenario_validates_through_the_cli(capsys):
    assert scenario_main(["validate", CLINIC_SCENARIO]) == 0
    assert "valid (3 robots, 8 waypoints, 1 doors)" in capsys.readouterr().out


def test_the_clinic_launch_has_robot_key_r_and_interfaces_serving_move(tmp_path):
    assert scenario_main(["generate", CLINIC_SCENARIO, "--out", str(tmp_path)]) == 0
    root = ET.parse(str(tmp_path / "mission.launch")).getroot()
    includes = root.findall("include")

    def args_of(inc):
        return {a.get("name"): a.get("value") for a in inc.findall("arg")}
    mission = [args_of(i) for i in includes if i.get("file").endswith("/mission.launch")]
    assert mission[0]["robot_param_key"] == "r"
    assert (mission[0]["robot_type"], mission[0]["location_predicate"]) == ("bot", "at_bot")
    assert mission[0]["robots"] == "porter bot2 bot3"
    robots = {a["robot_name"]: a for a in map(args_of, includes) if "robot_name" in a}
    assert sorted(robots) == ["bot2", "bot3", "porter"]
    for args in robots.values():
        assert (args["robot_param_key"], args["drive_action"], args["goto"]) == ("r", "move", "true")
        assert (args["from_param_key"], args["to_param_key"], args["location_predicate"]) == ("a", "b", "at_bot")
        assert args["simulated_actions"] == ""
    assert (robots["porter"]["doors"], robots["bot2"]["doors"]) == ("true", "false")
    assert (robots["porter"]["open_door_action"], robots["porter"]["close_door_action"],
            robots["porter"]["door_param_key"]) == ("push_open", "pull_shut", "g")
    # the robot launch hands those names to the nodes (robot.launch's params)
    robot_launch = open(os.path.join(ROOT, "launch", "robot.launch")).read()
    for param, arg in (("pddl_action_name", "drive_action"), ("robot_param_key", "robot_param_key"),
                       ("location_predicate", "location_predicate"), ("pddl_action_name", "open_door_action"),
                       ("door_param_key", "door_param_key")):
        assert '<param name="%s" value="$(arg %s)"/>' % (param, arg) in robot_launch
    mission_launch = open(os.path.join(ROOT, "launch", "mission.launch")).read()
    assert '<param name="location_predicate" value="$(arg location_predicate)"/>' in mission_launch


def test_the_clinic_problem_speaks_the_domains_names():
    scenario = load_scenario(CLINIC_SCENARIO)
    domain = load_domain(os.path.join(CLINIC, "domain.pddl"))
    text = problem_text(scenario)
    assert "robot_at" not in text and "connected" not in text and "(distance" not in text
    from rosplan_multirobot.scenario.generate import capabilities
    problem = parse_problem(text, capabilities(scenario).domain, "clinic")
    assert problem.objects["porter"] == "bot" and problem.objects["bed1"] == "place"
    assert problem.objects["w"] == "gate"
    assert ("at_bot", "porter", "desk") in problem.init.facts
    assert ("shut", "w") in problem.init.facts
    assert ("opens_from", "w", "switch", "hall_gate", "ward_gate") in problem.init.facts
    assert ("link", "hall_gate", "ward_gate") not in problem.init.facts     # the gate is shut
    assert set(domain.predicates) <= set(capabilities(scenario).domain.predicates)


def test_distance_is_defined_through_a_closed_door_for_the_drive_the_plan_opens():
    # item 3: the gate is shut at the start; a plan opens it, then drives hall_gate -> ward_gate,
    # whose duration (* 2 (dist ?a ?b)) must be defined
    problem = parse_problem(problem_text(load_scenario(CLINIC_SCENARIO)),
                            generate_domain(), "clinic")
    assert problem.init.fluents[("dist", "hall_gate", "ward_gate")] == 1.0
    assert problem.init.fluents[("dist", "ward_gate", "hall_gate")] == 1.0
    # and only across the gate: not between places that no connection or gate joins
    assert ("dist", "desk", "bed1") not in problem.init.fluents


def generate_domain():
    from rosplan_multirobot.scenario.generate import capabilities
    return capabilities(load_scenario(CLINIC_SCENARIO)).domain


def test_distance_across_closed_doors_in_the_doors_domain_too():
    scenario = scenario_from_dict({"name": "d", "world": "worlds/doors.yaml",
                                   "robots": {"robot1": {"start": "wp2"}},
                                   "goals": {"robots": {"robot1": "wp9"}}}, "d.yaml", ROOT)
    problem = parse_problem(problem_text(scenario), load_domain(DOORS), "d")
    assert ("connected", "wp4", "wp7") not in problem.init.facts          # door a is closed
    assert problem.init.fluents[("distance", "wp4", "wp7")] == 1.0
    assert problem.init.fluents[("distance", "wp8", "wp5")] == 1.0


def test_a_robot_type_the_domain_lacks_names_the_fix():
    with pytest.raises(ScenarioError) as e:
        clinic(robots={"bot2": {"start": "entrance"}})       # no type: 'robot'
    assert ("robots.bot2.type: 'robot' is not a type of domain clinic (its types: bot, gate, place); "
            "declare it in the domain's (:types ...) or give the robot one of those with `type:`") in str(e.value)


def test_a_robot_of_a_type_no_operator_admits_is_refused():
    with pytest.raises(ScenarioError) as e:
        clinic(robots={"porter": {"start": "desk", "type": "bot"}, "bot2": {"start": "entrance", "type": "gate"}},
               goals={"robots": {"porter": "bed1"}})
    assert "robots.bot2.type: no operator of domain clinic has a robot parameter ?r that a gate may fill" in str(e.value)


def test_default_capabilities_are_what_the_type_admits():
    s = clinic(robots={"porter": {"start": "desk", "type": "bot"}}, goals={"robots": {"porter": "bed1"}})
    assert s.robots["porter"].capabilities == ("move", "push_open", "pull_shut")
    assert not s.robots["porter"].capabilities_given


def test_the_vocabulary_section_is_checked_against_the_domain():
    with pytest.raises(ScenarioError) as e:
        clinic(vocabulary={"drive": "walk"})
    assert "clinic.yaml: vocabulary.drive: domain clinic has no operator 'walk'" in str(e.value)
    with pytest.raises(ScenarioError) as e:
        clinic(vocabulary={"speed": "fast"})
    assert "vocabulary: unknown key 'speed'" in str(e.value)
    s = clinic(vocabulary={"robot_key": "?r", "drive": "move", "at": "at_bot", "connected": "link"})
    assert s.vocabulary.robot_key == "r" and s.vocabulary.given == ("at", "connected", "drive", "robot_key")


def test_reachability_uses_the_door_operator_of_the_vocabulary():
    # bot2 alone cannot open the gate: bed1 is out of reach, and the message names push_open
    with pytest.raises(ScenarioError) as e:
        clinic(robots={"bot2": {"start": "entrance", "type": "bot", "capabilities": ["move"]}})
    assert "goals.robots.bot2: bed1 is unreachable on the map" in str(e.value)
    assert "a robot with push_open reaches one of its operated_from waypoints" in str(e.value)


def test_the_vocabulary_survives_the_scenario_round_trip(tmp_path):
    s = clinic(vocabulary={"drive": "move"})
    paths = generate(s, str(tmp_path))
    again = load_scenario(paths["scenario"])
    assert again.vocabulary == s.vocabulary
