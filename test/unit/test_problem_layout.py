"""The generated problem in the layout of ROSPlan master's PDDLProblemGenerator, with facts in the
order the knowledge base added them (upstream's ProblemInterfaceTests compare the text byte for
byte): the problem file's order survives the parse, the knowledge base keeps it and appends what
is added, the problem interface's snapshot and writer keep it, and the text parses back."""
import pytest

from rosplan_multirobot.knowledge import KnowledgeBase, Update
from rosplan_multirobot.pddl import parse_domain, parse_problem, write_problem_as_rosplan

pytest.importorskip("rosplan_knowledge_msgs.srv", reason="generated messages need `make build`")

from test_kb_client import FakeServices  # noqa: E402

from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient  # noqa: E402
from rosplan_multirobot.ros.adapters.kb_snapshot import snapshot  # noqa: E402

DOMAIN = """(define (domain courier)
  (:requirements :strips :typing)
  (:types site carrier - object van bike - carrier parcel - object)
  (:predicates (at ?x - object ?s - site) (road ?a ?b - site) (holding ?c - carrier ?p - parcel)
               (empty ?c - carrier))
  (:action move :parameters (?c - carrier ?a ?b - site)
    :precondition (and (at ?c ?a) (road ?a ?b)) :effect (and (not (at ?c ?a)) (at ?c ?b))))"""

PROBLEM = """(define (problem task) (:domain courier)
  (:objects north south depot - site v1 - van b1 - bike p2 p1 - parcel)
  (:init (at v1 depot) (at p2 north) (at b1 south) (road south north) (road depot south)
         (at p1 depot) (road depot south))
  (:goal (and (at p1 north) (at p2 south))))"""

# what master's generator writes for this knowledge: types in declaration order, each type's
# objects as declared, predicates by name with each one's facts in the order added, a blank line
# after every predicate (here 'empty' and 'holding' have none), the goal one literal a line
EXPECTED = """(define (problem task)
(:domain courier)
(:objects
    north south depot - site
    v1 - van
    b1 - bike
    p2 p1 - parcel
)
(:init
    (at v1 depot)
    (at p2 north)
    (at b1 south)
    (at p1 depot)



    (road south north)
    (road depot south)

)
(:goal (and
    (at p1 north)
    (at p2 south)
))
)
"""


def knowledge():
    domain = parse_domain(DOMAIN)
    return domain, KnowledgeBase(domain, parse_problem(PROBLEM, domain))


def test_the_problem_files_order_survives_the_parse_once_per_fact():
    domain = parse_domain(DOMAIN)
    problem = parse_problem(PROBLEM, domain)
    assert problem.init_order == (("at", "v1", "depot"), ("at", "p2", "north"), ("at", "b1", "south"),
                                  ("road", "south", "north"), ("road", "depot", "south"), ("at", "p1", "depot"))
    assert set(problem.init_order) == problem.init.facts


def test_the_knowledge_base_answers_facts_in_the_order_added():
    _, kb = knowledge()
    assert kb.facts("at") == [("at", "v1", "depot"), ("at", "p2", "north"), ("at", "b1", "south"),
                              ("at", "p1", "depot")]
    # a new fact goes last; one already true keeps its place; one removed and added again goes last
    kb.apply_all([Update(op="add_knowledge", kind="fact", name="at", values=[("x", "v1"), ("s", "north")]),
                  Update(op="add_knowledge", kind="fact", name="at", values=[("x", "p2"), ("s", "north")])])
    kb.apply_all([Update(op="remove_knowledge", kind="fact", name="at", values=[("x", "v1"), ("s", "depot")])])
    kb.apply_all([Update(op="add_knowledge", kind="fact", name="at", values=[("x", "v1"), ("s", "depot")])])
    assert kb.facts("at") == [("at", "p2", "north"), ("at", "b1", "south"), ("at", "p1", "depot"),
                              ("at", "v1", "north"), ("at", "v1", "depot")]


def test_the_problem_interface_writes_upstreams_layout_in_the_knowledge_bases_order():
    domain, kb = knowledge()
    client = KnowledgeBaseClient("rosplan_knowledge_base", proxy_factory=FakeServices(kb).proxy)
    stub, objects, state, goals, metric, fact_order = snapshot(client)
    text = write_problem_as_rosplan(stub, "task", objects, state, goals, metric, fact_order)
    assert text == EXPECTED
    back = parse_problem(text, domain)
    assert back.init.facts == kb.current.facts and back.objects == kb.instances
    assert back.goal.literals() == kb.goal().literals()


def test_negative_goals_functions_and_the_metric_are_written_too():
    domain = parse_domain("""(define (domain d) (:requirements :typing :fluents :negative-preconditions)
      (:types t) (:predicates (p ?x - t)) (:functions (cost) (load ?x - t)))""")
    problem = parse_problem("""(define (problem q) (:domain d) (:objects a b - t)
      (:init (p a) (= (load b) 2) (= (load a) 1) (= (cost) 0))
      (:goal (and (p b) (not (p a)))) (:metric minimize (cost)))""", domain)
    kb = KnowledgeBase(domain, problem)
    text = write_problem_as_rosplan(domain, "q", kb.instances, kb.current, kb.goal_literals(),
                                    ("minimize", "(cost)"), kb.facts())
    assert "\n    (= (cost) 0)\n\n    (= (load b) 2)\n    (= (load a) 1)\n\n)\n" in text
    assert "(:goal (and\n    (p b)\n    (not (p a))\n))\n(:metric minimize (cost))\n)\n" in text
    back = parse_problem(text, domain)
    assert back.init == kb.current and back.metric == problem.metric
