"""Keeping timed-pose paths (roadmap backend) in the planned order: the continuous counterpart of
sync.PlanBoard.blockers.

The roadmap plan keeps every two robots at least the safety distance apart at equal plan times;
real robots drift from the plan's timing. The rule, checked before a robot starts the segment
from its pose at step s0 to its next pose at step s1: every other robot that the plan puts within
`distance` of a place this robot occupies during [s0, s1] at an earlier time t' must have passed
t' already (reported a pose with a step above t'). Then whoever the plan sends through a place
first goes through it first, whatever the speeds; dependencies point to strictly earlier plan
times, so they cannot form a cycle in the plan itself (long segments make the check conservative;
the follower's block timeout ends what is left).

Times are in ticks (PathStep.step, the shared time axis), interpolated linearly between poses. A
robot that reported its last pose stands there for good: a segment that comes within `distance`
of it is held with a blocker at an infinite tick (waiting does not help; nav plans around it).

A robot the plan sends through a place after this robot, but whose reported pose is already
there, is out of plan order: this robot's path was planned from a base time that has passed (nav
planned it before that robot's report reached it). Nothing in the order would hold this robot,
so such a robot is a blocker at an infinite tick too (the parked timeout, then a repair plans
again from where the robots are).

A robot reports a pose once it is within its follower's arrive tolerance (8 cm) of it: in the
warehouse the robots were 5-7 cm short of the poses they had reported, 10 cm and more at times.
So a moving robot's progress counts REPORT_LAG ticks (0.1 m at full speed) less: with the plain
progress robot1 followed robot2 down a one-cell aisle 0.44 m behind the poses robot2 reported,
and touched it. A robot at its last pose is not moving; its progress counts in full.
"""
from __future__ import annotations

import math
from itertools import pairwise
from typing import List, Sequence, Tuple

from ..geometry import point_segment_distance, segment_distance
from ..nav.roadmap.geometry import allowed_distance
from .sync import PlanBoard, Pose, Step, pose_of

SAMPLE = 0.25    # ticks between samples of the other robot's trajectory (0.05 s at 0.2 s/tick)
REPORT_LAG = 1.0  # ticks a moving robot may still be behind the pose it reported (module doc)


def latest_earlier_visit(path: Sequence[Step], start: Step, end: Step, distance: float,
                         after: float) -> float:
    """The latest tick t' > `after` at which `path` is within `distance` of a place the segment
    start -> end occupies at a later tick, or -inf if there is none. The other path is sampled
    every SAMPLE ticks, only on its segments that come within `distance` of this one at all."""
    s0, s1 = start.step, end.step
    (ax, ay, _), (bx, by, _) = pose_of(start), pose_of(end)
    a, b = (ax, ay), (bx, by)
    lo = max(after, path[0].step)
    last = path[-1]
    # the other robot's segments, the latest first; after its last pose it stands there
    for k in range(len(path) - 1, -1, -1):
        if k == len(path) - 1:
            p, q, tp, tq = last, last, last.step, math.inf
        else:
            p, q = path[k], path[k + 1]
            tp, tq = p.step, q.step
        hi = min(tq, s1)
        if hi <= lo or tp >= s1:
            if tp <= lo:
                break
            continue
        (px, py, _), (qx, qy, _) = pose_of(p), pose_of(q)
        pp, qp = (px, py), (qx, qy)
        if segment_distance(pp, qp, a, b) >= distance:
            if tp <= lo:
                break
            continue
        span = tq - tp
        t = hi
        while True:
            t = max(t - SAMPLE, tp, lo)
            f = 0.0 if span <= 0 or span == math.inf else (t - tp) / span
            where = (pp[0] + f * (qp[0] - pp[0]), pp[1] + f * (qp[1] - pp[1]))
            # where this robot is at ticks after t during its segment: the part from t on
            tau = max(t, s0)
            g = 0.0 if s1 <= s0 else (tau - s0) / (s1 - s0)
            here = (a[0] + g * (b[0] - a[0]), a[1] + g * (b[1] - a[1]))
            if point_segment_distance(where[0], where[1], here[0], here[1], bx, by) < distance:
                return t
            if t <= max(tp, lo):
                break
        if tp <= lo:
            break
    return -math.inf


def timed_blockers(board: PlanBoard, robot: str, start: Step, end: Step,
                   distance: float) -> List[Tuple[str, float]]:
    """(other robot, tick it must pass) for every robot that keeps `robot` from driving from
    `start` to `end` now. Empty: go. Steps need poses (timed-pose paths)."""
    waiting: List[Tuple[str, float]] = []
    (ax, ay, _), (bx, by, _) = pose_of(start), pose_of(end)
    xmin, xmax, ymin, ymax = min(ax, bx), max(ax, bx), min(ay, by), max(ay, by)
    for other, path in board.paths.items():
        if other == robot or not path:
            continue
        progress = board.progress.get(other, -math.inf)
        if progress >= path[-1].step:
            # standing at its goal for good
            px, py, _ = pose_of(path[-1])
            # a robot already nearer than `distance` (both stopped too close) may leave it
            limit = allowed_distance(distance, math.dist((px, py), (ax, ay)))
            if point_segment_distance(px, py, ax, ay, bx, by) < limit:
                waiting.append((other, math.inf))
            continue
        reported = progress
        # a robot reports a pose up to its arrive tolerance before it is there: its progress
        # counts REPORT_LAG ticks less
        progress -= REPORT_LAG
        box = board.box_from(other, progress)
        if box is not None and (box[2] < xmin - distance or box[0] > xmax + distance
                                or box[3] < ymin - distance or box[1] > ymax + distance):
            continue                  # its whole remaining path is far from this segment
        there = board.reported_step(other)
        if there is not None and out_of_order(start, end, pose_of(there), reported, distance):
            waiting.append((other, math.inf))
            continue
        visit = latest_earlier_visit(path, start, end, distance, progress)
        if visit >= progress:
            waiting.append((other, visit))
    return waiting


def out_of_order(start: Step, end: Step, there: Pose, tick: float, distance: float) -> bool:
    """Whether a robot that reported `there` at `tick` of its path stands within `distance`
    of a place the segment start -> end occupies before `tick`: the plan has this robot there
    first, the other one is there already (the module's doc). The distance is the one a robot
    already nearer may keep (allowed_distance): it may drive away, never nearer."""
    if tick <= start.step:
        return False
    (ax, ay, _), (bx, by, _) = pose_of(start), pose_of(end)
    span = end.step - start.step
    f = 1.0 if span <= 0 else min(1.0, (tick - start.step) / span)
    cx, cy = ax + f * (bx - ax), ay + f * (by - ay)
    limit = allowed_distance(distance, math.dist(there[:2], (ax, ay)))
    return point_segment_distance(there[0], there[1], ax, ay, cx, cy) < limit


def mid_segment_step(start: Step, end: Step, time: float,
                     pose: Pose) -> Step:
    """A Step for a robot between two poses of its path: its plan time `time` (seconds on the
    path's clock, as Step.time) turned into a fractional tick on the shared axis, at `pose`. The
    per-tick check asks timed_blockers about the part of the segment still ahead from here."""
    span = end.time - start.time
    f = 1.0 if span <= 0 else max(0.0, min(1.0, (time - start.time) / span))
    return Step(start.step + f * (end.step - start.step), start.x, start.y, start.heading,
                start.move, time, pose)


def held_by(board: PlanBoard, robot: str, other: str, distance: float) -> bool:
    """Whether `robot`, standing at the pose of its reported progress, is held by `other` before
    its next segment (what its own segment-start check concludes). The board holds both robots'
    paths and progress."""
    path = board.paths.get(robot)
    if not path:
        return False
    progress = board.progress.get(robot, path[0].step)
    for start, end in pairwise(path):
        if start.step >= progress:
            return any(name == other for name, _ in
                       timed_blockers(board, robot, start, end, distance))
    return False                     # at its last pose: parked, it waits on nobody


def without_mutual_waits(board: PlanBoard, robot: str, path: Sequence[Step], progress: float,
                         blockers: List[Tuple[str, float]],
                         distance: float) -> List[Tuple[str, float]]:
    """The blockers `robot` (driving `path`, reported up to `progress`) may wait on mid-segment:
    not those that are themselves held by `robot`. A waits-for edge back to `robot` would close
    a cycle (both stand still until the block timeout); the other one holds at its pose, so
    `robot` drives on and releases it. A blocker at an infinite tick stays: it stands where
    `robot` goes (at its goal, or out of plan order), and driving on would drive into it."""
    if not blockers:
        return blockers
    view = PlanBoard()
    view.paths = dict(board.paths)
    view.progress = dict(board.progress)
    view.paths[robot] = list(path)
    view.progress[robot] = progress
    return [(other, t) for other, t in blockers
            if other != robot and (math.isinf(t) or not held_by(view, other, robot, distance))]
