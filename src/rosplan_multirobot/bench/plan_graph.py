"""How the plan graph grows with the plan: parse time (plan text to steps to graph to dot, and
with a built workspace to the serialised CompletePlan and EsterelPlan), edges and peak RSS for 250 .. 10,000 actions (10,000 is ~max_plan_actions, what a parser must answer
in bounded time and memory), beside the pairwise baseline (every pair of happenings checked,
every interference an edge: how the graph was once built) for the sizes it can do.

    python -m rosplan_multirobot.bench.plan_graph [--out build/bench/plan_graph.json]

Every row is measured in a child process of its own, so its peak RSS is that parse's. Plans:

* ring: robots walking a ring of places, every move increasing one shared counter, so every
  pair of moves interferes on it (the worst case for the pairwise build);
* repeat: one move line repeated (each start needs what the one before deleted: every pair
  interferes), the shape of issue 31's plan that never answered;
* pingpong: one robot of the doors domain going back and forth between two waypoints.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Set, Tuple

from rosplan_multirobot.pddl import (
    Domain,
    PlanStep,
    Problem,
    ground_action,
    load_domain,
    load_problem,
    parse_domain,
    parse_problem,
)
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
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
from rosplan_multirobot.planning.steps import read_plan_steps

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
SHAPES = ("ring", "repeat", "pingpong")
SIZES = (250, 500, 1000, 2000, 4000, 10000)
BASELINE_MAX = 1000        # the pairwise baseline takes ~5 s at 1,000 actions, ~20 at 2,000
LIMIT_ACTIONS, LIMIT_S, LIMIT_MB = 10000, 10.0, 500.0   # issue 31: what a 10,000-action parse may take


def ring_plan(actions: int) -> Tuple[Domain, Problem, List[PlanStep]]:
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


def pairwise_edges(domain: Domain, problem: Problem, steps: Sequence[PlanStep]) -> int:
    """The baseline: every pair of happenings checked, every interference counted as an edge."""
    return len(pairwise_pairs(domain, problem, steps)) + len(steps)   # + the start_end edges


def pairwise_pairs(domain: Domain, problem: Problem, steps: Sequence[PlanStep]) -> Set[Tuple[int, int]]:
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


def doors_plan(actions: int, shape: str) -> Tuple[Domain, Problem, List[PlanStep]]:
    """(domain, problem, steps) on the doors domain's simulation 1 (domains/doors/sim1.pddl)."""
    domain = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))
    problem = load_problem(os.path.join(ROOT, "domains", "doors", "sim1.pddl"), domain)
    if shape == "repeat":
        steps = [PlanStep(k * 10.001, DEFAULT_VOCABULARY.drive, ("robot1", "wp1", "wp2"), 10.0)
                 for k in range(actions)]
    else:
        ends = ("wp1", "wp2")
        steps = [PlanStep(k * 10.001, DEFAULT_VOCABULARY.drive, ("robot1", ends[k % 2], ends[1 - k % 2]), 10.0)
                 for k in range(actions)]
    return domain, problem, steps


def shape_plan(shape: str, actions: int) -> Tuple[Domain, Problem, List[PlanStep]]:
    return ring_plan(actions) if shape == "ring" else doors_plan(actions, shape)


def plan_text(steps: Sequence[PlanStep]) -> str:
    return "".join("%.3f: (%s) [%.3f]\n" % (s.start, " ".join((s.name,) + tuple(s.args)), s.duration)
                   for s in steps)


# What the parsing interface does after the graph: build and serialise the CompletePlan and
# EsterelPlan messages, (domain, steps, graph) -> None. The ROS layer has it; bench/plan_graph.py
# passes it in (this module stays free of ROS imports).
MessageWriter = Callable[[Any, Any, Any], None]


def measure_one(shape: str, size: int, baseline: bool,
                messages: Optional[MessageWriter] = None) -> Dict[str, Any]:
    """One row: the parse of a plan text of `size` actions (read, graph, dot, and the
    messages when a writer is given) and, when asked, the pairwise baseline's edges and time.
    Peak RSS is this process's."""
    domain, problem, steps = shape_plan(shape, size)
    text = plan_text(steps)
    began = time.perf_counter()
    parsed = read_plan_steps(domain, problem, text, max_actions=max(size, LIMIT_ACTIONS))
    graph = build_plan_graph(domain, problem, parsed)
    graph.to_dot()
    if messages is not None:
        messages(domain, parsed, graph)
    elapsed = time.perf_counter() - began
    row: Dict[str, Any] = {"shape": shape, "actions": size, "edges": len(graph.edges),
                           "parse_s": round(elapsed, 3), "messages": messages is not None,
                           "pairwise_edges": None, "pairwise_s": None}
    if baseline:
        began = time.perf_counter()
        row["pairwise_edges"] = pairwise_edges(domain, problem, steps)
        row["pairwise_s"] = round(time.perf_counter() - began, 3)
    row["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1)
    return row


def _child(command: List[str], shape: str, size: int, baseline: bool) -> Dict[str, Any]:
    """measure_one in a fresh interpreter started as `command` (its own peak RSS); the graph
    alone when the baseline would share the parse's RSS figure."""
    src = os.path.join(ROOT, "src")
    # src last: before a built workspace's devel space it would hide the generated messages
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [os.environ.get("PYTHONPATH"), src])))
    out = subprocess.run(command + ["--one", shape, str(size)] + (["--baseline"] if baseline else []),
                         env=env, check=True, capture_output=True, text=True).stdout
    return dict(json.loads(out.strip().splitlines()[-1]))


SELF = [sys.executable, "-m", "rosplan_multirobot.bench.plan_graph"]


def measure(sizes: Tuple[int, ...] = SIZES, shapes: Tuple[str, ...] = SHAPES,
            command: Optional[List[str]] = None) -> List[Dict[str, Any]]:
    """Every row, each in a child process started as `command` (default: this module)."""
    command = command or SELF
    rows = []
    for shape in shapes:
        for size in sizes:
            row = _child(command, shape, size, False)        # the parse alone: its peak RSS
            if size <= BASELINE_MAX:
                base = _child(command, shape, size, True)
                row["pairwise_edges"], row["pairwise_s"] = base["pairwise_edges"], base["pairwise_s"]
            rows.append(row)
    return rows


def over_limit(rows: List[Dict[str, Any]]) -> List[str]:
    """Rows of LIMIT_ACTIONS or more actions that took longer or more memory than allowed."""
    return ["%s %d actions: %.1f s, %.0f MB (limits %.0f s, %.0f MB)"
            % (r["shape"], r["actions"], r["parse_s"], r["peak_rss_mb"], LIMIT_S, LIMIT_MB)
            for r in rows if r["actions"] >= LIMIT_ACTIONS
            and (r["parse_s"] > LIMIT_S or r["peak_rss_mb"] > LIMIT_MB)]


def main(argv: Optional[List[str]] = None, messages: Optional[MessageWriter] = None,
         command: Optional[List[str]] = None) -> int:
    """The benchmark; `messages` (with `command`, how a child gets it too) adds the ROS
    messages to each parse."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "plan_graph.json"))
    parser.add_argument("--one", nargs=2, metavar=("SHAPE", "ACTIONS"), help=argparse.SUPPRESS)
    parser.add_argument("--baseline", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(measure_one(args.one[0], int(args.one[1]), args.baseline, messages)))
        return 0
    rows = measure(command=command)
    failures = over_limit(rows)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as stream:
        json.dump({"robots": ROBOTS, "places": PLACES, "limits": {"actions": LIMIT_ACTIONS,
                   "parse_s": LIMIT_S, "peak_rss_mb": LIMIT_MB}, "rows": rows,
                   "over_limit": failures}, stream, indent=2)
    if rows and not rows[0].get("messages"):
        print("(no built workspace: parse s leaves out building and serialising the messages)")
    print("| plan | actions | edges | parse s | peak RSS MB | pairwise edges | pairwise s |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %d | %d | %.3f | %.0f | %s | %s |" % (
            r["shape"], r["actions"], r["edges"], r["parse_s"], r["peak_rss_mb"],
            "-" if r["pairwise_edges"] is None else r["pairwise_edges"],
            "-" if r["pairwise_s"] is None else "%.3f" % r["pairwise_s"]))
    for failure in failures:
        print("OVER LIMIT: " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
