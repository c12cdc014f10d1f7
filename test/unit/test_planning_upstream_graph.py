"""Master's EsterelPlan construction (planning/upstream_graph.py): the edges its parser makes on
a driverlog plan (its ParsingInterfaceTests count 21), merging, bounds, ties and durative rules."""
import itertools
import random

import pytest

from rosplan_multirobot.pddl import PlanStep, ground_action, parse_domain, parse_problem
from rosplan_multirobot.pddl.grounding import GroundActionError
from rosplan_multirobot.pddl.model import And, Atom, Not, Or
from rosplan_multirobot.planning import CONDITION, INTERFERENCE, START_END, build_plan_graph
from rosplan_multirobot.planning.upstream_graph import (
    EPSILON_BOUND,
    OPEN_UPPER,
    build_upstream_plan_graph,
    condition_atoms,
    happening_literals,
)

# instantaneous actions, as in master's test domain (the driverlog pattern)
DRIVERLOG = """
(define (domain trucks)
  (:requirements :typing)
  (:types place locatable - object  driver truck item - locatable)
  (:predicates (at ?x - locatable ?p - place) (in ?x - locatable ?t - truck)
               (link ?a ?b - place) (path ?a ?b - place))
  (:action load
    :parameters (?i - item ?t - truck ?p - place)
    :precondition (and (at ?t ?p) (at ?i ?p))
    :effect (and (not (at ?i ?p)) (in ?i ?t)))
  (:action unload
    :parameters (?i - item ?t - truck ?p - place)
    :precondition (and (at ?t ?p) (in ?i ?t))
    :effect (and (not (in ?i ?t)) (at ?i ?p)))
  (:action board
    :parameters (?d - driver ?t - truck ?p - place)
    :precondition (and (at ?t ?p) (at ?d ?p))
    :effect (and (not (at ?d ?p)) (in ?d ?t)))
  (:action drive
    :parameters (?t - truck ?from ?to - place ?d - driver)
    :precondition (and (at ?t ?from) (in ?d ?t) (link ?from ?to))
    :effect (and (not (at ?t ?from)) (at ?t ?to)))
  (:action walk
    :parameters (?d - driver ?from ?to - place)
    :precondition (and (at ?d ?from) (path ?from ?to))
    :effect (and (not (at ?d ?from)) (at ?d ?to))))
"""
DRIVERLOG_PROBLEM = """
(define (problem parcel) (:domain trucks)
  (:objects bob - driver  van - truck  box - item  home shop town dest - place)
  (:init (at bob home) (at van shop) (at box shop) (path home shop) (link shop town) (link town dest))
  (:goal (at box dest)))
"""
# every action 0.001 long, each start at the end of what it needs (master's test plan's shape)
DRIVERLOG_PLAN = [
    PlanStep(0.0, "load", ("box", "van", "shop"), 0.001),
    PlanStep(0.0, "walk", ("bob", "home", "shop"), 0.001),
    PlanStep(0.001, "board", ("bob", "van", "shop"), 0.001),
    PlanStep(0.002, "drive", ("van", "shop", "town", "bob"), 0.001),
    PlanStep(0.003, "drive", ("van", "town", "dest", "bob"), 0.001),
    PlanStep(0.004, "unload", ("box", "van", "dest"), 0.001),
]

DURATIVE = """
(define (domain rooms)
  (:requirements :durative-actions :typing)
  (:types robot room)
  (:predicates (in ?r - robot ?x - room) (open ?x - room) (busy ?r - robot))
  (:durative-action work
    :parameters (?r - robot ?x - room)
    :duration (= ?duration 2)
    :condition (and (at start (in ?r ?x)) (over all (open ?x)) (at end (not (busy ?r))))
    :effect (and (at start (not (in ?r ?x))) (at end (in ?r ?x))))
  (:durative-action close
    :parameters (?r - robot ?x - room)
    :duration (= ?duration 1)
    :condition (at start (busy ?r))
    :effect (at end (not (open ?x))))
  (:durative-action rest
    :parameters (?r - robot)
    :duration (= ?duration 1)
    :condition (at start (busy ?r))
    :effect (at start (not (busy ?r)))))
"""
DURATIVE_PROBLEM = """
(define (problem two) (:domain rooms)
  (:objects a b - robot  lab - room)
  (:init (in a lab) (open lab) (busy a) (busy b))
  (:goal (in a lab)))
"""


def _driverlog():
    domain = parse_domain(DRIVERLOG)
    return domain, parse_problem(DRIVERLOG_PROBLEM, domain)


def _durative():
    domain = parse_domain(DURATIVE)
    return domain, parse_problem(DURATIVE_PROBLEM, domain)


def _triples(graph):
    return [(edge.kind, edge.source, edge.sink) for edge in graph.edges]


def test_the_driverlog_plan_gets_masters_13_nodes_and_21_edges_in_its_order():
    domain, problem = _driverlog()
    graph = build_upstream_plan_graph(domain, problem, DRIVERLOG_PLAN)
    assert [node.name for node in graph.nodes] == ["plan_start"] + [
        "%s_%s" % (step.name, which) for step in DRIVERLOG_PLAN for which in ("start", "end")]
    # walked in time order: 0 1 3 | 2 4 5 | 6 7 | 8 9 | 10 11 | 12; every end node is supported by
    # nothing (instantaneous actions have no end conditions) and so hangs off the plan start
    assert _triples(graph) == [
        (CONDITION, 0, 1), (CONDITION, 0, 3),
        (START_END, 1, 2), (CONDITION, 0, 2), (START_END, 3, 4), (CONDITION, 0, 4),
        (CONDITION, 3, 5),                            # board needs walk's (at bob shop)
        (START_END, 5, 6), (CONDITION, 0, 6),
        (CONDITION, 5, 7), (INTERFERENCE, 1, 7),      # drive moves the van load needed
        (START_END, 7, 8), (CONDITION, 0, 8),
        (CONDITION, 7, 9), (CONDITION, 5, 9),
        (START_END, 9, 10), (CONDITION, 0, 10),
        (CONDITION, 9, 11), (CONDITION, 1, 11),
        (START_END, 11, 12), (CONDITION, 0, 12),
    ]
    assert [edge.edge_id for edge in graph.edges] == list(range(21))
    assert [edge.name for edge in graph.edges[:2]] == ["edge_0", "edge_1"]
    # this project's own graph of the same plan leaves out what master keeps
    assert len(build_plan_graph(domain, problem, DRIVERLOG_PLAN).edges) < 21


def test_bounds_zero_becomes_epsilon_and_an_ordering_is_open_above():
    domain, problem = _driverlog()
    graph = build_upstream_plan_graph(domain, problem, DRIVERLOG_PLAN)
    start_end = [edge for edge in graph.edges if edge.kind == START_END]
    assert {(edge.lower, edge.upper) for edge in start_end} == {(0.001, 0.001)}
    ordering = [edge for edge in graph.edges if edge.kind != START_END]
    assert {(edge.lower, edge.upper) for edge in ordering} == {(EPSILON_BOUND, OPEN_UPPER)}
    steps = [PlanStep(0.0, "walk", ("bob", "home", "shop"), 0.0)]
    zero = build_upstream_plan_graph(domain, problem, steps)
    assert [(e.kind, e.lower, e.upper) for e in zero.edges if e.kind == START_END] == \
        [(START_END, EPSILON_BOUND, EPSILON_BOUND)]


def test_a_second_reason_for_a_pair_merges_into_the_first_edge():
    # board both needs walk's (at bob shop) and deletes it: one edge 3 -> 5, the condition's
    domain, problem = _driverlog()
    graph = build_upstream_plan_graph(domain, problem, DRIVERLOG_PLAN)
    pairs = [(edge.source, edge.sink) for edge in graph.edges]
    assert len(pairs) == len(set(pairs))
    assert [edge.kind for edge in graph.edges if (edge.source, edge.sink) == (3, 5)] == [CONDITION]


def test_an_end_that_undoes_its_own_start_merges_into_the_start_end_edge():
    domain, problem = _durative()
    # work's start deletes (in a lab), its end adds it back: an interference with its own start,
    # merged into the start_end edge (kind and duration bounds kept), and the end, linked so,
    # gets no edge from the plan start; its (not (busy a)) is the initial state's: no edge
    steps = [PlanStep(0.0, "work", ("a", "lab"), 2.0)]
    graph = build_upstream_plan_graph(domain, problem, steps)
    assert [(e.kind, e.source, e.sink, e.lower, e.upper) for e in graph.edges] == [
        (CONDITION, 0, 1, EPSILON_BOUND, OPEN_UPPER), (START_END, 1, 2, 2.0, 2.0)]


def test_negative_conditions_are_supported_by_deletes_and_over_all_protected_from_the_end():
    domain, problem = _durative()
    steps = [
        PlanStep(0.0, "rest", ("a",), 1.0),           # nodes 1, 2: deletes (busy a) at start
        PlanStep(0.5, "work", ("a", "lab"), 2.0),     # nodes 3, 4: its end needs (not (busy a))
        PlanStep(3.0, "close", ("b", "lab"), 1.0),    # nodes 5, 6: its end deletes work's (open lab)
    ]
    graph = build_upstream_plan_graph(domain, problem, steps)
    edges = _triples(graph)
    assert (CONDITION, 1, 4) in edges                 # the latest delete of (busy a) supports it
    # close's end undoes the over-all (open lab) of work, whose end node precedes it
    assert (INTERFERENCE, 4, 6) in edges
    # close's start deletes nothing: it hangs off the plan start, as work's start (whose (in a
    # lab) only the initial state gives)
    assert (CONDITION, 0, 5) in edges and (CONDITION, 0, 3) in edges


def test_times_are_compared_unrounded():
    domain, problem = _driverlog()
    # walk ends at 0.1 + 0.2 (0.30000000000000004), after board's start at 0.3: board's need of
    # (at bob shop) finds walk's start, the only earlier adder, and walk's end follows board's start
    steps = [PlanStep(0.1, "walk", ("bob", "home", "shop"), 0.2),
             PlanStep(0.3, "board", ("bob", "van", "shop"), 0.1)]
    graph = build_upstream_plan_graph(domain, problem, steps)
    order = [node.node_id for node in sorted(graph.nodes, key=lambda node: node.time)]
    assert order == [0, 1, 3, 2, 4]
    assert (CONDITION, 1, 3) in _triples(graph)


def test_condition_atoms_read_conjunctions_and_negations_only():
    p, q, r = Atom("p", ()), Atom("q", ("x",)), Atom("r", ())
    assert condition_atoms(And([p, Not(q), Or([r])])) == ([("p",)], [("q", "x")])
    # a negated conjunction flips every atom in it, as master's operator visitor does
    assert condition_atoms(Not(And([p, Not(r)]))) == ([("r",)], [("p",)])


def test_a_step_that_does_not_fit_the_domain_names_the_action():
    domain, problem = _driverlog()
    with pytest.raises(GroundActionError, match="fly"):
        build_upstream_plan_graph(domain, problem, [PlanStep(0.0, "fly", ("van",), 1.0)])


def test_the_empty_plan_is_the_plan_start_alone():
    domain, problem = _driverlog()
    graph = build_upstream_plan_graph(domain, problem, [])
    assert [node.name for node in graph.nodes] == ["plan_start"] and graph.edges == []


def _master_reference(domain, problem, steps):
    """Master's createGraph loop as written (every earlier node scanned per node and per
    condition): (kind, source, sink, lower, upper) in creation order."""
    literals = {0: None}
    times = {0: 0.0}
    for index, step in enumerate(steps):
        start, end = happening_literals(ground_action(domain, problem, step.name, step.args))
        literals[2 * index + 1], literals[2 * index + 2] = start, end
        times[2 * index + 1], times[2 * index + 2] = step.start, step.start + step.duration
    order = sorted(times, key=lambda node_id: times[node_id])
    made = []

    def make(kind, source, sink, lower=0.0, upper=OPEN_UPPER):
        lower, upper = lower or EPSILON_BOUND, upper or EPSILON_BOUND
        for edge in made:
            if edge[1:3] == [source, sink]:
                edge[3], edge[4] = max(edge[3], lower), min(edge[4], upper)
                return
        made.append([kind, source, sink, lower, upper])

    for position, node_id in enumerate(order):
        if node_id == 0:
            continue
        here, earlier = literals[node_id], order[:position][::-1]
        if node_id % 2 == 0:
            duration = steps[node_id // 2 - 1].duration
            make(START_END, node_id - 1, node_id, duration, duration)
        linked = False
        for positive, atoms in ((True, here.needs_true), (False, here.needs_false)):
            for atom in atoms:
                for source in earlier:
                    if source and atom in (literals[source].adds if positive else literals[source].deletes):
                        make(CONDITION, source, node_id)
                        linked = True
                        break
        for source in earlier:
            before = literals[source]
            if source and (here.undoes(before.protected_true, before.protected_false)
                           or here.undoes(before.adds, before.deletes)):
                make(INTERFERENCE, source, node_id)
                linked = True
        if not linked:
            make(CONDITION, 0, node_id)
    return [tuple(edge) for edge in made]


def _random_plan(domain, problem, rng, size):
    grounded = []
    for name, action in sorted(domain.actions.items()):
        pools = [[o for o, t in sorted(problem.objects.items()) if t == kind] for _, kind in action.parameters]
        grounded += [(name, args) for args in itertools.product(*pools)]
    steps = []
    for _ in range(size):
        name, args = rng.choice(grounded)
        # times on a coarse grid, so that ties between starts and ends are common
        steps.append(PlanStep(rng.randrange(8) * 0.5, name, args, rng.randrange(0, 4) * 0.5))
    return sorted(steps, key=lambda step: step.start)


@pytest.mark.parametrize("seed", range(12))
def test_the_indexed_walk_makes_masters_edges_on_random_plans(seed):
    rng = random.Random(seed)
    domain, problem = (_driverlog if seed % 2 else _durative)()
    steps = _random_plan(domain, problem, rng, rng.randrange(1, 14))
    graph = build_upstream_plan_graph(domain, problem, steps)
    got = [(e.kind, e.source, e.sink, e.lower, e.upper) for e in graph.edges]
    assert got == _master_reference(domain, problem, steps)


def test_a_graph_over_max_edges_is_refused_naming_the_bound():
    domain, problem = _driverlog()
    # the same walk back and forth: every start interferes with every earlier one
    steps = [PlanStep(float(i), "walk", ("bob", "home", "shop") if i % 2 == 0 else ("bob", "shop", "home"), 0.5)
             for i in range(30)]
    assert len(build_upstream_plan_graph(domain, problem, steps).edges) > 100
    with pytest.raises(ValueError, match="more than 100 edges"):
        build_upstream_plan_graph(domain, problem, steps, max_edges=100)


def test_the_message_carries_masters_names_and_the_plan_the_esterel_dispatcher_reads():
    pytest.importorskip("rosplan_dispatch_msgs.msg", reason="generated messages need `make build`")
    from rosplan_multirobot.ros.convert.plan_conversion import (
        complete_plan,
        complete_plan_from_esterel,
        esterel_plan,
    )
    domain, problem = _driverlog()
    message = esterel_plan(domain, build_upstream_plan_graph(domain, problem, DRIVERLOG_PLAN), plan_id=3)
    assert (len(message.nodes), len(message.edges)) == (13, 21)
    assert [node.name for node in message.nodes[:3]] == ["plan_start", "load_start", "load_end"]
    assert [edge.edge_name for edge in message.edges] == ["edge_%d" % i for i in range(21)]
    assert message.nodes[0].edges_out == [0, 1, 3, 5, 8, 12, 16, 20]
    assert message.nodes[11].edges_in == [17, 18]
    # pddl_esterel_plan_dispatcher takes the actions from the start nodes
    assert complete_plan_from_esterel(message) == complete_plan(domain, DRIVERLOG_PLAN, plan_id=3)
