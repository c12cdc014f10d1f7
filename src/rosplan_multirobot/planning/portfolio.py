"""Planner portfolios: several planner templates run side by side on one problem, and the valid
plan with the shortest makespan is the answer.

A portfolio is named like a template (``~planner_command portfolio``). Its members are
templates whose searches end by themselves (a first plan, or a search bounded by LPG's restarts
and search steps), never by a CPU-time or wall-time budget, so the plan a problem gets does not
depend on how loaded the machine is: the members' wall-clock ``timeout`` is only a safety net.
Which member wins is decided on the plans alone (shortest makespan, ties to the member listed
first), not on which one finished first.
"""
from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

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


def best_candidate(candidates: Sequence[Candidate]) -> Optional[int]:
    """Index of the valid plan with the shortest makespan (ties: the earliest listed), or None
    when no member found a valid plan."""
    best: Optional[int] = None
    for index, candidate in enumerate(candidates):
        if not candidate.ok:
            continue
        if best is None or candidate.makespan < candidates[best].makespan - MAKESPAN_TIE:
            best = index
    return best


def summary(candidates: Sequence[Candidate], chosen: Optional[int]) -> str:
    """One line naming the chosen member and what every member returned."""
    parts = []
    for index, candidate in enumerate(candidates):
        outcome = ("makespan %.3f s in %.2f s" % (candidate.makespan, candidate.planning_time)
                   if candidate.ok else "no plan (%s)" % candidate.reason)
        parts.append("%s%s: %s" % (candidate.command, " (chosen)" if index == chosen else "",
                                   outcome))
    return "; ".join(parts)
