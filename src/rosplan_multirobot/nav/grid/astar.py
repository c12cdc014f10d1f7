"""SpaceTimeAStar: one robot's fastest path against a ReservationTable.

States are (motion-model state, step). Every move costs one step, so the cost of a search
node is its step and the first expansion of a (state, step) pair is optimal: a closed set is
enough. The heuristic is the exact static cost-to-go (motion.distances_to), ties go to the
deeper node. The robot may stop at the goal only after the last step anyone else passes
there (it parks there for good), and never enters a cell after another robot parked on it.

From the table's last reserved step on, nothing moves any more: only parked robots remain.
There the exact cost-to-go with parked cells as walls is known by one breadth-first search,
so nodes at or after that step are never expanded: the first one popped is completed along
that distance field. This keeps the search finite and exact without a horizon guess, and
makes an unreachable goal fail after exploring the reserved time window only.
Robots standing where they are before they have a path (ReservationTable.stand) are walls like
parked ones, except those the caller overrules (they must get out of the way when they plan).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from heapq import heappop, heappush
from typing import Collection, Dict, List, Mapping, Optional, Set, Tuple

from ..navigator import Outcome
from .motion import UNREACHABLE, MotionModel
from .reservations import ReservationTable

_TIE = 1 << 32  # larger than any step (int32): f * _TIE - step orders by f, then deepest first


@dataclass
class SearchResult:
    states: Optional[List[int]]   # motion-model state per step from the start step
    start_step: int
    reason: str = ""
    expansions: int = 0
    outcome: Outcome = Outcome.PLANNED
    blocking: Set[str] = field(default_factory=set)   # robots whose reservations were in the way

    @property
    def arrival_step(self) -> int:
        return self.start_step + len(self.states) - 1 if self.states else -1


class SpaceTimeAStar:
    def __init__(self, model: MotionModel):
        self.model = model

    def plan(self, table: ReservationTable, start_state: int, goal_cell: int,
             start_step: int, overruled: Collection[str] = ()) -> SearchResult:
        model = self.model
        cell_of, succ = model.cell_of, model.succ
        hd, _ = model.distances_to(model.grid.cell_of(goal_cell))
        parked = table.held_for_good(overruled)
        refused = _refusal(table, hd, parked, start_state, goal_cell, start_step)
        if refused is not None:
            return refused
        settle = table.last_vertex_step(goal_cell) + 1
        static_from = max(table.last_step, start_step)
        parked_dist = None  # cost-to-go with parked cells as walls, built on first need

        nc, ns = table.num_cells, model.num_states
        vertex, moves = table.vertex, table.moves
        soft = table.soft_claims
        start_code = start_step * ns + start_state
        parent = {start_code: -1}
        closed = set()
        if start_step >= static_from:
            parked_dist = self.model.backward_distances(goal_cell, parked)[0]
        h0 = (hd if parked_dist is None else parked_dist)[start_state]
        heap = [((start_step + h0) * _TIE - start_step, start_code)] if h0 < UNREACHABLE else []
        expansions = 0
        blockers: Set[int] = set()     # vertex keys * 2, parked cells * 2 + 1 refused
        swapped: Set[str] = set()      # robots a move would have swapped with
        while heap:
            code = heappop(heap)[1]
            if code in closed:
                continue
            closed.add(code)
            expansions += 1
            t, s = divmod(code, ns)
            c = cell_of[s]
            if (c == goal_cell and t >= settle) or t >= static_from:
                # settled at the goal, or past the reservations: on along parked_dist, built by now
                rest = None if c == goal_cell and t >= settle else parked_dist
                return SearchResult(self._path(code, parent, ns, rest), start_step, "", expansions)
            nt = t + 1
            vbase = nt * nc
            cbase = nt * ns
            if nt < static_from:
                hn = hd
            else:   # built on first need (a distance per state: never empty)
                hn = parked_dist = parked_dist or self.model.backward_distances(goal_cell, parked)[0]
            for n in succ[s]:
                ncode = cbase + n
                if ncode in parent:
                    continue
                h = hn[n]
                if h >= UNREACHABLE:
                    continue
                m = cell_of[n]
                if vbase + m in vertex:
                    blockers.add((vbase + m) * 2)
                    continue
                p = parked.get(m)
                if p is not None and nt >= p:
                    blockers.add(m * 2 + 1)
                    continue
                claims = soft.get(m)
                if claims is not None and (who := _claimant(claims, nt)) is not None:
                    swapped.add(who)
                    continue
                if m != c and (vbase + m) * nc + c in moves:
                    swapped.add(moves[(vbase + m) * nc + c])
                    continue
                parent[ncode] = code
                heappush(heap, ((nt + h) * _TIE - nt, ncode))
        names = _blocking_names(table, blockers, swapped)
        if not names and parked_dist is not None and parked_dist[start_state] >= UNREACHABLE:
            names = _holders_for_good(table, parked)
        return SearchResult(None, start_step, "no collision-free path: the reservations of "
                            "%s block every way to the goal" % (", ".join(sorted(names)) or
                                                                 "other robots"),
                            expansions, Outcome.BLOCKED, names)

    def _path(self, code: int, parent: Dict[int, int], ns: int, rest: Optional[List[int]]) -> List[int]:
        """The states from the start to node `code`, then on down the distance field `rest`."""
        states = _states_to(code, parent, ns)
        if rest is not None:
            states.extend(self._descend(code % ns, rest))
        return states

    def _descend(self, state: int, dist: List[int]) -> List[int]:
        """The rest of a shortest static path from `state` (exclusive) to the goal."""
        tail = []
        succ = self.model.succ
        while dist[state]:
            want = dist[state] - 1
            state = next(n for n in succ[state] if dist[n] == want)
            tail.append(state)
        return tail


def _refusal(table: ReservationTable, hd: List[int], parked: Mapping[int, int], start_state: int,
             goal_cell: int, start_step: int) -> Optional[SearchResult]:
    """The failure known before any search (goal cut off on the static map or held for good)."""
    if hd[start_state] >= UNREACHABLE:
        return SearchResult(None, start_step, "the goal cannot be reached from the start "
                            "on the static map (walls, closed doors)",
                            outcome=Outcome.DISCONNECTED)
    if goal_cell in parked:
        holder = table.park_owner.get(goal_cell)
        who = holder or table.standing_owner.get(goal_cell)
        return SearchResult(None, start_step, "the goal cell is held for good by %s" % (
            "parked robot %s" % holder if holder else
            "robot %s, standing there without a path" % who),
            outcome=Outcome.BLOCKED, blocking={w for w in (who,) if w is not None})
    return None


def _states_to(code: int, parent: Dict[int, int], ns: int) -> List[int]:
    """The motion-model states from the start to the node `code`, along `parent`."""
    states = []
    while code != -1:
        states.append(code % ns)
        code = parent[code]
    states.reverse()
    return states


def _claimant(claims: Mapping[str, Tuple[int, int]], step: int) -> Optional[str]:
    """The robot whose soft claim [from, until) covers `step`, if any."""
    return next((r for r, (f, u) in claims.items() if f <= step < u), None)


def _holders_for_good(table: ReservationTable, parked: Mapping[int, int]) -> Set[str]:
    return {h for h in (table.holder_for_good(c) for c in parked) if h is not None}


def _blocking_names(table: ReservationTable, blockers: Set[int], swapped: Set[str]) -> Set[str]:
    """The robots behind the refused moves: vertex keys * 2, parked cells * 2 + 1, swaps."""
    names = set(swapped)
    for key in blockers:
        if key & 1:
            cell = key >> 1
            who = table.park_owner.get(cell) or table.standing_owner.get(cell)
        else:
            who = table.vertex.get(key >> 1)
        if who is not None:
            names.add(who)
    return names
