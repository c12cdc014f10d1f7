"""Planner portfolios: several planner templates run side by side on one problem, and the valid
plan with the shortest makespan is the answer.

A portfolio is named like a template (``~planner_command portfolio``). Its members are
templates whose searches end by themselves (a first plan, or a search bounded by LPG's restarts
and search steps), never by a CPU-time or wall-time budget, so the plan a problem gets does not
depend on how loaded the machine is: the members' wall-clock ``timeout`` is only a safety net.
Which member wins is decided on the plans alone (shortest makespan, ties to the member listed
first), not on which one finished first.

When the problem has a makespan lower bound (planning/bounds.py) and a member's valid plan
reaches it, no other member can return a shorter plan: the plans that reach the bound count as
equally short (the member listed first among them wins), and once every member listed before the
first one at the bound has ended, the members still running are stopped. The plan chosen is the
one the portfolio would choose if every member ran to its end, so stopping early depends on the
plans alone, never on time.
"""
from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

from .bounds import NO_BOUND, MakespanBound

# Two plans whose makespans differ by less than this are equally good (planners separate
# happenings by 0.0001 to 0.001 s, which must not decide between two otherwise equal plans).
MAKESPAN_TIE = 1e-6


@dataclass(frozen=True)
class Portfolio:
    """Templates (names or command lines) run side by side; on equal makespans the one listed
    first wins."""
    members: Tuple[str, ...]


@dataclass(frozen=True)
class Candidate:
    """What one member of a portfolio returned."""
    command: str
    ok: bool
    makespan: float
    planning_time: float
    reason: str = ""


PORTFOLIOS: Dict[str, Portfolio] = {
    "portfolio": Portfolio(("kairos_first", "lpg_bounded")),
}


def portfolio_named(command: str) -> Optional[Portfolio]:
    """The portfolio a planner command names, or None for a template or command line."""
    return PORTFOLIOS.get((command or "").strip())


def best_candidate(candidates: Sequence[Candidate],
                   bound: MakespanBound = NO_BOUND) -> Optional[int]:
    """Index of the valid plan with the shortest makespan (ties: the earliest listed), or None
    when no member found a valid plan. Plans that reach ``bound`` are equally short."""
    best: Optional[int] = None
    for index, candidate in enumerate(candidates):
        if not candidate.ok:
            continue
        if best is None or (_score(candidate, bound)
                            < _score(candidates[best], bound) - MAKESPAN_TIE):
            best = index
    return best


def settled(candidates: Sequence[Optional[Candidate]], bound: MakespanBound) -> Optional[int]:
    """Index of the member whose plan the portfolio takes whatever the members still running
    (None in ``candidates``) would return: the first listed with a valid plan at ``bound``,
    once every member listed before it has ended. None while that is not yet known."""
    for index, candidate in enumerate(candidates):
        if candidate is None:
            return None
        if candidate.ok and bound.reached(candidate.makespan):
            return index
    return None


def _score(candidate: Candidate, bound: MakespanBound) -> float:
    return bound.value if bound.reached(candidate.makespan) else candidate.makespan


def summary(candidates: Sequence[Candidate], chosen: Optional[int]) -> str:
    """One line naming the chosen member and what every member returned."""
    parts = []
    for index, candidate in enumerate(candidates):
        outcome = ("makespan %.3f s in %.2f s" % (candidate.makespan, candidate.planning_time)
                   if candidate.ok else "no plan (%s)" % candidate.reason)
        parts.append("%s%s: %s" % (candidate.command, " (chosen)" if index == chosen else "",
                                   outcome))
    return "; ".join(parts)
