"""Queues at busy waypoints: a robot sent to a waypoint whose every slot is held for good by
other robots (standing there, or planned to end there) waits its turn instead of failing.

The task planner models no occupancy, so a plan may send a robot to a waypoint that another
robot still occupies and leaves later with its own next action. Refusing the path (BLOCKED)
would make the goto retry a few times and fail its action. Instead nav answers QUEUED: the robot
joins the waypoint's queue, first come first served (as Open-RMF's reservation node queues robots
at a busy destination), and waits at the nearest cell to the waypoint that no reservation uses and
that is no waypoint's slot and no door cell (the answer carries the path there), or where it
stands when that cell is such a place already or none can be reached. It asks again from there;
a request for a waypoint whose queue has another robot ahead is answered QUEUED without a search,
so the waypoint goes to the robots in the order they came.

A place in a queue lasts while its robot keeps asking: it is given up when the robot gets a path
(to anywhere), asks for another goal, cancels or parks, or has not asked for `stale` seconds of
the planning clock (a robot whose action was cancelled while it waited must not hold the others
back for good).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Set, Tuple

from .backend import Backend
from .cells import NEIGHBOURS, Cell
from .navigator import NavAnswer, Outcome, PlanRequest, as_cell


@dataclass
class WaypointQueues:
    """Per goal cell, the robots waiting for it in the order they came (pure bookkeeping)."""
    stale: float = 60.0
    # s a freed goal stays promised to the robots ahead in its queue: they ask every 2 s, and a
    # robot that does not come must not hold the others back
    promise: float = 5.0
    _order: Dict[Cell, List[str]] = field(default_factory=dict)
    _asked: Dict[str, Tuple[Cell, float]] = field(default_factory=dict)  # robot -> goal, when
    _free_since: Dict[Cell, float] = field(default_factory=dict)

    def expire(self, now: float) -> None:
        for robot, (_, when) in list(self._asked.items()):
            if now - when > self.stale:
                self.leave(robot)

    def ahead(self, robot: str, goal: Cell, now: float, free: bool = False) -> List[str]:
        """The robots before `robot` in `goal`'s queue (all of it when `robot` is not in it)
        that it must let go first; `free`: whether a slot of the goal is free now (then only
        for `promise` s from when it was first found free)."""
        self.expire(now)
        order = self._order.get(goal, [])
        if not free:
            self._free_since.pop(goal, None)
        elif now - self._free_since.setdefault(goal, now) > self.promise:
            return []
        return order[:order.index(robot)] if robot in order else list(order)

    def join(self, robot: str, goal: Cell, now: float) -> int:
        """`robot` waits for `goal` (keeping its place when it waits for it already; leaving
        the queue of another goal); its place, 1 first."""
        held = self._asked.get(robot)
        if held is not None and held[0] != goal:
            self.leave(robot)
        order = self._order.setdefault(goal, [])
        if robot not in order:
            order.append(robot)
        self._asked[robot] = (goal, now)
        return order.index(robot) + 1

    def leave(self, robot: str) -> None:
        held = self._asked.pop(robot, None)
        if held is None:
            return
        order = self._order.get(held[0], [])
        if robot in order:
            order.remove(robot)
        if not order:
            self._order.pop(held[0], None)
            self._free_since.pop(held[0], None)

    def waiting(self) -> Dict[Cell, List[str]]:
        """goal cell -> the robots waiting for it, first come first."""
        return {goal: list(order) for goal, order in self._order.items()}


class QueueRules(Backend):
    """When a request waits in a queue, and where (the rule of the module doc)."""
    WAITING_PLACES_SEARCHED = 60      # cells looked at from the goal, nearest first
    WAITING_PLACES_TRIED = 3          # paths tried to the nearest of them

    queues: WaypointQueues

    def _goal_holders(self, r: PlanRequest) -> Tuple[str, ...]:
        """The other robots holding every cell the request may end on for good, sorted; empty
        when one of them is free (or is a wall or a closed door: not a queue's business)."""
        goal = as_cell(r.goal)
        holders: Set[str] = set()
        for cell in self.slots.get(goal) or (goal,):
            if self._blocked_cell(cell):
                continue
            who = self._holder_of(cell, r.robot)
            if who is None:
                return ()
            holders.add(who)
        return tuple(sorted(holders))

    def _queue_answer(self, r: PlanRequest, holders: Tuple[str, ...], ahead: List[str],
                      now: float, refused: str = "") -> NavAnswer:
        """Join the goal's queue and answer QUEUED, with a path to the waiting place when the
        robot is not at one (module doc); `refused`: why the path to the goal was refused.
        Call with the lock held, outside any batch."""
        goal = as_cell(r.goal)
        holders = holders or self._goal_holders(r)
        place = self.queues.join(r.robot, goal, now)
        why = " and ".join(part for part in (
            "held for good by %s" % ", ".join(holders) if holders else "",
            "promised to %s first" % ", ".join(ahead) if ahead else "") if part)
        msg = "robot %s: cell %s is %s: queued for it (place %d)" % (
            r.robot, list(goal), why, place)
        if refused:
            msg += " [%s]" % refused
        blocking = tuple(sorted(set(holders) | set(ahead)))
        places = self._waiting_places(r)
        if as_cell(r.start) in places[:self.WAITING_PLACES_TRIED] or not places:
            return NavAnswer(Outcome.QUEUED, msg + ", waits where it stands", blocking=blocking)
        for cell in places[:self.WAITING_PLACES_TRIED]:
            answer = self._plan_alone(PlanRequest(r.robot, r.start, r.heading, cell))
            if answer.success:
                return NavAnswer(Outcome.QUEUED, "%s, waits at %s (%s)" % (
                    msg, list(cell), answer.message), answer.steps, blocking, answer.waited,
                    answer.expansions, answer.yields)
        return NavAnswer(Outcome.QUEUED, msg + ", waits where it stands (no waiting place "
                         "reachable)", blocking=blocking)

    def _waiting_places(self, r: PlanRequest) -> List[Cell]:
        """Cells near the goal (breadth first from it) where `r.robot` may wait: free, no
        waypoint's slot or door cell, and used by no other robot's reservation."""
        goal = as_cell(r.goal)
        slotted = {c for cells in self.slots.values() for c in cells} | set(self.slots) | \
            {tuple(c) for c in getattr(self.world, "waypoints", {}).values()}
        doors = {c for d in getattr(self.world, "doors", {}).values() for c in d.cells}
        seen, todo = {goal}, deque([goal])
        places: List[Cell] = []
        while todo and len(seen) <= self.WAITING_PLACES_SEARCHED:
            cell = todo.popleft()
            if (cell not in slotted and cell not in doors and cell != goal
                    and not self._used_by_other(cell, r.robot)
                    and not self._held_by_other(cell, r.robot)):
                places.append(cell)
            for dx, dy in NEIGHBOURS:
                n = (cell[0] + dx, cell[1] + dy)
                if n not in seen and 0 <= n[0] < self.world.width and \
                        0 <= n[1] < self.world.height and not self._blocked_cell(n):
                    seen.add(n)
                    todo.append(n)
        return places

    def _plan_alone(self, r: PlanRequest) -> NavAnswer:
        raise NotImplementedError

    def _holder_of(self, cell: Cell, robot: str) -> Optional[str]:
        """Another robot that holds `cell` for good (parks or stands there), or None."""
        raise NotImplementedError
