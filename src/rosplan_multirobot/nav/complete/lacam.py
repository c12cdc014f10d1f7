"""LaCAM: lazy constraints addition search for MAPF (Okumura, AAAI 2023), with LaCAM*'s
refinement (IJCAI 2023) behind a flag.

The high level is a depth-first search over configurations (one vertex per agent). A node
does not generate its successors at once: it holds a queue of low-level constraints ("agent
a goes to vertex v", growing one agent at a time in the node's agent order, all candidates
of that agent in random order), and each visit pops one constraint and asks PIBT for a
successor configuration that obeys it. A configuration already explored is visited again
rather than added. Since every combination of moves is eventually reached through the
constraint trees, the search is complete: it finds a solution if one exists and otherwise
ends, having exhausted every node's constraints, with NO_SOLUTION.

With `refine=True` the search goes on after the first solution while time remains (LaCAM*):
nodes record their neighbours, costs are rewired Dijkstra-style when a known configuration is
reached by a cheaper route, and nodes whose f = g + h cannot beat the solution are dropped.
The cost of an edge is the number of agents not resting at their goal on it (sum of costs).
"""
from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass, field
from enum import Enum
from typing import Callable, Deque, Dict, List, Optional, Sequence, Set, Tuple

import numpy as np

from .distances import DistanceTables
from .graph import MapfGraph
from .pibt import Config, RecursionRoom, make_pibt

# A low-level constraint: the agents fixed so far and their vertices, in the node's order.
Constraint = Tuple[Tuple[int, ...], Tuple[int, ...]]

# Chance to jump back to the initial node when a known configuration is reached (LaCAM3's
# default): breaks long cycles between a few configurations in dense instances.
RESTART_PROBABILITY = 0.001
# After the first solution (refine only): chance to continue from a random open node.
REFINE_JUMP_PROBABILITY = 0.01
CHECK_CLOCK_EVERY = 16


class SearchStatus(str, Enum):
    SOLVED = "solved"
    NO_SOLUTION = "no_solution"            # the whole configuration space was searched
    BUDGET_EXHAUSTED = "budget_exhausted"  # time or node limit reached first


class CompleteSearchError(ValueError):
    """The instance is malformed (lengths, vertex ids, shared starts or goals)."""


@dataclass
class SearchParams:
    """Knobs of the search; the defaults are the ones the benchmark uses."""
    seed: int = 0
    swap: bool = True                  # LaCAM*'s swap emulation inside PIBT
    # agents moving round a cycle in one step (each into the vertex the next one leaves):
    # allowed on unit-step graphs; robots of a size cannot rotate in a 2x2 block of cells
    rotations: bool = True
    refine: bool = False               # keep improving after the first solution (needs a limit)
    time_limit: Optional[float] = None  # seconds of `clock`; None = no limit
    max_nodes: Optional[int] = None    # explored configurations; None = no limit


@dataclass
class SearchResult:
    status: SearchStatus
    # per agent: its vertex at timestep 0, 1, ..., up to its last arrival at its goal
    # (after the end of its path an agent rests at its goal)
    paths: Optional[List[List[int]]]
    sum_of_costs: Optional[int]
    makespan: Optional[int]
    lower_bound: int                   # sum of start-goal distances (graph size when unreachable)
    explored: int                      # distinct configurations
    iterations: int
    solve_time: float = 0.0            # by `clock`, 0 without a clock
    first_solution_time: Optional[float] = None
    first_sum_of_costs: Optional[int] = None
    reason: str = ""
    unreachable: List[int] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.status is SearchStatus.SOLVED


class _Node:
    __slots__ = ("config", "parent", "priorities", "order", "tree", "g", "h", "neighbours")

    def __init__(self, config: Config, parent: Optional["_Node"], priorities: List[float],
                 g: int, h: int):
        self.config = config
        self.parent = parent
        self.priorities = priorities
        # higher priority plans first; sort is stable, so ties keep agent order (deterministic)
        self.order = sorted(range(len(config)), key=priorities.__getitem__, reverse=True)
        self.tree: Deque[Constraint] = deque((((), ()),))
        self.g = g
        self.h = h
        self.neighbours: Set["_Node"] = set()


def _validate(graph: MapfGraph, starts: Sequence[int], goals: Sequence[int]) -> None:
    if len(starts) != len(goals):
        raise CompleteSearchError("%d starts but %d goals" % (len(starts), len(goals)))
    for what, vertices in (("start", starts), ("goal", goals)):
        seen: Dict[int, int] = {}
        for a, v in enumerate(vertices):
            if not isinstance(v, int) or not 0 <= v < graph.size:
                raise CompleteSearchError("agent %d: %s %r is not a vertex of %s (0..%d)"
                                          % (a, what, v, graph.name, graph.size - 1))
            if v in seen:
                raise CompleteSearchError("agents %d and %d share %s vertex %d"
                                          % (seen[v], a, what, v))
            seen[v] = a


def solve(graph: MapfGraph, starts: Sequence[int], goals: Sequence[int],
          params: Optional[SearchParams] = None, tables: Optional[DistanceTables] = None,
          clock: Optional[Callable[[], float]] = None) -> SearchResult:
    """Paths for agents from `starts` to `goals` (vertex ids) without vertex or swap conflicts.

    `tables` shares distance tables between calls on the same graph (made here if None).
    `clock` (seconds) is needed for `params.time_limit`; the core never reads the time itself.
    """
    _validate(graph, starts, goals)
    if params is None:
        params = SearchParams()
    if params.time_limit is not None and clock is None:
        raise CompleteSearchError("a time limit of %.3f s needs a clock" % params.time_limit)
    if params.refine and params.time_limit is None and params.max_nodes is None:
        raise CompleteSearchError("refine=True needs a time limit or a node limit to stop")
    if tables is None:
        tables = DistanceTables(graph)
    elif tables.graph is not graph:
        raise CompleteSearchError("distance tables belong to graph %s, not %s"
                                  % (tables.graph.name, graph.name))
    began = clock() if clock is not None else 0.0
    with RecursionRoom(len(starts)):
        return _Search(graph, tuple(starts), tuple(goals), params, tables, clock, began).run()


class _Search:
    def __init__(self, graph: MapfGraph, starts: Config, goals: Config, params: SearchParams,
                 tables: DistanceTables, clock: Optional[Callable[[], float]], began: float):
        self.graph = graph
        self.starts = starts
        self.goals = goals
        self.params = params
        self.clock = clock
        self.began = began
        self.rng = random.Random(params.seed)
        self.dist = tables.matrix(goals)
        self.agents = np.arange(len(goals))
        self.step = make_pibt(graph, goals, self.dist, tables.neighbours, params.seed,
                              swap=params.swap, rotations=params.rotations)
        self.explored: Dict[Config, _Node] = {}

    # -- costs ---------------------------------------------------------------------------
    def heuristic(self, config: Config) -> int:
        return int(self.dist[self.agents, np.asarray(config)].sum(dtype=np.int64))

    def edge_cost(self, c1: Config, c2: Config) -> int:
        goals = self.goals
        return sum(1 for a, g in enumerate(goals) if c1[a] != g or c2[a] != g)

    def new_node(self, config: Config, parent: Optional[_Node]) -> _Node:
        if parent is None:
            scale = 1.0 / (self.graph.size + 1)   # keep start priorities below 1
            start_dist: List[int] = self.dist[self.agents, np.asarray(config)].tolist()
            priorities = [d * scale for d in start_dist]
            g = 0
        else:
            # PIBT's dynamic priorities: grow while away from the goal, reset to the
            # fractional tie-breaker once there
            priorities = [p + 1.0 if v != t else p - int(p)
                          for p, v, t in zip(parent.priorities, config, self.goals, strict=True)]
            g = parent.g + self.edge_cost(parent.config, config) if self.params.refine else 0
        h = self.heuristic(config) if self.params.refine else 0
        node = _Node(config, parent, priorities, g, h)
        if parent is not None and self.params.refine:
            node.neighbours.add(parent)
            parent.neighbours.add(node)
        self.explored[config] = node
        return node

    def next_constraint(self, node: _Node) -> Optional[Constraint]:
        tree = node.tree
        if not tree:
            return None
        who, where = tree.popleft()
        depth = len(who)
        if depth < len(node.config):
            a = node.order[depth]
            here = node.config[a]
            cands = list(self.graph.neighbours[here])
            cands.append(here)
            self.rng.shuffle(cands)
            who_next = who + (a,)
            for u in cands:
                tree.append((who_next, where + (u,)))
        return who, where

    def rewire(self, start: _Node, target: _Node, best: Optional[_Node],
               open_stack: List[_Node]) -> None:
        start.neighbours.add(target)
        target.neighbours.add(start)
        queue = deque((start,))
        while queue:
            n_from = queue.popleft()
            for n_to in n_from.neighbours:
                g = n_from.g + self.edge_cost(n_from.config, n_to.config)
                if g < n_to.g:
                    n_to.g = g
                    n_to.parent = n_from
                    queue.append(n_to)
                    if best is not None and g + n_to.h < best.g + best.h:
                        open_stack.append(n_to)

    # -- the search ----------------------------------------------------------------------
    def run(self) -> SearchResult:
        starts, goals = self.starts, self.goals
        start_dist: List[int] = self.dist[self.agents, np.asarray(starts)].tolist()
        lower = sum(start_dist)
        unreachable = [a for a, d in enumerate(start_dist) if d >= self.graph.size]
        if unreachable:
            return _unreachable(unreachable, lower)
        params, rng, clock = self.params, self.rng, self.clock
        deadline = (self.began + params.time_limit if params.time_limit is not None and clock
                    else None)
        max_nodes = params.max_nodes
        root = self.new_node(starts, None)
        open_stack = [root]
        explored = self.explored
        step = self.step
        best: Optional[_Node] = None
        first_time: Optional[float] = None
        first_cost: Optional[int] = None
        iterations = 0
        exhausted = False
        while open_stack:
            iterations += 1
            if ((deadline is not None and clock is not None and iterations % CHECK_CLOCK_EVERY == 0
                 and clock() >= deadline)
                    or (max_nodes is not None and len(explored) >= max_nodes)):
                exhausted = True        # the time or the configurations allowed
                break
            node = open_stack[-1]
            if best is not None:
                if rng.random() < REFINE_JUMP_PROBABILITY:
                    node = open_stack[rng.randrange(len(open_stack))]
                if node.g + node.h >= best.g + best.h:
                    open_stack.pop()
                    continue
            elif node.config == goals:
                best = node
                first_time = (clock() - self.began) if clock is not None else None
                first_cost = self._cost_of(node)
                if not params.refine:
                    break
                continue
            constraint = self.next_constraint(node)
            if constraint is None:
                if node is open_stack[-1]:
                    open_stack.pop()
                else:
                    open_stack.remove(node)
                continue
            config = step(node.config, constraint[0], constraint[1], node.order)
            if config is None:
                continue
            known = explored.get(config)
            if known is not None:
                if params.refine:
                    self.rewire(node, known, best, open_stack)
                open_stack.append(root if rng.random() < RESTART_PROBABILITY else known)
            else:
                open_stack.append(self.new_node(config, node))
        elapsed = (clock() - self.began) if clock is not None else 0.0
        if best is None:
            return _not_solved(exhausted, lower, len(explored), iterations, elapsed)
        paths = self._paths(best)
        soc = sum(len(p) - 1 for p in paths)
        return SearchResult(SearchStatus.SOLVED, paths, soc, max(len(p) for p in paths) - 1, lower,
                            len(explored), iterations, solve_time=elapsed,
                            first_solution_time=first_time, first_sum_of_costs=first_cost)

    def _configs(self, node: _Node) -> List[Config]:
        configs = []
        n: Optional[_Node] = node
        while n is not None:
            configs.append(n.config)
            n = n.parent
        configs.reverse()
        return configs

    def _cost_of(self, node: _Node) -> int:
        return sum(len(p) - 1 for p in self._paths(node))

    def _paths(self, node: _Node) -> List[List[int]]:
        configs = self._configs(node)
        paths = []
        for a, goal in enumerate(self.goals):
            path = [c[a] for c in configs]
            end = len(path)
            while end > 1 and path[end - 1] == goal and path[end - 2] == goal:
                end -= 1
            paths.append(path[:end])
        return paths


def _unreachable(agents: List[int], lower: int) -> SearchResult:
    return SearchResult(SearchStatus.NO_SOLUTION, None, None, None, lower, 0, 0,
                        reason="goal unreachable from start for agents %s"
                        % ", ".join(map(str, agents[:10])), unreachable=agents)


def _not_solved(exhausted: bool, lower: int, explored: int, iterations: int,
                elapsed: float) -> SearchResult:
    """The answer of a search that found no solution: its budget ran out, or every reachable
    configuration's constraints were tried."""
    status = SearchStatus.BUDGET_EXHAUSTED if exhausted else SearchStatus.NO_SOLUTION
    reason = ("stopped after %d configurations and %d iterations" % (explored, iterations)
              if exhausted else "no solution: all %d reachable configurations' constraints "
              "exhausted" % explored)
    return SearchResult(status, None, None, None, lower, explored, iterations,
                        solve_time=elapsed, reason=reason)
