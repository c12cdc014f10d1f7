"""The PDDL model's class shapes and enums: look-alike classes are siblings (a disjunction is never
taken for a conjunction, a delete never for an add), time specifiers and metric directions are
enums that still compare equal to their PDDL text."""
import pytest

from rosplan_multirobot.pddl import GroundActionError, State, ground_action, parse_domain, parse_problem
from rosplan_multirobot.pddl.model import (
    Add,
    And,
    AssignOp,
    Atom,
    AtomEffect,
    Delete,
    Junction,
    NumericEffect,
    Optimization,
    Or,
    When,
)

DOMAIN = """
(define (domain toggle)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions :fluents)
  (:types lamp)
  (:predicates (on ?l - lamp) (checked ?l - lamp))
  (:functions (switches ?l - lamp))
  (:action flip
    :parameters (?l - lamp)
    :precondition (or (on ?l) (not (on ?l)))
    :effect (and (not (on ?l)) (on ?l) (checked ?l) (increase (switches ?l) 1))))
"""
PROBLEM = """
(define (problem two) (:domain toggle)
  (:objects a b - lamp)
  (:init (= (switches a) 0))
  (:goal (or (on a) (on b)))
  (:metric minimize (switches a)))
"""


def test_disjunction_and_delete_are_not_their_look_alikes() -> None:
    atom = Atom("on", ["a"])
    assert not isinstance(Or([atom]), And) and not isinstance(And([atom]), Or)
    assert isinstance(Or([atom]), Junction) and isinstance(And([atom]), Junction)
    assert not isinstance(Delete(atom), Add) and not isinstance(Add(atom), Delete)
    assert Delete(atom).literal() == (False, ("on", "a")) and Add(atom).literal() == (True, ("on", "a"))
    assert isinstance(Delete(atom).ground({}), Delete) and isinstance(Add(atom).ground({}), Add)
    assert isinstance(Delete(atom), AtomEffect)


def test_an_action_that_deletes_and_adds_an_atom_leaves_it_true() -> None:
    dom = parse_domain(DOMAIN)
    prob = parse_problem(PROBLEM, dom)
    flip = ground_action(dom, prob, "flip", ["a"])
    assert isinstance(dom.actions["flip"].conditions[When.AT_START], Or)
    assert flip.effect_literals("at_start") == {(False, ("on", "a")), (True, ("on", "a")),
                                                (True, ("checked", "a"))}
    state = prob.init.copy()
    flip.apply(When.AT_START, state)
    assert state.facts == {("on", "a"), ("checked", "a")}
    assert state.fluents[("switches", "a")] == 1.0
    assert flip.additive_fluents("at_start") == {("switches", "a")}
    (effect,) = [e for e in flip.effects[When.AT_START] if isinstance(e, NumericEffect)]
    assert effect.op is AssignOp.INCREASE


def test_time_specifiers_are_enums_that_accept_their_text() -> None:
    dom = parse_domain(DOMAIN)
    prob = parse_problem(PROBLEM, dom)
    flip = ground_action(dom, prob, "flip", ["b"])
    assert set(dom.actions["flip"].conditions) == {When.AT_START}
    assert flip.holds("at_start", State()) and flip.holds(When.AT_START, State())
    with pytest.raises(GroundActionError, match="unknown time specifier 'at_middle'"):
        flip.holds("at_middle", State())
    with pytest.raises(GroundActionError, match="expected one of at_start, at_end"):
        flip.apply("over_all", State())


def test_the_metric_direction_is_an_optimization() -> None:
    prob = parse_problem(PROBLEM, parse_domain(DOMAIN))
    assert prob.metric is not None
    assert prob.metric[0] is Optimization.MINIMIZE and prob.metric == ("minimize", "(switches a)")
    assert not prob.goal.holds(prob.init) and prob.goal.holds(State({("on", "b")}))
