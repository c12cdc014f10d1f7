"""Planning by decomposition (planning/decompose.py): which problems split, how goals go to
robots, the merged plan, and the fallback when the merge is invalid."""
import importlib.util
from pathlib import Path
from typing import List, Tuple

import pytest

from rosplan_multirobot.pddl import (
    Domain,
    PlanStep,
    Problem,
    load_domain,
    parse_domain,
    parse_problem,
    validate_plan,
)
from rosplan_multirobot.planning import plan_problem
from rosplan_multirobot.planning.bounds import makespan_lower_bound
from rosplan_multirobot.planning.commands import planner_names
from rosplan_multirobot.planning.decompose import (
    DECOMPOSE,
    GroupPlan,
    Subproblem,
    Travel,
    allocate,
    find_split,
    merge_steps,
    plan_decomposed,
    plan_text,
)
from rosplan_multirobot.planning.readers import read_plan_output

ROOT = Path(__file__).resolve().parents[2]
DOORS = str(ROOT / "domains" / "doors" / "domain.pddl")

# two robots at opposite ends of a corridor, two stations near each (distances in metres; the
# drive takes 10 s whatever the distance)
FOUR_STATIONS = """
(define (problem four_stations) (:domain turtlebot_doors)
  (:objects west east w1 w2 e1 e2 - waypoint robot1 robot2 - robot)
  (:init (robot_at robot1 west) (robot_at robot2 east)
         %s)
  (:goal (and (visited w1) (visited w2) (visited e1) (visited e2))))
"""
POSITIONS = {"west": 0.0, "w1": 1.0, "w2": 2.0, "e1": 8.0, "e2": 9.0, "east": 10.0}


def all_pairs(positions=POSITIONS) -> str:
    return " ".join("(connected %s %s) (= (distance %s %s) %g)" % (a, b, a, b, abs(pa - pb))
                    for a, pa in positions.items() for b, pb in positions.items() if a != b)


def doors() -> Domain:
    return load_domain(DOORS)


def four_stations() -> Tuple[Domain, Problem]:
    domain = doors()
    return domain, parse_problem(FOUR_STATIONS % all_pairs(), domain)


def test_stations_any_robot_may_visit_split_into_one_group_each() -> None:
    domain, problem = four_stations()
    split, why = find_split(domain, problem)
    assert why == "" and split is not None
    assert split.robots == ("robot1", "robot2")
    assert dict(split.start) == {"robot1": "west", "robot2": "east"}
    assert sorted(g.goals for g in split.groups) == [
        (("visited", "e1"),), (("visited", "e2"),), (("visited", "w1"),), (("visited", "w2"),)]
    assert all(g.robot == "" for g in split.groups) and split.coupled == ()


def test_the_split_reads_the_users_own_names_through_the_vocabulary() -> None:
    domain = parse_domain("""
(define (domain bots) (:requirements :strips :typing :durative-actions)
  (:types spot bot)
  (:predicates (loc ?r - bot ?s - spot) (link ?a ?b - spot) (seen ?s - spot))
  (:durative-action move :parameters (?r - bot ?a ?b - spot) :duration (= ?duration 4)
    :condition (and (at start (loc ?r ?a)) (over all (link ?a ?b)))
    :effect (and (at start (not (loc ?r ?a))) (at end (loc ?r ?b)) (at end (seen ?b)))))
""")
    problem = parse_problem("""
(define (problem p) (:domain bots)
  (:objects s0 s1 s2 - spot b1 b2 - bot)
  (:init (loc b1 s0) (loc b2 s0) (link s0 s1) (link s0 s2))
  (:goal (and (seen s1) (seen s2) (loc b2 s0))))
""", domain)
    split, why = find_split(domain, problem)
    assert why == "" and split is not None
    assert split.robots == ("b1", "b2") and split.vocabulary.drive == "move"
    pinned = [g for g in split.groups if g.robot]
    assert [(g.robot, g.goals) for g in pinned] == [("b2", (("loc", "b2", "s0"),))]


def test_a_problem_without_robots_does_not_split() -> None:
    domain = load_domain(str(ROOT / "domains" / "blocks2" / "domain.pddl"))
    problem = parse_problem((ROOT / "domains" / "blocks2" / "problem.pddl").read_text(), domain)
    split, why = find_split(domain, problem)
    assert split is None and why == "no object of a robot type the domain's drive moves"


def test_door_goals_are_coupled_and_sim1_does_not_split() -> None:
    domain = doors()
    problem = parse_problem((ROOT / "domains" / "doors" / "sim1.pddl").read_text(), domain)
    split, why = find_split(domain, problem)
    assert split is None
    assert why == "every goal is coupled (doors, two robots or unreachable places)"


# robot1 and robot2 by door d (switch at sw, it joins hall and room), robot3 far away; the
# station in the room is behind the closed door
BEHIND_A_DOOR = """
(define (problem behind_a_door) (:domain turtlebot_doors)
  (:objects dock1 dock2 dock3 sw hall room s1 s2 - waypoint robot1 robot2 robot3 - robot d - door)
  (:init (robot_at robot1 dock1) (robot_at robot2 dock2) (robot_at robot3 dock3)
         (close d) (unlock d sw hall room) (lock d sw hall room)
         %s)
  (:goal (and (visited room) (close d) (visited s1) (visited s2))))
"""


def behind_a_door() -> Tuple[Domain, Problem]:
    hall = {"dock1": 0.0, "dock2": 1.0, "sw": 2.0, "hall": 3.0, "s1": 20.0, "s2": 21.0,
            "dock3": 22.0}
    domain = doors()
    return domain, parse_problem(BEHIND_A_DOOR % all_pairs(hall), domain)


def test_a_place_behind_a_door_and_the_door_goal_go_to_the_robots_nearest_the_door() -> None:
    domain, problem = behind_a_door()
    split, _why = find_split(domain, problem)
    assert split is not None
    assert set(split.coupled) == {("visited", "room"), ("close", "d")}
    assert [g.goals for g in split.groups] == [(("visited", "s1"),), (("visited", "s2"),)]
    allocation = allocate(split, Travel(domain, problem, split.vocabulary))
    assert allocation.coupled_robots == ("robot2", "robot1")      # nearest sw, then hall
    # robot3 (at 22 m) takes s2 (21 m) first, then s1 (20 m)
    assert {r: [g.goals for g in gs] for r, gs in allocation.per_robot.items()} == {
        "robot3": [(("visited", "s2"),), (("visited", "s1"),)]}


def test_allocation_gives_each_robot_the_stations_nearest_it() -> None:
    domain, problem = four_stations()
    split, _why = find_split(domain, problem)
    assert split is not None
    allocation = allocate(split, Travel(domain, problem, split.vocabulary))
    places = {robot: sorted(p for g in groups for p in g.places)
              for robot, groups in allocation.per_robot.items()}
    assert places == {"robot1": ["w1", "w2"], "robot2": ["e1", "e2"]}
    assert allocation.estimate == 20.0 and allocation.coupled_robots == ()


def test_allocation_balances_stations_that_are_all_near_one_robot() -> None:
    near_west = {"west": 0.0, "w1": 1.0, "w2": 2.0, "e1": 3.0, "e2": 4.0, "east": 10.0}
    domain = doors()
    problem = parse_problem(FOUR_STATIONS % all_pairs(near_west), domain)
    split, _why = find_split(domain, problem)
    assert split is not None
    allocation = allocate(split, Travel(domain, problem, split.vocabulary))
    counts = {robot: len(groups) for robot, groups in allocation.per_robot.items()}
    # the bound: 4 stations, 2 robots, 10 s legs -> 20 s; a robot taking 3 would need 30
    assert counts == {"robot1": 2, "robot2": 2}
    assert allocation.estimate == makespan_lower_bound(domain, problem).value == 20.0


def test_the_merge_runs_the_plans_side_by_side_in_start_order() -> None:
    first = [PlanStep(0.0, "goto_waypoint", ("robot1", "west", "w1"), 10.0),
             PlanStep(10.001, "goto_waypoint", ("robot1", "w1", "w2"), 10.0)]
    second = [PlanStep(0.0, "goto_waypoint", ("robot2", "east", "e1"), 10.0),
              PlanStep(5.0, "goto_waypoint", ("robot2", "e1", "e2"), 10.0)]
    merged = merge_steps([first, second])
    assert [(s.start, s.args[0]) for s in merged] == [
        (0.0, "robot1"), (0.0, "robot2"), (5.0, "robot2"), (10.001, "robot1")]
    lines = read_plan_output(plan_text(merged, "decomposed: 2 groups"), "auto")
    assert [(line.start, line.args) for line in lines] == [
        (s.start, s.args) for s in merged]


def fake_planner(plans: dict):
    """A plan_group that answers each robot's part with a hand-written plan (no planner)."""
    seen: List[Subproblem] = []

    def plan_group(part: Subproblem, sub: Problem, path: str, plan_file: str) -> GroupPlan:
        seen.append(part)
        return GroupPlan(True, plans[part.robots[0]], command="fake")
    return plan_group, seen


def test_decomposed_plans_merge_into_a_valid_plan_of_the_whole_problem(tmp_path: Path) -> None:
    domain, problem = four_stations()
    plan_group, seen = fake_planner({
        "robot1": [PlanStep(0.0, "goto_waypoint", ("robot1", "west", "w1"), 10.0),
                   PlanStep(10.001, "goto_waypoint", ("robot1", "w1", "w2"), 10.0)],
        "robot2": [PlanStep(0.0, "goto_waypoint", ("robot2", "east", "e1"), 10.0),
                   PlanStep(10.001, "goto_waypoint", ("robot2", "e1", "e2"), 10.0)]})
    outcome = plan_decomposed(domain, problem, plan_group, str(tmp_path))
    assert outcome.ok, outcome.reason
    assert sorted(part.robots for part in seen) == [("robot1",), ("robot2",)]
    # a robot's part holds its own robot, places and their facts, not the other robot's
    robot1 = next(part for part in seen if part.robots == ("robot1",))
    sub = parse_problem(robot1.text, domain)
    assert set(sub.objects) == {"robot1", "west", "w1", "w2"}
    assert ("robot_at", "robot2", "east") not in sub.init.facts
    assert sub.init.fluents[("distance", "west", "w1")] == 1.0
    assert len(outcome.steps) == 4 and validate_plan(domain, problem, outcome.steps).ok
    assert outcome.summary == "decomposed: 2 groups for 2 robots, planned by fake 2"


# a corridor only one robot may drive at a time: a coupling the split cannot see
ONE_CORRIDOR = """
(define (domain corridor) (:requirements :strips :typing :durative-actions)
  (:types waypoint robot)
  (:predicates (robot_at ?v - robot ?wp - waypoint) (connected ?a ?b - waypoint)
               (visited ?wp - waypoint) (corridor_free))
  (:durative-action goto_waypoint :parameters (?v - robot ?from ?to - waypoint)
    :duration (= ?duration 10)
    :condition (and (at start (robot_at ?v ?from)) (at start (corridor_free))
                    (over all (connected ?from ?to)))
    :effect (and (at start (not (robot_at ?v ?from))) (at start (not (corridor_free)))
                 (at end (corridor_free)) (at end (robot_at ?v ?to)) (at end (visited ?to)))))
"""
CORRIDOR_PROBLEM = """
(define (problem two_in_a_corridor) (:domain corridor)
  (:objects a b s1 s2 - waypoint robot1 robot2 - robot)
  (:init (robot_at robot1 a) (robot_at robot2 b) (corridor_free)
         (connected a s1) (connected b s2) (connected a s2) (connected b s1))
  (:goal (and (visited s1) (visited s2))))
"""


def test_an_interaction_the_split_missed_makes_the_merge_invalid(tmp_path: Path) -> None:
    domain = parse_domain(ONE_CORRIDOR)
    problem = parse_problem(CORRIDOR_PROBLEM, domain)
    plan_group, _seen = fake_planner({
        "robot1": [PlanStep(0.0, "goto_waypoint", ("robot1", "a", "s1"), 10.0)],
        "robot2": [PlanStep(0.0, "goto_waypoint", ("robot2", "b", "s2"), 10.0)]})
    outcome = plan_decomposed(domain, problem, plan_group, str(tmp_path))
    assert not outcome.ok and outcome.steps == []
    assert outcome.reason.startswith("invalid for the whole problem: mutex at t=0")
    assert "merged plan refused" in outcome.summary


def test_the_planner_falls_back_to_the_portfolio_when_the_merge_is_invalid(tmp_path: Path) -> None:
    domain = parse_domain(ONE_CORRIDOR)
    path = tmp_path / "corridor.pddl"
    path.write_text(CORRIDOR_PROBLEM)
    domain_path = tmp_path / "corridor_domain.pddl"
    domain_path.write_text(ONE_CORRIDOR)
    problem = parse_problem(CORRIDOR_PROBLEM, domain)
    result = plan_problem(domain, problem, str(domain_path), str(path), DECOMPOSE, 60,
                          str(tmp_path))
    assert result.ok and not result.decomposed
    assert result.chosen in ("kairos_first", "lpg_bounded")
    assert result.note.startswith("planned by the portfolio after decomposition failed: "
                                  "invalid for the whole problem: mutex at t=0")
    assert validate_plan(domain, problem, result.steps).ok
    # the robots take turns in the corridor
    assert result.makespan >= 20.0
    assert list(tmp_path.glob("decompose_*")) == []        # its working files are gone


def warehouse(robots: int) -> Tuple[Domain, Problem, str]:
    spec = importlib.util.spec_from_file_location(
        "warehouse_generate", ROOT / "domains" / "warehouse" / "generate.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    domain = doors()
    return domain, parse_problem(module.warehouse_problem(robots), domain), module


def test_a_warehouse_is_planned_robot_by_robot_at_the_bound(tmp_path: Path) -> None:
    domain, problem, _module = warehouse(8)
    path = tmp_path / "warehouse_8.pddl"
    path.write_text(_module.warehouse_problem(8))
    result = plan_problem(domain, problem, DOORS, str(path), DECOMPOSE, 60, str(tmp_path))
    assert result.ok and result.decomposed, result.reason
    assert result.path == "decomposed: 8 groups for 8 robots, planned by kairos_first 8"
    assert result.lower_bound is not None and result.lower_bound.value == 20.0
    assert result.lower_bound.reached(result.makespan)
    assert validate_plan(domain, problem, result.steps, epsilon=0.001).ok
    assert result.portfolio_summary.startswith("decomposed: 8 groups")
    assert result.note == ""


@pytest.mark.parametrize("folder,name", [("blocks2", "problem.pddl"), ("doors", "sim1.pddl")])
def test_what_does_not_split_is_planned_by_the_portfolio(folder: str, name: str,
                                                         tmp_path: Path) -> None:
    domain_path = str(ROOT / "domains" / folder / "domain.pddl")
    problem_path = str(ROOT / "domains" / folder / name)
    domain = load_domain(domain_path)
    problem = parse_problem(Path(problem_path).read_text(), domain)
    result = plan_problem(domain, problem, domain_path, problem_path, DECOMPOSE, 60,
                          str(tmp_path))
    assert result.ok and not result.decomposed and result.note == ""
    assert result.path.startswith("portfolio member ")
    assert result.decomposition.startswith("not decomposed: ")


def test_decompose_is_a_name_the_planner_interface_accepts() -> None:
    assert DECOMPOSE == "decompose" and DECOMPOSE in planner_names()


def test_the_door_part_is_planned_with_the_door_and_the_rest_robot_by_robot(tmp_path: Path) -> None:
    domain, problem = behind_a_door()
    path = tmp_path / "behind_a_door.pddl"
    hall = {"dock1": 0.0, "dock2": 1.0, "sw": 2.0, "hall": 3.0, "s1": 20.0, "s2": 21.0,
            "dock3": 22.0}
    path.write_text(BEHIND_A_DOOR % all_pairs(hall))
    result = plan_problem(domain, problem, DOORS, str(path), DECOMPOSE, 60, str(tmp_path))
    assert result.ok and result.decomposed, result.reason
    assert result.path.startswith("decomposed: 2 groups for 3 robots (one coupled group of 2 "
                                  "robots), planned by ")
    assert validate_plan(domain, problem, result.steps).ok
    doors_used = {s.args[0] for s in result.steps if s.name in ("open_door", "close_door")}
    assert doors_used <= {"robot1", "robot2"}
    assert {s.args[0] for s in result.steps if s.args[2] in ("s1", "s2")} == {"robot3"}


CARRY = """
(define (domain carry) (:requirements :strips :typing :durative-actions)
  (:types waypoint robot item)
  (:predicates (robot_at ?v - robot ?wp - waypoint) (connected ?a ?b - waypoint)
               (item_at ?i - item ?wp - waypoint) (holding ?v - robot ?i - item)
               (free ?v - robot))
  (:durative-action goto_waypoint :parameters (?v - robot ?from ?to - waypoint)
    :duration (= ?duration 10)
    :condition (and (at start (robot_at ?v ?from)) (over all (connected ?from ?to)))
    :effect (and (at start (not (robot_at ?v ?from))) (at end (robot_at ?v ?to))))
  (:durative-action pick :parameters (?v - robot ?i - item ?wp - waypoint)
    :duration (= ?duration 2)
    :condition (and (at start (item_at ?i ?wp)) (at start (free ?v)) (over all (robot_at ?v ?wp)))
    :effect (and (at start (not (item_at ?i ?wp))) (at start (not (free ?v)))
                 (at end (holding ?v ?i))))
  (:durative-action drop :parameters (?v - robot ?i - item ?wp - waypoint)
    :duration (= ?duration 2)
    :condition (and (at start (holding ?v ?i)) (over all (robot_at ?v ?wp)))
    :effect (and (at start (not (holding ?v ?i))) (at end (item_at ?i ?wp)) (at end (free ?v)))))
"""
CARRY_PROBLEM = """
(define (problem two_boxes) (:domain carry)
  (:objects dock1 dock2 shelf1 shelf2 bay1 bay2 - waypoint robot1 robot2 - robot box1 box2 - item)
  (:init (robot_at robot1 dock1) (robot_at robot2 dock2) (free robot1) (free robot2)
         (item_at box1 shelf1) (item_at box2 shelf2) %s)
  (:goal (and (item_at box1 bay1) (item_at box2 bay2))))
"""


def test_an_item_to_carry_is_one_group_from_where_it_lies_to_where_it_goes(tmp_path: Path) -> None:
    domain = parse_domain(CARRY)
    places = {"dock1": 0.0, "shelf1": 1.0, "bay1": 2.0, "dock2": 10.0, "shelf2": 11.0,
              "bay2": 12.0}
    connections = " ".join("(connected %s %s)" % (a, b) for a in places for b in places if a != b)
    text = CARRY_PROBLEM % connections
    problem = parse_problem(text, domain)
    split, _why = find_split(domain, problem)
    assert split is not None
    assert sorted((g.places, g.objects) for g in split.groups) == [
        (("shelf1", "bay1"), frozenset({"box1"})), (("shelf2", "bay2"), frozenset({"box2"}))]
    domain_path, path = tmp_path / "carry.pddl", tmp_path / "two_boxes.pddl"
    domain_path.write_text(CARRY)
    path.write_text(text)
    result = plan_problem(domain, problem, str(domain_path), str(path), DECOMPOSE, 60,
                          str(tmp_path))
    assert result.ok and result.decomposed, result.reason
    assert result.path.startswith("decomposed: 2 groups for 2 robots")
    assert validate_plan(domain, problem, result.steps).ok
    carried = {(s.args[0], s.args[1]) for s in result.steps if s.name == "pick"}
    assert len(carried) == 2 and {box for _robot, box in carried} == {"box1", "box2"}


def test_a_warehouse_with_a_dock_door_plans_the_bay_in_the_coupled_part(tmp_path: Path) -> None:
    domain, _problem, module = warehouse(8)
    assert module.warehouse_problem(8, doors=0) == module.warehouse_problem(8)
    assert module.dock_doors(8, 1) == [("dockdoor1", "dock1", "bay1")]
    text = module.warehouse_problem(8, doors=1)
    problem = parse_problem(text, domain)
    path = tmp_path / "warehouse_8_doors1.pddl"
    path.write_text(text)
    result = plan_problem(domain, problem, DOORS, str(path), DECOMPOSE, 60, str(tmp_path))
    assert result.ok and result.decomposed, result.reason
    # the robot at the door's dock opens it and drives to the bay; 17 visits for 8 robots
    assert result.path.startswith("decomposed: 8 groups for 8 robots (one coupled group of 1 "
                                  "robot)")
    opened = [s for s in result.steps if s.name == "open_door"]
    assert [(s.args[0], s.args[1]) for s in opened] == [("robot1", "dockdoor1")]
    assert result.lower_bound is not None and result.lower_bound.value == 30.0
    assert result.lower_bound.reached(result.makespan)
    assert validate_plan(domain, problem, result.steps).ok
