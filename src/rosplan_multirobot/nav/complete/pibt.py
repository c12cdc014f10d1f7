"""PIBT (Okumura et al., "Priority inheritance with backtracking for iterative multi-agent path
finding", IJCAI 2019 / AIJ 2022) as LaCAM's configuration generator.

One call plans one timestep for every agent. Agents choose in priority order; each takes its
best free next vertex by distance to its goal (ties broken by a seeded RNG). An agent that
wants a vertex held by an undecided agent makes that agent plan first with the inherited
priority (it is pushed, recursively); if the pushed agent finds no vertex, the pusher
backtracks and tries its next candidate. Agents fixed by LaCAM's low-level constraints are
planned before the rest and never pushed.

The swap emulation of LaCAM* (Okumura, "Improving LaCAM for scalable eventually optimal
multi-agent pathfinding", IJCAI 2023) is included: when two agents must pass each other
through a corridor, the pusher takes its worst candidate and drags the other agent behind it,
which PIBT alone cannot do.

With rotations=False a step that moves agents round a cycle (each into the vertex the next
leaves, three or more: two would be a swap, never allowed) is refused as a whole, as a step
whose agents found no vertex is: LaCAM's constraints then generate the other configurations,
so a solution without rotations is still found whenever one exists.
"""
from __future__ import annotations

import sys
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from .graph import MapfGraph

NO_AGENT = -1

Config = Tuple[int, ...]
# (configuration now, constrained agents, their vertices, agent order) -> next configuration
StepFunction = Callable[[Config, Sequence[int], Sequence[int], Sequence[int]], Optional[Config]]


def make_pibt(graph: MapfGraph, goals: Sequence[int], dist: npt.NDArray[np.signedinteger],
              neighbours: npt.NDArray[np.int64], seed: int, swap: bool = True,
              rotations: bool = True) -> StepFunction:
    """A PIBT step function over `graph` for agents with these goals.

    `dist` is the agents' distance matrix (row a: distances to goals[a], see
    DistanceTables.matrix) and `neighbours` the padded neighbour table, whose sentinel vertex
    graph.size has a distance above any real one. The state (occupancy lists over vertices)
    lives in the closures and is cleared after every call; closures keep the hot path on fast
    local and cell variables, so the parts below share the state by closing over the same lists.
    """
    n_agents = len(goals)
    occ_now = [NO_AGENT] * graph.size
    occ_next = [NO_AGENT] * graph.size
    rank = _ranker(graph, dist, neighbours, n_agents, seed)
    # per agent, this step's moves best first (set by `step` before any `plan`)
    ranked: List[List[int]] = []
    swap_partner = _swap_partner_finder(graph, goals, dist, occ_now) if swap else None
    plan = _planner(ranked, occ_now, occ_next, graph.size, swap_partner)
    rotates = _rotation_finder(n_agents, occ_now)

    def step(config: Config, who: Sequence[int], where: Sequence[int],
             order: Sequence[int]) -> Optional[Config]:
        q_from = list(config)
        q_to = [NO_AGENT] * n_agents
        for a in range(n_agents):
            occ_now[q_from[a]] = a
        ok = True
        for a, u in zip(who, where, strict=True):
            q_to[a] = u
        for a in who:
            u = q_to[a]
            if occ_next[u] != NO_AGENT:
                ok = False
                break
            j = occ_now[u]
            if j != NO_AGENT and j != a and q_to[j] == q_from[a]:
                ok = False
                break
            occ_next[u] = a
        if ok:
            ranked[:] = rank(config)
            for a in order:
                if q_to[a] == NO_AGENT and not plan(a, q_from, q_to):
                    ok = False
                    break
        if ok and not rotations and rotates(q_from, q_to):
            ok = False
        for a in range(n_agents):
            occ_now[q_from[a]] = NO_AGENT
            u = q_to[a]
            if u != NO_AGENT:
                occ_next[u] = NO_AGENT
        return tuple(q_to) if ok else None

    return step


# swap_partner(agent, its best move, q_from, q_to) -> the agent to drag along, or NO_AGENT
SwapPartner = Callable[[int, int, List[int], List[int]], int]


def _ranker(graph: MapfGraph, dist: npt.NDArray[np.signedinteger], neighbours: npt.NDArray[np.int64],
            n_agents: int, seed: int) -> Callable[[Config], List[List[int]]]:
    """rank(config): every agent's moves from its vertex, best first."""
    noise = np.random.default_rng(seed)
    # each vertex's moves: its neighbours, then itself (waiting), sentinel-padded to one width
    moves = np.concatenate((neighbours, np.arange(graph.size + 1, dtype=np.int64)[:, None]), axis=1)
    agent_rows = np.arange(n_agents, dtype=np.int64)[:, None]

    def rank(config: Config) -> List[List[int]]:
        # all agents' moves at once: distance to the goal plus a random tie-breaker in [0, 1),
        # sorted per agent (the sentinel's distance, size + 1, puts it after every real move)
        cols = moves[np.asarray(config, dtype=np.int64)]
        keys = dist[agent_rows, cols] + noise.random(cols.shape)
        order = np.argsort(keys, axis=1)
        ranked_moves: List[List[int]] = np.take_along_axis(cols, order, axis=1).tolist()
        return ranked_moves

    return rank


def _corridor_checks(graph: MapfGraph, goals: Sequence[int], dist: npt.NDArray[np.signedinteger],
                     occ_now: List[int]) -> Tuple[Callable[[int, int, int, int], bool],
                                                  Callable[[int, int], bool]]:
    """(swap_required, swap_possible): the two walks along a corridor of LaCAM*'s swap."""
    adjacency = graph.neighbours
    degree = [len(row) for row in adjacency]
    goal_of = list(goals)

    def side_vertices(v_pusher: int, v_puller: int) -> Tuple[int, int]:
        # (how many neighbours of the puller's vertex are ways on, one of them): the pusher's
        # vertex and dead ends held by agents at their goals are no way on
        n, way = degree[v_puller], NO_AGENT
        for u in adjacency[v_puller]:
            a = occ_now[u]
            if u == v_pusher or (degree[u] == 1 and a != NO_AGENT and goal_of[a] == u):
                n -= 1
            else:
                way = u
        return n, way

    def swap_required(pusher: int, puller: int, v_pusher: int, v_puller: int) -> bool:
        # Walk the corridor the puller stands in, seen from the pusher: the swap is needed
        # only if the corridor offers no side vertex (a branch of degree >= 2 once the
        # pusher's own vertex and finished dead-end agents are discounted).
        tp, tl = dist[pusher], dist[puller]
        while tp[v_puller] < tp[v_pusher]:
            n, tmp = side_vertices(v_pusher, v_puller)
            if n >= 2:
                return False
            if n <= 0:
                break
            v_pusher, v_puller = v_puller, tmp
        return bool(tl[v_pusher] < tl[v_puller]
                    and (tp[v_pusher] == 0 or tp[v_puller] < tp[v_pusher]))

    def swap_possible(v_pusher: int, v_puller: int) -> bool:
        # Can the pair, pulled along the corridor, reach a vertex where they can pass?
        origin = v_pusher
        while v_puller != origin:
            n, tmp = side_vertices(v_pusher, v_puller)
            if n >= 2:
                return True
            if n <= 0:
                return False
            v_pusher, v_puller = v_puller, tmp
        return False

    return swap_required, swap_possible


def _swap_partner_finder(graph: MapfGraph, goals: Sequence[int], dist: npt.NDArray[np.signedinteger],
                         occ_now: List[int]) -> SwapPartner:
    adjacency = graph.neighbours
    swap_required, swap_possible = _corridor_checks(graph, goals, dist, occ_now)

    def swap_partner(i: int, best: int, q_from: List[int], q_to: List[int]) -> int:
        here = q_from[i]
        j = occ_now[best]
        if (j != NO_AGENT and j != i and q_to[j] == NO_AGENT
                and swap_required(i, j, here, q_from[j]) and swap_possible(q_from[j], here)):
            return j
        # clearing: an agent behind i that i would otherwise have to push through the corridor
        if best != here:
            for u in adjacency[here]:
                k = occ_now[u]
                if (k != NO_AGENT and best != q_from[k]
                        and swap_required(k, i, here, best) and swap_possible(best, here)):
                    return k
        return NO_AGENT

    return swap_partner


def _planner(ranked: List[List[int]], occ_now: List[int], occ_next: List[int], sentinel: int,
             swap_partner: Optional[SwapPartner]) -> Callable[[int, List[int], List[int]], bool]:
    """plan(agent, q_from, q_to): PIBT's recursive choice of one agent's next vertex."""

    def plan(i: int, q_from: List[int], q_to: List[int]) -> bool:
        here = q_from[i]
        cands = ranked[i]
        partner = NO_AGENT
        if swap_partner is not None:
            partner = swap_partner(i, cands[0], q_from, q_to)
            if partner != NO_AGENT:
                cands = cands[::-1]
        first = True
        for u in cands:
            if u == sentinel:          # padding: last in rank order, first when reversed
                if partner == NO_AGENT:
                    break
                continue
            if occ_next[u] != NO_AGENT:
                first = False
                continue
            j = occ_now[u]
            if j != NO_AGENT and q_to[j] == here:
                first = False
                continue
            occ_next[u] = i
            q_to[i] = u
            if j != NO_AGENT and u != here and q_to[j] == NO_AGENT and not plan(j, q_from, q_to):
                first = False
                continue
            if first and partner != NO_AGENT and q_to[partner] == NO_AGENT and occ_next[here] == NO_AGENT:
                occ_next[here] = partner
                q_to[partner] = here
            return True
        occ_next[here] = i
        q_to[i] = here
        return False

    return plan


def _rotation_finder(n_agents: int, occ_now: List[int]) -> Callable[[List[int], List[int]], bool]:
    """rotates(q_from, q_to): does a cycle of agents each enter the vertex the next one leaves?"""

    def rotates(q_from: List[int], q_to: List[int]) -> bool:
        # occ_now is set by the caller
        state = [0] * n_agents          # 0 unseen, 1 on the current walk, 2 done
        for a in range(n_agents):
            walk = []
            b = a
            while b != NO_AGENT and state[b] == 0:
                state[b] = 1
                walk.append(b)
                nxt = occ_now[q_to[b]] if q_to[b] != q_from[b] else NO_AGENT
                b = nxt if nxt != b else NO_AGENT
            if b != NO_AGENT and state[b] == 1:
                return True
            for c in walk:
                state[c] = 2
        return False

    return rotates


class RecursionRoom:
    """Context that lets priority inheritance recurse once per agent (chains can be N long).

    CPython 3.11 runs Python-to-Python calls without growing the C stack, so raising the
    limit for the search is safe; the old limit is restored on exit.
    """

    def __init__(self, agents: int):
        self.needed = agents + 200
        self.saved = 0

    def __enter__(self) -> "RecursionRoom":
        self.saved = sys.getrecursionlimit()
        if self.saved < self.needed + self.saved // 2:
            sys.setrecursionlimit(self.needed + self.saved)
        return self

    def __exit__(self, *exc: object) -> None:
        sys.setrecursionlimit(self.saved)
