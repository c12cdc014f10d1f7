"""Metrics of one run from its records (pure: no ROS, no files)."""
from __future__ import annotations

import math
from itertools import combinations, pairwise
from typing import Dict, List, Optional, Tuple

from ..dispatch.ledger import CANCEL_ACTION

ENABLED, SUCCEEDED, FAILED = 1, 2, 10


def action_robot(params: Dict[str, str], robot_keys=("v", "r", "rover", "robot")) -> str:
    for k in robot_keys:
        if k in params:
            return params[k]
    return next(iter(params.values()), "?")


def action_table(run) -> List[dict]:
    """One row per dispatched action (plan_id, action_id): robot, name, parameters, dispatch,
    start (ACTION_ENABLED), end (success or failure) and outcome, times relative to run start."""
    rows: Dict[Tuple[int, int], dict] = {}
    t0 = first_dispatch(run)
    for t, m in run.dispatches:
        if m.name == CANCEL_ACTION:
            continue
        params = {kv.key: kv.value for kv in m.parameters}
        rows.setdefault((m.plan_id, m.action_id), {
            "plan_id": m.plan_id, "action_id": m.action_id, "name": m.name,
            "robot": action_robot(params), "parameters": params,
            "planned_duration": float(m.duration), "dispatch": t - t0, "start": None,
            "end": None, "outcome": "running"})
    for t, f in run.feedback:
        row = rows.get((f.plan_id, f.action_id))
        if row is None:
            continue
        if f.status == ENABLED and row["start"] is None:
            row["start"] = t - t0
        elif f.status in (SUCCEEDED, FAILED) and row["end"] is None:
            row["end"] = t - t0
            row["outcome"] = "succeeded" if f.status == SUCCEEDED else "failed"
    return sorted(rows.values(), key=lambda r: (r["dispatch"], r["plan_id"], r["action_id"]))


def first_dispatch(run) -> float:
    times = [t for t, m in run.dispatches if m.name != CANCEL_ACTION]
    return min(times) if times else run.start


def path_length(track: List[Tuple[float, float, float]]) -> float:
    return sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in pairwise(track))


def planned_length(steps) -> float:
    pts = [(s.pose.x, s.pose.y) for s in steps]
    return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in pairwise(pts))


def interpolate(track, t) -> Optional[Tuple[float, float]]:
    """Position on a (t, x, y) track at time t, None outside it."""
    if not track or t < track[0][0] or t > track[-1][0]:
        return None
    lo, hi = 0, len(track) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if track[mid][0] <= t:
            lo = mid
        else:
            hi = mid
    a, b = track[lo], track[hi]
    if b[0] == a[0]:
        return a[1], a[2]
    u = (t - a[0]) / (b[0] - a[0])
    return a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2])


def robot_distances(tracks: Dict[str, list], dt: float = 0.1):
    """Times and, per pair of robots, their centre distance (sampled every dt)."""
    names = sorted(tracks)
    if len(names) < 2:
        return [], {}
    start = max(tracks[n][0][0] for n in names)
    end = min(tracks[n][-1][0] for n in names)
    times, pairs = [], {p: [] for p in combinations(names, 2)}
    t = start
    while t <= end:
        pos = {n: interpolate(tracks[n], t) for n in names}
        times.append(t)
        for a, b in pairs:
            pairs[(a, b)].append(math.hypot(pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]))
        t += dt
    return times, pairs


def idle_time(rows, robot, horizon) -> float:
    """Time within [0, horizon] in which `robot` runs no action."""
    spans = sorted((r["start"] if r["start"] is not None else r["dispatch"],
                    r["end"] if r["end"] is not None else horizon)
                   for r in rows if r["robot"] == robot)
    busy, cur_s, cur_e = 0.0, None, None
    for s, e in spans:
        if cur_e is None or s > cur_e:
            if cur_e is not None:
                busy += cur_e - cur_s
            cur_s, cur_e = s, e
        else:
            cur_e = max(cur_e, e)
    if cur_e is not None:
        busy += cur_e - cur_s
    return max(0.0, horizon - busy)


def compute_metrics(run, robot_radius: float = 0.18) -> dict:
    rows = action_table(run)
    ends = [r["end"] for r in rows if r["end"] is not None]
    makespan = max(ends) if ends else 0.0
    final = [m for _, m in run.mission if m.final]
    last = run.mission[-1][1] if run.mission else None
    if final:
        goal = bool(final[-1].goal_achieved)
    else:
        goal = bool(rows) and all(r["outcome"] == "succeeded" for r in rows
                                  if r["plan_id"] == rows[-1]["plan_id"])
    plan_ids = sorted({r["plan_id"] for r in rows})
    robots = sorted({r["robot"] for r in rows} | set(run.ground_truth))
    tracks = run.ground_truth or run.odometry
    times, pairs = robot_distances(tracks)
    pair_min = {"%s-%s" % p: min(v) for p, v in pairs.items() if v}
    min_dist = min(pair_min.values()) if pair_min else None
    # the simulator's /min_robot_distance is the gap between the robots' surfaces
    min_gap = min(d for _, d in run.min_distance) if run.min_distance else None
    robot_set = set(robots)
    rr = [c for _, c in run.contacts if _body_robot(c.body_a, robot_set)
          and _body_robot(c.body_b, robot_set)]
    planned: Dict[str, float] = {}
    for _, p in run.paths:
        planned[p.robot_name] = planned.get(p.robot_name, 0.0) + planned_length(p.steps)
    return {
        "goal_achieved": goal,
        "makespan": round(makespan, 3),
        "actions": rows,
        "actions_succeeded": sum(r["outcome"] == "succeeded" for r in rows),
        "actions_failed": sum(r["outcome"] == "failed" for r in rows),
        "replans": int(last.replans) if last is not None else max(0, len(plan_ids) - 1),
        "plans": len(plan_ids),
        "contacts": len(run.contacts),
        "robot_robot_contacts": len(rr),
        "min_robot_distance": None if min_dist is None else round(min_dist, 3),
        "min_robot_gap": None if min_gap is None else round(min_gap, 3),
        "min_robot_distance_per_pair": {k: round(v, 3) for k, v in pair_min.items()},
        "path_length_executed": {n: round(path_length(t), 3) for n, t in sorted(tracks.items())},
        "path_length_planned": {n: round(v, 3) for n, v in sorted(planned.items())},
        "idle_time": {n: round(idle_time(rows, n, makespan), 3) for n in robots if
                      any(r["robot"] == n for r in rows)},
        "duration_recorded": round(run.end - run.start, 3),
    }


def _body_robot(body: str, robots) -> bool:
    name = body.split("/")[0].split(":")[0]
    return name in robots or name.startswith("robot") or name.startswith("rover")
