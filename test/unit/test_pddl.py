"""Parsing the seed domains into the model, ground actions, evaluation, and write_problem round trips."""
import pytest
from pddl_plans import SEED_PROBLEMS, load

from rosplan_multirobot.pddl import (
    PddlError,
    State,
    ground_action,
    parse_domain,
    parse_problem,
    write_problem,
)


def test_doors_domain_model():
    dom, prob = load("doors", "sim1")
    assert dom.name == "turtlebot_doors"
    assert dom.types == {"waypoint": "object", "robot": "object", "door": "object"}
    assert dom.predicates["unlock"] == [("d", "door"), ("w", "waypoint"), ("from", "waypoint"), ("to", "waypoint")]
    assert dom.actions["goto_waypoint"].parameters == [("v", "robot"), ("from", "waypoint"), ("to", "waypoint")]
    assert dom.actions["goto_waypoint"].durative
    assert prob.objects["b"] == "door" and len(prob.objects) == 15
    assert prob.init.fluents[("distance", "wp0", "wp3")] == 1.581
    assert prob.goal.holds(State({("robot_at", "robot2", "wp10"), ("close", "b")}))
    assert not prob.goal.holds(prob.init)


def test_rover_domain_functions_first_and_duration_in_effect():
    dom, prob = load("rover", "problem")
    assert list(dom.functions)[0] == "battery-amount"
    assert prob.metric == ("minimize", "(total-time)")
    g = ground_action(dom, prob, "recharge", ["rover1", "waypoint1"])
    s = prob.init.copy()
    s.facts.discard(("at", "rover1", "waypoint6"))
    s.facts.add(("at", "rover1", "waypoint1"))
    assert g.duration(s) == pytest.approx(3.0)            # (80 - 50) / 10
    g.apply("at_end", s, 3.0)
    assert s.fluents[("battery-amount", "rover1")] == pytest.approx(80.0)   # += ?duration * rate
    assert g.effect_fluents("at_end") == {("battery-amount", "rover1")}


def test_ground_goto_conditions_effects_and_apply():
    dom, prob = load("doors", "sim1")
    g = ground_action(dom, prob, "GOTO_WAYPOINT", ["ROBOT1", "wp1", "wp3"])
    assert (g.name, g.args, g.durative) == ("goto_waypoint", ("robot1", "wp1", "wp3"), True)
    assert g.duration(prob.init) == 10.0
    s = prob.init.copy()
    assert g.holds("at_start", s) and g.holds("over_all", s) and g.holds("at_end", s)
    assert g.condition_literals("at_start") == {(True, ("robot_at", "robot1", "wp1"))}
    assert g.condition_literals("over_all") == {(True, ("connected", "wp1", "wp3"))}
    assert g.effect_literals("at_start") == {(False, ("robot_at", "robot1", "wp1"))}
    g.apply("at_start", s, 10)
    assert ("robot_at", "robot1", "wp1") not in s.facts
    assert g.unsatisfied("at_start", s) == ["(robot_at robot1 wp1)"]
    g.apply("at_end", s, 10)
    assert {("robot_at", "robot1", "wp3"), ("visited", "wp3")} <= s.facts
    assert s != prob.init and prob.init.copy() == prob.init


def test_delete_then_add_in_one_effect():
    dom = parse_domain("""(define (domain d) (:requirements :strips)
      (:predicates (p ?x))
      (:action flip :parameters (?x) :precondition (p ?x) :effect (and (p ?x) (not (p ?x)))))""")
    prob = parse_problem("(define (problem q) (:domain d) (:objects a) (:init (p a)) (:goal (p a)))", dom)
    g = ground_action(dom, prob, "flip", ["a"])
    s = prob.init.copy()
    g.apply("at_start", s)
    assert ("p", "a") in s.facts          # PDDL 2.1: adds win over deletes
    assert g.holds("over_all", s) and g.duration(s) == 0.0


def test_numeric_effects_read_the_state_before_the_effect():
    dom = parse_domain("""(define (domain n) (:requirements :fluents)
      (:functions (x) (y))
      (:action swap :parameters () :precondition (and (or (> (x) 0) (= (y) 0)) (not (= (x) (y))))
        :effect (and (assign (x) (y)) (assign (y) (x)) )))""")
    prob = parse_problem("(define (problem q) (:domain n) (:init (= (x) 1) (= (y) 2)) (:goal (and)))", dom)
    g = ground_action(dom, prob, "swap", [])
    s = prob.init.copy()
    assert g.holds("at_start", s)
    g.apply("at_start", s)
    assert s.fluents == {("x",): 2.0, ("y",): 1.0}
    assert g.condition_fluents("at_start") == {("x",), ("y",)}


@pytest.mark.parametrize("name,args,message", [
    ("fly", ["robot1"], "unknown action 'fly'"),
    ("goto_waypoint", ["robot1", "wp1"], "takes 3 arguments"),
    ("goto_waypoint", ["robot1", "wp1", "wp99"], "unknown object 'wp99'"),
    ("goto_waypoint", ["wp1", "wp1", "wp3"], "'wp1' is a waypoint, but ?v needs a robot"),
])
def test_ground_action_rejects_bad_requests(name, args, message):
    dom, prob = load("doors", "sim1")
    with pytest.raises(ValueError, match=message.replace("?", r"\?")):
        ground_action(dom, prob, name, args)


def test_type_hierarchy_and_constants():
    dom = parse_domain("""(define (domain h) (:requirements :typing)
      (:types vehicle - object truck car - vehicle place)
      (:constants depot - place)
      (:predicates (at ?v - vehicle ?p - place))
      (:action park :parameters (?t - truck) :precondition (and) :effect (at ?t depot)))""")
    assert dom.is_subtype("truck", "vehicle") and not dom.is_subtype("vehicle", "truck")
    prob = parse_problem("(define (problem q) (:domain h) (:objects t1 - truck) (:init) (:goal (at t1 depot)))", dom)
    assert prob.objects == {"depot": "place", "t1": "truck"}
    s = prob.init.copy()
    ground_action(dom, prob, "park", ["t1"]).apply("at_start", s)
    assert prob.goal.holds(s)
    with pytest.raises(PddlError, match="needs a vehicle"):
        parse_problem("(define (problem q) (:domain h) (:objects p - place) (:init (at p depot)) (:goal (and)))", dom)


@pytest.mark.parametrize("domain,problem", SEED_PROBLEMS)
def test_write_problem_round_trips(domain, problem):
    dom, prob = load(domain, problem)
    text = write_problem(dom, prob.name, prob.objects, prob.init, prob.goal, prob.metric)
    again = parse_problem(text, dom)
    assert again.init == prob.init
    assert again.objects == prob.objects
    assert again.goal.to_pddl() == prob.goal.to_pddl()
    assert again.metric == prob.metric
