"""The plan's partial order: the seed's expected dependencies on sim1 and blocks, rover bounds."""
import os

import pytest

from rosplan_multirobot.pddl import PlanStep, load_domain, load_problem
from rosplan_multirobot.planning import (
    CONDITION,
    INTERFERENCE,
    START_END,
    build_plan_graph,
    read_plan_output,
    to_plan_steps,
)
from rosplan_multirobot.planning import end_node_id as end
from rosplan_multirobot.planning import start_node_id as start

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUTPUTS = os.path.join(ROOT, "test", "unit", "data", "planner_outputs")

BLOCKS_POPF_PLAN = """
0.000: (unstack r1 a b)  [4.000]
4.001: (pickup r2 b)  [4.000]
8.002: (stack r2 b c)  [4.000]
12.003: (stack r1 a b)  [4.000]
12.003: (unstack r2 f e)  [4.000]
16.004: (pickup r1 e)  [4.000]
20.005: (stack r1 e d)  [4.000]
24.006: (stack r2 f e)  [4.000]
"""


def _load(folder, problem_file):
    domain = load_domain(os.path.join(ROOT, "domains", folder, "domain.pddl"))
    return domain, load_problem(os.path.join(ROOT, "domains", folder, problem_file), domain)


def _graph(folder, problem_file, output_text):
    domain, problem = _load(folder, problem_file)
    steps = to_plan_steps(domain, problem, read_plan_output(output_text))
    return build_plan_graph(domain, problem, steps)


def _read(name):
    with open(os.path.join(OUTPUTS, name)) as stream:
        return stream.read()


@pytest.fixture(scope="module")
def seed_sim1():
    return _graph("doors", "sim1.pddl", _read("popf_sim1_seed.txt"))


def _edge(graph, source, sink):
    matches = [edge for edge in graph.edges if (edge.source, edge.sink) == (source, sink)]
    return matches[0] if matches else None


def test_seed_sim1_actions_1_and_2_are_independent(seed_sim1):
    for a, b in ((0, 1), (1, 0)):
        assert not seed_sim1.ordered_before(start(a), start(b))
        assert not seed_sim1.ordered_before(end(a), start(b))


def test_seed_sim1_3_and_4_wait_for_the_end_of_1_but_not_for_each_other_s_end(seed_sim1):
    assert _edge(seed_sim1, end(0), start(2)).kind == CONDITION
    assert _edge(seed_sim1, end(0), start(3)).kind == CONDITION
    # robot1 opens the door and leaves at once: 4 waits for 3's start only, not its end
    assert not seed_sim1.ordered_before(end(2), start(3))


def test_seed_sim1_5_waits_for_2_and_3(seed_sim1):
    assert "(robot_at robot2 wp5)" in _edge(seed_sim1, end(1), start(4)).reasons
    assert "(connected wp5 wp8)" in _edge(seed_sim1, end(2), start(4)).reasons


def test_seed_sim1_closing_the_door_waits_for_the_end_of_5(seed_sim1):
    edge = _edge(seed_sim1, end(4), start(5))
    assert edge.kind == INTERFERENCE and edge.reasons == ["(connected wp5 wp8)"]


def test_seed_sim1_7_after_5_and_not_after_6(seed_sim1):
    assert seed_sim1.ordered_before(end(4), start(6))
    assert not seed_sim1.ordered_before(start(5), start(6))


def test_seed_sim1_start_end_edges_carry_the_durations(seed_sim1):
    edge = _edge(seed_sim1, start(2), end(2))
    assert (edge.kind, edge.lower, edge.upper) == (START_END, 5.0, 5.0)


def test_seed_sim1_critical_path_is_the_makespan_without_separations(seed_sim1):
    assert seed_sim1.critical_path_length() == pytest.approx(35.0)
    # robot2 reaching wp5 10 s late delays its crossing (20..30) and its last move (30..40)
    durations = [step.duration for step in seed_sim1.steps]
    durations[1] = 20.0
    assert seed_sim1.critical_path_length(durations) == pytest.approx(40.0)


def test_edges_go_forward_in_planned_time(seed_sim1):
    times = {node.node_id: node.time for node in seed_sim1.nodes}
    assert all(times[edge.source] <= times[edge.sink] + 1e-9 for edge in seed_sim1.edges)


def test_lpg_sim1_plan_close_door_waits_for_robot2_crossing_the_door():
    graph = _graph("doors", "sim1.pddl", _read("lpg_sim1_n1.sol"))
    names = [" ".join((step.name,) + step.args) for step in graph.steps]
    crossing = names.index("goto_waypoint robot2 wp5 wp8")
    closing = names.index("close_door robot1 b wp6 wp5 wp8")
    opening = names.index("open_door robot1 b wp6 wp5 wp8")
    assert _edge(graph, end(crossing), start(closing)).kind == INTERFERENCE
    assert _edge(graph, end(opening), start(crossing)).kind == CONDITION
    first_robot1 = names.index("goto_waypoint robot1 wp1 wp6")
    first_robot2 = names.index("goto_waypoint robot2 wp0 wp5")
    assert not graph.ordered_before(start(first_robot1), start(first_robot2))


def test_blocks_unstack_by_r2_comes_after_r2_has_put_b_down_on_c():
    graph = _graph("blocks2", "problem.pddl", BLOCKS_POPF_PLAN)
    # action 5 (unstack r2 f e) needs r2 free, which stack r2 b c (action 3) gives back
    assert "(free r2)" in _edge(graph, end(2), start(4)).reasons
    assert graph.ordered_before(start(1), start(4))


def test_rover_graph_start_end_bounds_and_critical_path():
    graph = _graph("rover", "problem.pddl", _read("lpg_rover_quality.sol"))
    for index, step in enumerate(graph.steps):
        edge = _edge(graph, start(index), end(index))
        assert (edge.lower, edge.upper) == (step.duration, step.duration)
    makespan = max(step.start + step.duration for step in graph.steps)
    assert makespan - 0.05 < graph.critical_path_length() <= makespan


def test_every_action_start_has_a_predecessor(seed_sim1):
    assert all(seed_sim1.predecessors(start(i)) for i in range(len(seed_sim1.steps)))


def test_dot_output_shows_nodes_and_interference_style(seed_sim1):
    dot = seed_sim1.to_dot()
    assert dot.startswith("digraph plan {")
    assert 'n10 -> n11 [color="red", style="dashed", label="(connected wp5 wp8)"];' in dot
    assert dot.count(" -> ") == len(seed_sim1.edges)


def test_topological_order_puts_every_source_before_its_sink(seed_sim1):
    position = {node_id: i for i, node_id in enumerate(seed_sim1.topological_order())}
    assert len(position) == 2 * len(seed_sim1.steps) + 1
    assert all(position[edge.source] < position[edge.sink] for edge in seed_sim1.edges)


def test_a_thousand_interfering_actions_give_a_graph_linear_in_the_plan():
    # every move increases one shared counter: pairwise, every pair of moves is an edge
    from rosplan_multirobot.bench.plan_graph import ring_plan
    domain, problem, steps = ring_plan(1000)
    graph = build_plan_graph(domain, problem, steps)
    assert len(graph.edges) < 6 * len(steps)


def test_the_edges_left_out_are_implied_by_the_others():
    from rosplan_multirobot.bench.plan_graph import pairwise_pairs, ring_plan
    domain, problem, steps = ring_plan(40)
    graph = build_plan_graph(domain, problem, steps)
    kept = {(e.source, e.sink) for e in graph.edges}
    for source, sink in sorted(pairwise_pairs(domain, problem, steps) - kept):
        assert graph.ordered_before(source, sink), (source, sink)


@pytest.mark.parametrize("seed", ["sim1", "blocks", "rover", "rover_quality"])
def test_a_graph_dispatcher_still_waits_for_every_interfering_happening(seed):
    # the dispatcher holds back starts only; what it guarantees before a start S: its
    # precedences, each precedence's own start, and transitively theirs
    from dispatch_helpers import load_seed

    from rosplan_multirobot.bench.plan_graph import pairwise_pairs
    from rosplan_multirobot.dispatch.graph_order import precedences_from_plan_graph
    domain, problem, steps = load_seed(seed)
    graph = build_plan_graph(domain, problem, steps)
    waits = {}
    for p in precedences_from_plan_graph(graph):
        waits.setdefault(p.sink, set()).add((p.source, p.source_event))
    memo = {}

    def guaranteed(action):
        if action not in memo:
            memo[action] = set()
            found = set()
            for source, event in waits.get(action, ()):
                found |= {(source, event), (source, "start")} | guaranteed(source)
            memo[action] = found
        return memo[action]
    kinds = {n.node_id: (n.action_index, "start" if n.kind == "action_start" else "end")
             for n in graph.nodes if n.action_index >= 0}
    for source, sink in pairwise_pairs(domain, problem, steps):
        if kinds[sink][1] == "start":
            assert kinds[source] in guaranteed(kinds[sink][0]), (kinds[source], kinds[sink])


def _closure(graph, edges):
    """node id -> the node ids reachable from it over edges (pairs going forward in time)."""
    from rosplan_multirobot.planning.graph import _order_key
    order = [n.node_id for n in sorted(graph.nodes, key=_order_key)]
    out = {}
    for source, sink in edges:
        out.setdefault(source, set()).add(sink)
    reach = {}
    for node_id in reversed(order):
        found = set()
        for sink in out.get(node_id, ()):
            found |= {sink} | reach[sink]
        reach[node_id] = found
    return reach


def _same_order_as_every_pair(domain, problem, steps):
    """(missing, extra): orderings the graph lacks / adds against the graph with an edge for
    every interfering pair of happenings (plus the graph's support and start_end edges)."""
    from rosplan_multirobot.bench.plan_graph import pairwise_pairs
    graph = build_plan_graph(domain, problem, steps)
    kept = {(e.source, e.sink) for e in graph.edges}
    every = pairwise_pairs(domain, problem, steps) | {
        (e.source, e.sink) for e in graph.edges if e.kind in (START_END, CONDITION)}
    ours, theirs = _closure(graph, kept), _closure(graph, every)
    missing = [(a, b) for a in theirs for b in theirs[a] - ours[a]]
    extra = [(a, b) for a in ours for b in ours[a] - theirs[a]]
    return missing, extra


def _random_doors_plan(rng, waypoints):
    # any actions in any order: plans a parser receives need not be valid
    steps = []
    for i in range(rng.randint(2, 40)):
        robot, kind = rng.choice(["robot1", "robot2"]), rng.random()
        at = round(rng.choice([rng.uniform(0, 30), (i // 3) * 5.0]), 1)
        if kind < 0.6:
            steps.append(PlanStep(at, "goto_waypoint", (robot, rng.choice(waypoints), rng.choice(waypoints)),
                                  rng.choice([10.0, 5.0, 0.5])))
        else:
            action = "open_door" if kind < 0.8 else "close_door"
            steps.append(PlanStep(at, action, (robot, "b", rng.choice(["wp3", "wp6"]), "wp5", "wp8"), 5.0))
    return sorted(steps, key=lambda s: s.start)


@pytest.mark.parametrize("waypoints", [("wp0", "wp1", "wp2", "wp3", "wp4", "wp5"), ("wp5", "wp8", "wp3", "wp6")])
def test_the_reduced_graph_orders_exactly_what_every_pair_orders(waypoints):
    # random (mostly invalid) doors plans: the second set crosses door b while it is opened
    # and closed, so over-all conditions are destroyed and restored mid-action. The earlier
    # per-run builder lost orderings on 47 of 400 such plans.
    import random
    domain, problem = _load("doors", "sim1.pddl")
    for seed in range(150):
        steps = _random_doors_plan(random.Random(seed), list(waypoints))
        missing, extra = _same_order_as_every_pair(domain, problem, steps)
        assert (missing, extra) == ([], []), (seed, missing[:5], extra[:5])


@pytest.mark.parametrize("shape", ["repeat", "pingpong"])
def test_a_plan_of_one_robot_s_moves_gives_a_chain(shape):
    # issue 31: one move repeated 10,000 times never answered (every pair of starts interferes,
    # each a separate edge: 670k edges at 2,000 actions); a chain implies them all
    from rosplan_multirobot.bench.plan_graph import doors_plan
    domain, problem, steps = doors_plan(10000, shape)
    graph = build_plan_graph(domain, problem, steps)
    assert len(graph.edges) <= 4 * len(steps)
    assert _same_order_as_every_pair(*doors_plan(60, shape)) == ([], [])


def test_the_bench_flags_a_10000_action_parse_over_its_limits():
    from rosplan_multirobot.bench.plan_graph import over_limit
    row = {"shape": "ring", "actions": 10000, "parse_s": 2.0, "peak_rss_mb": 120.0}
    assert over_limit([row]) == []
    assert len(over_limit([dict(row, parse_s=10.5)])) == 1
    assert len(over_limit([dict(row, peak_rss_mb=501.0)])) == 1
