"""How the plan graph grows with the plan: build time and edges for 250 .. 4,000 actions, beside
the pairwise baseline (every pair of happenings checked, every interference an edge: how the
graph was built before) for the sizes it can do in reasonable time.

    python -m rosplan_multirobot.bench.plan_graph [--out build/bench/plan_graph.json]

The plans: robots walking a ring of places, every move increasing one shared counter, so every
pair of moves interferes on it (the worst case for the pairwise build).
"""
import argparse
import json
import os
import sys
import time
from typing import Dict, List

from rosplan_multirobot.pddl import PlanStep, ground_action, parse_domain, parse_problem
from rosplan_multirobot.planning.graph import (
    ACTION_END,
    ACTION_START,
    PlanNode,
    _happenings,
    _order_key,
    build_plan_graph,
    end_node_id,
    start_node_id,
)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
DOMAIN = """
(define (domain ring)
  (:requirements :typing :durative-actions :fluents)
  (:types robot place)
  (:predicates (at ?r - robot ?p - place) (link ?a ?b - place))
  (:functions (moves))
  (:durative-action go
    :parameters (?r - robot ?a ?b - place)
    :duration (= ?duration 1)
    :condition (and (at start (at ?r ?a)) (over all (link ?a ?b)))
    :effect (and (at start (not (at ?r ?a))) (at end (at ?r ?b)) (at end (increase (moves) 1)))))
"""
ROBOTS, PLACES = 8, 12
SIZES = (250, 500, 1000, 2000, 4000)
BASELINE_SIZES = (250, 500, 1000)


def ring_plan(actions: int):
    """(domain, problem, steps): ROBOTS robots, each walking the ring one place per second."""
    domain = parse_domain(DOMAIN)
    places = ["p%d" % i for i in range(PLACES)]
    robots = ["r%d" % i for i in range(ROBOTS)]
    init = ["(at %s %s)" % (r, places[(i * 3) % PLACES]) for i, r in enumerate(robots)]
    init += ["(link %s %s)" % (places[i], places[(i + 1) % PLACES]) for i in range(PLACES)]
    problem = parse_problem(
        "(define (problem ring%d) (:domain ring) (:objects %s - robot %s - place)"
        " (:init %s (= (moves) 0)) (:goal (and)))"
        % (actions, " ".join(robots), " ".join(places), " ".join(init)), domain)
    where = {r: (i * 3) % PLACES for i, r in enumerate(robots)}
    steps = []
    for k in range(actions):
        robot = robots[k % ROBOTS]
        here = where[robot]
        steps.append(PlanStep(float(k // ROBOTS) * 1.001, "go", (robot, places[here],
                                                                  places[(here + 1) % PLACES]), 1.0))
        where[robot] = (here + 1) % PLACES
    return domain, problem, steps


def pairwise_edges(domain, problem, steps) -> int:
    """The baseline: every pair of happenings checked, every interference counted as an edge."""
    return len(pairwise_pairs(domain, problem, steps)) + len(steps)   # + the start_end edges


def pairwise_pairs(domain, problem, steps) -> set:
    """(source node, sink node) of every interfering pair of happenings."""
    grounded = [ground_action(domain, problem, s.name, s.args) for s in steps]
    happenings = []
    for index, (step, action) in enumerate(zip(steps, grounded, strict=True)):
        start = PlanNode(start_node_id(index), ACTION_START, index, step.start, "")
        end = PlanNode(end_node_id(index), ACTION_END, index, step.start + step.duration, "")
        happenings += _happenings(action, start, end)
    happenings.sort(key=lambda h: _order_key(h.node))
    pairs = set()
    for position, later in enumerate(happenings):
        for first in happenings[:position]:
            if first.node.action_index == later.node.action_index:
                continue
            touched = ((first.changes & (later.reads | later.changes))
                       | (first.reads & later.changes))
            clash = any((not add, atom) in later.needs or (not add, atom) in later.effects
                        for add, atom in first.effects)
            clash = clash or any((not add, atom) in first.needs for add, atom in later.effects)
            if touched or clash:
                pairs.add((first.node.node_id, later.node.node_id))
    return pairs


def measure() -> List[Dict]:
    rows = []
    for size in SIZES:
        domain, problem, steps = ring_plan(size)
        began = time.perf_counter()
        graph = build_plan_graph(domain, problem, steps)
        elapsed = time.perf_counter() - began
        row = {"actions": size, "edges": len(graph.edges), "build_s": round(elapsed, 3),
               "pairwise_edges": None, "pairwise_s": None}
        if size in BASELINE_SIZES:
            began = time.perf_counter()
            row["pairwise_edges"] = pairwise_edges(domain, problem, steps)
            row["pairwise_s"] = round(time.perf_counter() - began, 3)
        rows.append(row)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "plan_graph.json"))
    args = parser.parse_args(argv)
    rows = measure()
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as stream:
        json.dump({"robots": ROBOTS, "places": PLACES, "rows": rows}, stream, indent=2)
    print("| actions | edges | build s | pairwise edges | pairwise s |")
    print("|---|---|---|---|---|")
    for r in rows:
        print("| %d | %d | %.3f | %s | %s |" % (
            r["actions"], r["edges"], r["build_s"],
            "-" if r["pairwise_edges"] is None else r["pairwise_edges"],
            "-" if r["pairwise_s"] is None else "%.3f" % r["pairwise_s"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
