"""An independent conflict checker for timed trajectories: samples every pair of robots densely in
time (no closed form, unlike the planner) and reports where two discs came closer than the
safety distance, parking included (a robot stands at its goal after its last pose)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise
from typing import Dict, List, Optional, Tuple

from .geometry import FreeSpace
from .trajectory import Trajectory


@dataclass(frozen=True)
class TrajectoryConflict:
    robot_a: str
    robot_b: str
    time: float
    distance: float


@dataclass
class CheckReport:
    conflicts: List[TrajectoryConflict]
    min_distance: float
    min_distance_pair: Tuple[str, str]
    wall_violations: List[Tuple[str, int]]    # (robot, index of the pose starting the bad piece)

    @property
    def ok(self) -> bool:
        return not self.conflicts and not self.wall_violations


def check_trajectories(trajectories: Dict[str, Trajectory], safety_distance: float,
                       sample_step: float = 0.01, free: Optional[FreeSpace] = None,
                       tail: float = 2.0) -> CheckReport:
    """Sample every pair from the later of their start times to `tail` seconds after the last
    arrival. One conflict is reported per pair (its first time). With `free`, every straight
    piece must also keep the robot's clearance from walls."""
    names = sorted(trajectories)
    end = max((t.end_time for t in trajectories.values()), default=0.0) + tail
    conflicts: List[TrajectoryConflict] = []
    best, best_pair = math.inf, ("", "")
    for i, a in enumerate(names):
        ta = trajectories[a]
        for b in names[i + 1:]:
            tb = trajectories[b]
            t = max(ta.start_time, tb.start_time)
            n = int(math.ceil((end - t) / sample_step)) + 1
            found = False
            for k in range(n):
                s = t + k * sample_step
                pa, pb = ta.position(s), tb.position(s)
                d = math.dist(pa, pb)
                if d < best:
                    best, best_pair = d, (a, b)
                if d < safety_distance - 1e-6 and not found:
                    conflicts.append(TrajectoryConflict(a, b, s, d))
                    found = True
    walls: List[Tuple[str, int]] = []
    if free is not None:
        for name in names:
            poses = trajectories[name].poses
            for k, (p, q) in enumerate(pairwise(poses)):
                if not free.segment_free((p.x, p.y), (q.x, q.y)):
                    walls.append((name, k))
    return CheckReport(conflicts, best, best_pair, walls)
