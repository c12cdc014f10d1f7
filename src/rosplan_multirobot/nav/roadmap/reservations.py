"""TrajectoryTable: the continuous-time counterpart of the grid backend's ReservationTable.

Each planned robot holds its whole trajectory (timed poses) and, after its last pose, its goal
for good (parking) until it is released, replanned or cancelled. The rules are the grid
backend's: priority is the order of reservation, a robot joins at any time (planning starts at
the table's base time or later), a robot reaching a pose releases everything before it, and the
base time (the earliest time still reserved) never moves backwards. A robot known to stand
somewhere before it has asked for a path (stand()) holds a one-pose trajectory there, for good,
until its first plan replaces it; standings do not hold back the base time.
"""
from __future__ import annotations

import math
from itertools import pairwise
from typing import Collection, Dict, List, Optional, Set, Tuple

from .trajectory import TimedPose, Trajectory


class ReservationConflict(ValueError):
    """A trajectory would come closer than the safety distance to another robot's."""


class TrajectoryTable:
    def __init__(self, safety_distance: float):
        if safety_distance <= 0:
            raise ValueError("safety distance must be positive, got %r" % safety_distance)
        self.safety_distance = safety_distance
        self._trajectories: Dict[str, Trajectory] = {}
        self._standing: Set[str] = set()    # robots whose trajectory is a standing
        self._base = 0.0

    # --- queries ---------------------------------------------------------------------------
    @property
    def robots(self) -> List[str]:
        return list(self._trajectories)

    @property
    def base_time(self) -> float:
        """The earliest time still reserved, never moving backwards (0 for a fresh table)."""
        return self._base

    @property
    def last_time(self) -> float:
        """No robot moves after this time (they all stand parked from then on)."""
        return max((t.end_time for t in self._trajectories.values()), default=self._base)

    def trajectory(self, robot: str) -> Optional[Trajectory]:
        return self._trajectories.get(robot)

    def is_standing(self, robot: str) -> bool:
        return robot in self._standing

    @property
    def standing_robots(self) -> List[str]:
        return sorted(self._standing)

    def others(self, robot: str, overruled: Collection[str] = ()) -> List[Tuple[str, Trajectory]]:
        """Every other robot's trajectory, without the standings of the `overruled` robots."""
        return [(r, t) for r, t in self._trajectories.items()
                if r != robot and not (r in overruled and r in self._standing)]

    def first_conflict(self, robot: str, trajectory: Trajectory,
                       overruled: Collection[str] = ()) -> Optional[str]:
        """Why `trajectory` may not be reserved for `robot` (None if it may): another robot's
        disc comes closer than the safety distance while both move or one is parked. The
        standings of the `overruled` robots do not count (they must get out of the way)."""
        for other, theirs in self.others(robot, overruled):
            for a, b in pairwise(trajectory.poses):
                d = theirs.min_distance_to_motion(a.time, b.time, (a.x, a.y), (b.x, b.y))
                if d < self.safety_distance - 1e-9:
                    return ("comes within %.3f m of %s between t=%.2f and t=%.2f s (safety "
                            "distance %.2f m)" % (d, other, a.time, b.time, self.safety_distance))
            d = theirs.min_distance_after(trajectory.end_time, trajectory.goal)
            if d < self.safety_distance - 1e-9:
                return ("parks at (%.2f, %.2f) from t=%.2f s but %s passes within %.3f m"
                        % (trajectory.goal[0], trajectory.goal[1], trajectory.end_time, other, d))
        return None

    # --- updates ---------------------------------------------------------------------------
    def reserve(self, robot: str, trajectory: Trajectory, overruled: Collection[str] = ()) -> None:
        """Hold `trajectory` for `robot`, replacing its previous one (or its standing); raises
        ReservationConflict (table unchanged) if it conflicts with another robot's."""
        reason = self.first_conflict(robot, trajectory, overruled)
        if reason is not None:
            raise ReservationConflict("robot %s: %s" % (robot, reason))
        self._trajectories[robot] = trajectory
        self._standing.discard(robot)

    def stand(self, robot: str, x: float, y: float, yaw: float, time: float) -> None:
        """`robot`, which has no path yet, stands at (x, y) from `time` on, for good, until its
        first reservation replaces the standing; raises ReservationConflict (table unchanged)
        if another robot passes or parks within the safety distance from then on."""
        standing = Trajectory([TimedPose(time, x, y, yaw)])
        reason = self.first_conflict(robot, standing)
        if reason is not None:
            raise ReservationConflict("robot %s: %s" % (robot, reason))
        self._trajectories[robot] = standing
        self._standing.add(robot)

    def release_before(self, robot: str, time: float) -> bool:
        """`robot` has reached its pose at `time`: drop what it reserved before."""
        traj = self._trajectories.get(robot)
        if traj is None or robot in self._standing:
            return False
        self._trajectories[robot] = traj.trimmed_before(time)
        self._advance_base(time)
        return True

    def cancel(self, robot: str) -> bool:
        self._standing.discard(robot)
        return self._trajectories.pop(robot, None) is not None

    def _advance_base(self, released_time: float) -> None:
        # a standing robot reports nothing before it has a path: it must not pin the base
        kept = [t.start_time for r, t in self._trajectories.items() if r not in self._standing]
        earliest = min(kept) if kept else released_time
        if earliest > self._base and math.isfinite(earliest):
            self._base = earliest
