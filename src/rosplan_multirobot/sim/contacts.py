"""Contact monitoring, the collision metric of every scenario: which bodies touched, when, how
deep, and how close any two robots came.

A contact "starts" when a pair of bodies touches after having been apart for at least
release_time; a pair that keeps touching (a robot sliding along a wall) or flickers between
physics steps is one contact, not one per step.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, cast

Point3 = Tuple[float, float, float]


@dataclass(frozen=True)
class Contact:
    stamp: float
    body_a: str          # always a robot
    body_b: str          # a robot, "wall" or "door_<name>"
    position: Tuple[float, float, float]
    penetration: float   # m, >= 0

    @property
    def robot_robot(self) -> bool:
        return not (self.body_b == "wall" or self.body_b.startswith("door_"))

    def describe(self) -> str:
        return "contact at t=%.2f s: %s - %s at (%.2f, %.2f), penetration %.4f m" % (
            self.stamp, self.body_a, self.body_b, self.position[0], self.position[1],
            self.penetration)


class ContactMonitor:
    def __init__(self, release_time: float = 0.2):
        self.release_time = release_time
        self._last_seen: Dict[Tuple[str, str], float] = {}
        self._pending: List[Contact] = []
        self.events: List[Contact] = []
        # kept as contacts start: a node summarises several times a second, however long it ran
        self._robot_robot = 0
        self.worst_penetration = 0.0
        self.min_robot_gap = math.inf           # centre distance minus both radii, m
        self.min_robot_gap_pair: Optional[Tuple[str, str]] = None
        self.min_robot_gap_time: Optional[float] = None

    def observe(self, now: float, touching: Iterable[Tuple[str, str, Sequence[float], float]]) -> None:
        """touching: (body_a, body_b, position, penetration) for every pair touching this step,
        one entry per pair (its deepest point). Tuples, not Contacts: most entries continue a
        contact already reported, and this runs every physics step."""
        for a, b, position, penetration in touching:
            key = (a, b)
            last = self._last_seen.get(key)
            if last is None or now - last > self.release_time:
                contact = Contact(now, a, b, cast(Point3, tuple(position)), max(0.0, penetration))
                self._pending.append(contact)
                self.events.append(contact)
                self._robot_robot += contact.robot_robot
            self._last_seen[key] = now
            if penetration > self.worst_penetration:
                self.worst_penetration = penetration

    def observe_gap(self, now: float, gap: float, pair: Tuple[str, str]) -> None:
        if gap < self.min_robot_gap:
            self.min_robot_gap = gap
            self.min_robot_gap_pair = pair
            self.min_robot_gap_time = now

    @property
    def has_pending(self) -> bool:
        """Contacts started since the last drain (a look that costs nothing when none did)."""
        return bool(self._pending)

    def drain(self) -> List[Contact]:
        """Contacts started since the last drain (for publishing as they happen)."""
        out, self._pending = self._pending, []
        return out

    def summary(self) -> Dict[str, Any]:
        finite = math.isfinite(self.min_robot_gap)
        return {
            "contacts": len(self.events),
            "robot_robot": self._robot_robot,
            "robot_wall": len(self.events) - self._robot_robot,
            "worst_penetration": round(self.worst_penetration, 6),
            "min_robot_distance": round(self.min_robot_gap, 6) if finite else None,
            "min_robot_distance_pair": list(self.min_robot_gap_pair or []),
            "min_robot_distance_time": self.min_robot_gap_time,
            "first_contact": (None if not self.events else
                              {"stamp": self.events[0].stamp, "body_a": self.events[0].body_a,
                               "body_b": self.events[0].body_b}),
        }

    def summary_json(self) -> str:
        return json.dumps(self.summary(), sort_keys=True)

    def summary_line(self) -> str:
        s = self.summary()
        gap = "n/a" if s["min_robot_distance"] is None else "%.3f m" % s["min_robot_distance"]
        return ("contacts: %d (robot-robot %d, robot-wall %d), worst penetration %.4f m, "
                "minimum robot distance %s" % (s["contacts"], s["robot_robot"], s["robot_wall"],
                                               s["worst_penetration"], gap))
