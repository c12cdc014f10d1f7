"""TrajectoryTable: the continuous-time counterpart of the grid backend's ReservationTable.

Each robot holds a trajectory (timed poses): a path, or a standing (one pose, held for good) before
its first plan, after its arrival, after park or cancel. Before its first pose a robot stands on
it and after its last one it parks there for good (trajectory.py), so every robot in the table
holds the place where it is at every instant. The rules are the grid backend's: priority is the
order of reservation, a robot joins at any time (planning starts at the table's base time or
later), a robot reaching a pose releases everything before it, reaching its last pose makes it a
standing, and the base time (the earliest time still reserved by a path) never moves backwards.
"""
from __future__ import annotations

import math
from itertools import pairwise
from typing import Collection, Dict, List, Optional, Set, Tuple

from .geometry import allowed_distance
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
        self._arrived: Dict[str, float] = {}   # standing after arriving: the arrival time
        self._base = 0.0

    def copy(self) -> "TrajectoryTable":
        out = TrajectoryTable(self.safety_distance)
        out._trajectories = dict(self._trajectories)     # trajectories never change
        out._standing = set(self._standing)
        out._arrived = dict(self._arrived)
        out._base = self._base
        return out

    # --- queries ---------------------------------------------------------------------------
    @property
    def robots(self) -> List[str]:
        return list(self._trajectories)

    @property
    def base_time(self) -> float:
        """The earliest time still reserved, never moving backwards (0 for a fresh table)."""
        return self._base

    def trajectory(self, robot: str) -> Optional[Trajectory]:
        return self._trajectories.get(robot)

    def is_standing(self, robot: str) -> bool:
        return robot in self._standing

    def arrived_at(self, robot: str) -> Optional[float]:
        return self._arrived.get(robot)

    @property
    def standing_robots(self) -> List[str]:
        return sorted(self._standing)

    def others(self, robot: str, overruled: Collection[str] = ()) -> List[Tuple[str, Trajectory]]:
        """Every other robot's trajectory, without the standings of the `overruled` robots."""
        return [(r, t) for r, t in self._trajectories.items()
                if r != robot and not (r in overruled and r in self._standing)]

    def users_near(self, point: Tuple[float, float], robot: str = "",
                   distance: Optional[float] = None) -> Set[str]:
        """Robots other than `robot` whose trajectories come within `distance` (default the
        safety distance) of `point` from the base time on."""
        d = self.safety_distance if distance is None else distance
        return {r for r, t in self._trajectories.items()
                if r != robot and t.min_distance_after(self._base, point) < d - 1e-9}

    def first_conflict(self, robot: str, trajectory: Trajectory,
                       overruled: Collection[str] = ()) -> Optional[str]:
        """Why `trajectory` may not be reserved for `robot` (None if it may): another robot's
        disc comes closer than the safety distance while both move or one is parked. The
        standings of the `overruled` robots do not count (they are given yield moves)."""
        for other, theirs in self.others(robot, overruled):
            reason = self._conflict_with(trajectory, other, theirs)
            if reason is not None:
                return reason
        return None

    def conflicting(self, robot: str, trajectory: Trajectory) -> Set[str]:
        """The other robots, standings not counted (those are overruled and given yield moves,
        nav/core.py), that `trajectory` of `robot` would conflict with were it restored now."""
        return {other for other, theirs in self.others(robot, self._standing)
                if self._conflict_with(trajectory, other, theirs) is not None}

    def _conflict_with(self, trajectory: Trajectory, other: str,
                       theirs: Trajectory) -> Optional[str]:
        first = trajectory.poses[0]
        safety = self.safety_distance
        if theirs.end_time <= trajectory.start_time:
            # standing still already: a robot stopped too near it may leave, not come nearer
            safety = allowed_distance(safety, math.dist(theirs.goal, (first.x, first.y)))
        if trajectory.start_time > self._base:
            d = theirs.min_distance_to_motion(self._base, trajectory.start_time,
                                              (first.x, first.y), (first.x, first.y))
            if d < safety - 1e-9:
                return ("holds its start (%.2f, %.2f) from t=%.2f s but %s comes within "
                        "%.3f m" % (first.x, first.y, self._base, other, d))
        for a, b in pairwise(trajectory.poses):
            d = theirs.min_distance_to_motion(a.time, b.time, (a.x, a.y), (b.x, b.y))
            if d < safety - 1e-9:
                return ("comes within %.3f m of %s between t=%.2f and t=%.2f s (safety "
                        "distance %.2f m)" % (d, other, a.time, b.time, self.safety_distance))
        d = theirs.min_distance_after(trajectory.end_time, trajectory.goal)
        if d < safety - 1e-9:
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
        self._arrived.pop(robot, None)

    def stand(self, robot: str, x: float, y: float, yaw: float, time: float,
              arrived: Optional[float] = None) -> Set[str]:
        """`robot` stands at (x, y) from `time` on, for good, replacing whatever it held.
        Forced: a robot stands where it stands. Returns the other robots that pass or park
        within the safety distance from then on (they must replan)."""
        self._trajectories.pop(robot, None)
        conflicts = self.users_near((x, y), robot)
        self._trajectories[robot] = Trajectory([TimedPose(time, x, y, yaw)])
        self._standing.add(robot)
        if arrived is None:
            self._arrived.pop(robot, None)
        else:
            self._arrived[robot] = arrived
        return conflicts

    def release_before(self, robot: str, time: float) -> bool:
        """`robot` has reached its pose at `time`: drop what it reserved before; at the end of
        its trajectory it stands on its goal."""
        traj = self._trajectories.get(robot)
        if traj is None or robot in self._standing:
            return False
        if time >= traj.end_time - 1e-9:
            last = traj.poses[-1]
            self.stand(robot, last.x, last.y, last.yaw, self._base, arrived=traj.end_time)
            self._advance_base(traj.end_time)
            return True
        self._trajectories[robot] = traj.trimmed_before(time)
        self._advance_base(time)
        return True

    def take(self, robot: str) -> Optional[Tuple[Trajectory, bool, Optional[float]]]:
        """Remove and return what `robot` holds (None if nothing)."""
        traj = self._trajectories.pop(robot, None)
        if traj is None:
            return None
        taken = (traj, robot in self._standing, self._arrived.pop(robot, None))
        self._standing.discard(robot)
        return taken

    def restore(self, robot: str, taken: Tuple[Trajectory, bool, Optional[float]]) -> None:
        traj, standing, arrived = taken
        self._trajectories[robot] = traj
        (self._standing.add if standing else self._standing.discard)(robot)
        if arrived is not None:
            self._arrived[robot] = arrived

    def _advance_base(self, released_time: float) -> None:
        # a standing robot reports nothing: it must not pin the base
        kept = [t.start_time for r, t in self._trajectories.items() if r not in self._standing]
        earliest = min(kept) if kept else max(released_time, self._base)
        if earliest > self._base and math.isfinite(earliest):
            self._base = earliest
