"""Objects, initial facts and goal facts of the user's own in a scenario (issue 27 item 2):
`objects:` (type: [names]), `init:` and `goals.facts:` (PDDL literals in strings), read against
the domain with errors naming the file and key, carried by the generated problem."""
import os

import pytest
import yaml

from rosplan_multirobot.pddl import load_domain, parse_problem
from rosplan_multirobot.scenario import (
    ScenarioError,
    load_scenario,
    problem_text,
    scenario_from_dict,
    scenario_to_dict,
)
from rosplan_multirobot.scenario.__main__ import main as cli
from rosplan_multirobot.scenario.generate import capabilities

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLES = os.path.join(ROOT, "docs", "examples")


def depot_data(**changes):
    """docs/examples/depot/scenario.yaml as data: two carriers (robot key bot), two crates."""
    data = {"name": "depot", "world": "docs/examples/depot/world.yaml",
            "domain": "docs/examples/depot/domain.pddl",
            "robots": {"carrier1": {"start": "dock", "type": "carrier"},
                       "carrier2": {"start": "pack", "type": "carrier"}},
            "objects": {"crate": ["crate1", "crate2"]},
            "init": ["(crate_on crate1 bay_a)", "(crate_on crate2 bay_b)", "(free carrier1)",
                     "(free carrier2)"],
            "goals": {"facts": ["(crate_on crate1 pack)", "(crate_on crate2 dock)"]}}
    data.update(changes)
    return data


def library_data(**changes):
    data = yaml.safe_load(open(os.path.join(EXAMPLES, "library", "scenario.yaml")))
    data["world"] = "docs/examples/library/world.yaml"
    data["domain"] = "docs/examples/library/domain.pddl"
    data.update(changes)
    return data


def from_data(data):
    return scenario_from_dict(data, "test.yaml", ROOT)


def generated_problem(scenario):
    return parse_problem(problem_text(scenario), capabilities(scenario).domain, "generated")


def test_depot_problem_carries_the_objects_facts_and_goals():
    s = from_data(depot_data())
    text = problem_text(s)
    assert "    crate1 crate2 - crate\n" in text
    assert "(:goal (and (crate_on crate1 pack) (crate_on crate2 dock)))" in text
    problem = generated_problem(s)
    assert problem.objects["crate1"] == "crate" and problem.objects["carrier1"] == "carrier"
    assert {("crate_on", "crate1", "bay_a"), ("crate_on", "crate2", "bay_b"),
            ("free", "carrier1"), ("free", "carrier2")} <= problem.init.facts
    # what the tool writes from the map stays as it was
    assert ("parked", "carrier1", "dock") in problem.init.facts
    assert problem.init.fluents[("gap", "dock", "pack")] == 3.5


def test_library_problem_has_function_values_and_robot_and_fact_goals():
    s = load_scenario(os.path.join(EXAMPLES, "library", "scenario.yaml"))
    problem = generated_problem(s)
    assert problem.init.fluents[("weight", "atlas")] == 3.0
    assert problem.init.fluents[("weight", "novel")] == 1.0
    assert "(:goal (and (stands librarian3 desk) (book_in atlas shelf_a) (book_in novel shelf_b)))" \
        in problem_text(s)
    # librarian3 drives only: the generated domain keeps the books from it
    assert ("can_grab", "librarian1") in problem.init.facts
    assert ("can_grab", "librarian3") not in problem.init.facts


def test_example_scenarios_validate():
    for name in ("clinic", "depot", "library"):
        s = load_scenario(os.path.join(EXAMPLES, name, "scenario.yaml"))
        assert s.vocabulary.robot_key == {"clinic": "r", "depot": "bot", "library": "agent"}[name]


@pytest.mark.parametrize("changes, message", [
    ({"init": ["(crate_on crate1 bay_a)", "(crate_on crate2 bay_b)", "(crate_on crate1 bay_a dock)"]},
     "test.yaml: init[2]: predicate 'crate_on' takes 2 arguments, got 3"),
    ({"init": ["(on crate1 bay_a)"]}, "test.yaml: init[0]: unknown predicate 'on'"),
    ({"init": ["(crate_on crat1 bay_a)"]},
     "test.yaml: init[0]: unknown object 'crat1' (did you mean 'crate1'?)"),
    ({"init": ["(crate_on carrier1 bay_a)"]},
     "test.yaml: init[0]: type mismatch: object 'carrier1' is a carrier, but parameter ?c of "
     "'crate_on' needs a crate"),
    ({"init": ["(crate_on crate1 bay_a"]},
     "test.yaml: init[0]: unexpected end of file: the '(' opened here is never closed"),
    ({"init": ["(not (free carrier1))"]},
     "test.yaml: init[0]: expected one atom like '(p a b)', got '(not ...)'"),
    ({"init": ["(parked carrier1 bay_a)"]},
     "test.yaml: init[0]: parked facts are written by the scenario tool (from robots.<name>.start)"),
    ({"init": ["(lane dock pack)"]},
     "test.yaml: init[0]: lane facts are written by the scenario tool (from the world's map)"),
    ({"init": ["(= (gap dock pack) 1)"]},
     "test.yaml: init[0]: gap facts are written by the scenario tool (from the world's map)"),
    ({"init": ["(= (gap dock pack))"]},
     "test.yaml: init[0]: '=' takes a function and a number, got 1 operands"),
    ({"init": ["crate_on crate1 bay_a"]},
     "test.yaml: init[0]: expected a PDDL literal in a string, e.g. \"(at box1 lab)\", got "
     "'crate_on crate1 bay_a'"),
    ({"init": {"crate1": "bay_a"}}, "test.yaml: key 'init': expected a list of PDDL literals"),
    ({"goals": {"facts": ["(crate_on crate1 pack)", "(crate_on crate1)"]}},
     "test.yaml: goals.facts[1]: predicate 'crate_on' takes 2 arguments, got 1"),
    ({"goals": {"facts": ["(not (crate_on crate1 pack))"]}},
     "test.yaml: goals.facts[0]: expected one atom like '(p a b)', got '(not ...)'"),
    ({"goals": {"facts": ["(= (gap dock pack) 1)"]}},
     "test.yaml: goals.facts[0]: expected one atom like '(p a b)', got '(= ...)'"),
    ({"goals": {"facts": ["(crate_on crate1 roof)"]}}, "test.yaml: goals.facts[0]: unknown object 'roof'"),
    ({"goals": {"facts": "(crate_on crate1 pack)"}}, "test.yaml: key 'goals.facts': expected a list"),
    ({"goals": {"items": ["crate1"]}},
     "test.yaml: goals: unknown key(s) items (known: robots, doors, visit, facts)"),
    ({"objects": {"box": ["box1"]}},
     "test.yaml: objects.box[0]: type 'box' of box1 is not a type of domain depot (its types: "
     "carrier, crate, spot)"),
    ({"objects": {"spot": ["shelf9"]}},
     "test.yaml: objects.spot[0]: shelf9 would be one of the waypoints (type spot is a spot); "
     "declare it under waypoints:"),
    ({"objects": {"carrier": ["carrier3"]}},
     "test.yaml: objects.carrier[0]: carrier3 would be one of the robots (type carrier is a "
     "carrier); declare it under robots:"),
    ({"objects": {"crate": ["crate1", "dock"]}},
     "test.yaml: objects.crate[1]: dock clashes with waypoints.dock (objects share one namespace "
     "with the waypoints, robots and doors)"),
    ({"objects": {"crate": ["carrier2"]}}, "test.yaml: objects.crate[0]: carrier2 clashes with robots.carrier2"),
    ({"objects": {"crate": ["crate1", "crate1"]}},
     "test.yaml: objects.crate[1]: crate1 is declared twice (also a crate)"),
    ({"objects": {"crate": ["Crate1"]}},
     "test.yaml: objects.crate[0]: 'Crate1' is not a lower-case PDDL name"),
    ({"objects": {"crate": "crate1"}},
     "test.yaml: objects.crate: expected a non-empty list of object names, got 'crate1'"),
    ({"objects": ["crate1 - crate"]},
     "test.yaml: key 'objects': expected a mapping type: [names], e.g. {item: [box1, box2]}"),
])
def test_bad_objects_facts_and_goals_are_refused_naming_the_key(changes, message):
    with pytest.raises(ScenarioError) as e:
        from_data(depot_data(**changes))
    assert message in str(e.value)


def test_a_function_value_set_twice_is_refused():
    data = library_data()
    data["init"] = data["init"] + ["(= (weight atlas) 2)"]
    with pytest.raises(ScenarioError) as e:
        from_data(data)
    assert "test.yaml: init[7]: the value of weight atlas is set twice" in str(e.value)


def test_a_goal_of_facts_alone_is_a_goal_and_robot_goals_still_work_alone():
    assert from_data(depot_data()).goals.fact_atoms == [("crate_on", "crate1", "pack"),
                                                        ("crate_on", "crate2", "dock")]
    only_robots = from_data(depot_data(goals={"robots": {"carrier1": "bay_a"}}))
    assert "(:goal (and (parked carrier1 bay_a)))" in problem_text(only_robots)
    with pytest.raises(ScenarioError, match="goals: empty"):
        from_data(depot_data(goals={"facts": []}))


def test_round_trip_keeps_objects_init_and_goal_facts():
    s = from_data(depot_data(goals={"robots": {"carrier1": "bay_a"},
                                    "facts": ["(crate_on crate1 pack)"]}))
    data = yaml.safe_load(yaml.safe_dump(scenario_to_dict(s)))
    assert data["objects"] == {"crate": ["crate1", "crate2"]}
    assert data["init"] == depot_data()["init"]
    assert data["goals"] == {"robots": {"carrier1": "bay_a"}, "facts": ["(crate_on crate1 pack)"]}
    again = scenario_from_dict(data, "again.yaml", ROOT)
    assert problem_text(again).split("\n", 1)[1] == problem_text(s).split("\n", 1)[1]


def test_bad_facts_leave_no_generated_files(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    data = depot_data(init=["(crate_on crate1 bay_a bay_b)"])
    data["world"] = os.path.join(EXAMPLES, "depot", "world.yaml")
    data["domain"] = os.path.join(EXAMPLES, "depot", "domain.pddl")
    bad.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert cli(["generate", str(bad), "--out", str(out)]) == 2
    assert "init[0]: predicate 'crate_on' takes 2 arguments, got 3" in capsys.readouterr().err
    assert not out.exists()


def test_domain_constants_may_be_named_in_facts_but_not_redeclared(tmp_path):
    text = open(os.path.join(EXAMPLES, "depot", "domain.pddl")).read().replace(
        "(:types spot carrier crate)", "(:types spot carrier crate)\n  (:constants crate0 - crate)")
    domain = tmp_path / "domain.pddl"
    domain.write_text(text)
    load_domain(str(domain))
    s = from_data(depot_data(domain=str(domain), init=["(crate_on crate0 bay_a)", "(free carrier1)"],
                             goals={"facts": ["(crate_on crate0 pack)"]}))
    assert ("crate_on", "crate0", "bay_a") in generated_problem(s).init.facts
    with pytest.raises(ScenarioError, match=r"objects.crate\[0\]: crate0 is a constant of domain depot"):
        from_data(depot_data(domain=str(domain), objects={"crate": ["crate0"]}))


def test_cli_validate_counts_what_is_the_scenarios_own(capsys):
    assert cli(["validate", os.path.join(EXAMPLES, "depot", "scenario.yaml")]) == 0
    assert "  of its own: 2 objects (crate), 4 init facts and values, 2 goal facts\n" in capsys.readouterr().out
