"""Shared waypoints: the cells (slots) robots sent to one waypoint may stop on.

The task planner lets several robots be at one waypoint at once (the PDDL domains model no
occupancy), so a waypoint is a small area, not a cell. Its slots are the world file's explicit
`slots: {waypoint: [[x, y], ...]}` list (the waypoint's cell always included), or else the
waypoint's cell and those of its four neighbours that are free, no door cell and no other
waypoint's cell. nav_multirobot gives a robot sent to the waypoint's cell its cell when nobody
stands there, else the nearest free slot; only when none is free does the robot standing on the
waypoint's cell yield (SlotRules, below). The knowledge base keeps robot_at for the waypoint.

A robot is at a waypoint when it is within `tolerance` (default half a cell) of the centre of one
of the waypoint's slots: the one test behind recovery's robot_at and the check of a dispatch's
`from` (actions/recovery.py).
"""
from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

from ..world import World
from .backend import Backend
from .cells import NEIGHBOURS, Cell
from .navigator import PlanRequest, as_cell


def waypoint_slots(world: Any, name: str) -> Tuple[Cell, ...]:
    """The slots of waypoint `name`, its own cell first."""
    explicit = getattr(world, "slots", {}).get(name)
    if explicit:
        return tuple(explicit)
    cell = world.waypoints[name]
    door_cells = {c for d in world.doors.values() for c in d.cells}
    others = {c for n, c in world.waypoints.items() if n != name}
    slots = [cell]
    for dx, dy in NEIGHBOURS:
        n = (cell[0] + dx, cell[1] + dy)
        if world.in_bounds(n) and n not in world.walls and n not in door_cells and n not in others:
            slots.append(n)
    return tuple(slots)


def goal_slots(world: World) -> Dict[Cell, Tuple[Cell, ...]]:
    """Waypoint cell -> the slots of that waypoint (what nav_multirobot may give a robot asking
    for that cell)."""
    return {cell: waypoint_slots(world, name) for name, cell in world.waypoints.items()}


def slot_distance(world: Any, name: str, x: float, y: float) -> float:
    """Metres from (x, y) to the nearest slot centre of waypoint `name`."""
    best = math.inf
    for cell in waypoint_slots(world, name):
        cx, cy = world.cell_center(cell)
        best = min(best, math.hypot(cx - x, cy - y))
    return best


def at_waypoint(world: Any, name: str, x: float, y: float, tolerance: Optional[float] = None) -> bool:
    """Whether a robot at (x, y) is at waypoint `name` (within `tolerance` m of a slot centre;
    default half a cell)."""
    if name not in world.waypoints:
        return False
    tol = world.resolution / 2 if tolerance is None else tolerance
    return slot_distance(world, name, x, y) <= tol + 1e-9


def waypoints_near(world: Any, x: float, y: float, tolerance: Optional[float] = None) -> List[str]:
    """The waypoints a robot at (x, y) is at, nearest slot first (ties: the waypoint whose own
    cell is nearer, then by name); empty when it is farther than `tolerance` from every slot."""
    tol = world.resolution / 2 if tolerance is None else tolerance
    found = []
    for name in sorted(world.waypoints):
        d = slot_distance(world, name, x, y)
        if d <= tol + 1e-9:
            cx, cy = world.cell_center(world.waypoints[name])
            found.append((round(d, 9), math.hypot(cx - x, cy - y), name))
    return [name for _, _, name in sorted(found)]


def waypoint_at_pose(world: Any, x: float, y: float, tolerance: Optional[float] = None,
                     prefer: Sequence[str] = ()) -> Optional[str]:
    """The waypoint a robot at (x, y) is at (one of `prefer` first, e.g. the robot_at the
    knowledge base already has), or None when it is at none."""
    near = waypoints_near(world, x, y, tolerance)
    for name in prefer:
        if name in near:
            return name
    return near[0] if near else None


class SlotRules(Backend):
    """Where a request for a waypoint's cell may end (the rule of the module doc)."""
    def _goal_order(self, r: PlanRequest) -> List[Cell]:
        """Where the request may end: the goal, or for a waypoint's cell its free slots (the
        waypoint's cell first, then nearest the start), then the waypoint's cell whatever
        stands there."""
        slots = self.slots.get(as_cell(r.goal))
        if not slots:
            return [as_cell(r.goal)]
        free = [c for c in slots if not self._blocked_cell(c) and not self._held_by_other(c, r.robot)]
        head = [c for c in free if c == as_cell(r.goal)]
        rest = sorted((c for c in free if c != as_cell(r.goal)),
                      key=lambda c: (abs(c[0] - r.start[0]) + abs(c[1] - r.start[1]), c))
        order = (head + rest)[:2]
        if as_cell(r.goal) not in order:
            order.append(as_cell(r.goal))
        return order

    def _complete_goals(self, r: PlanRequest) -> List[Cell]:
        """Where a request may end in the complete search: its goal, then the other slots of
        the goal's waypoint, nearest the start first."""
        goal = as_cell(r.goal)
        rest = sorted((c for c in self.slots.get(goal, ()) if c != goal),
                      key=lambda c: (abs(c[0] - r.start[0]) + abs(c[1] - r.start[1]), c))
        return [goal] + rest
