"""Metrics of one run from its records (pure: no ROS, no files).

The robot of an action is its parameter named by the dispatcher's robot parameter key (recorded
in the bag by the dispatcher, or given), by the rule of dispatch/plan.py; an action without that
parameter belongs to no robot (NO_ROBOT).

What an action is comes from the plan, never from the motion recorded during it: its operator's
role in the domain's vocabulary (pddl/vocabulary.py: drive, door or act). A robot's last goal is
the destination (the vocabulary's to_key) of its last drive action, so a door action during which
the robot shuffled aside is not a drive and its door-side parameters are no goal. A robot has
arrived when its last pose is on a slot of that waypoint (nav/slots.py waypoint_at_pose: the test
the scenario tool and recovery use).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from itertools import combinations, pairwise
from typing import TYPE_CHECKING, Any, Dict, Iterable, List, Optional, Sequence, Set, Tuple

from ..dispatch.ledger import CANCEL_ACTION
from ..dispatch.plan import DEFAULT_ROBOT_KEY, robot_of
from ..nav.slots import slot_distance, waypoint_at_pose
from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from ..pddl.vocabulary import Vocabulary
from .palette import natural_sorted

if TYPE_CHECKING:     # bag.py needs the rosbags library; the metrics take any Run-like record
    from ..world import World
    from .bag import Run

Row = Dict[str, Any]                    # one action of action_table
Track = List[Tuple[float, float, float]]     # (t, x, y) poses of a robot

ENABLED, SUCCEEDED, FAILED, PRECONDITION_FALSE = 1, 2, 10, 0
NO_ROBOT = "(no robot)"
# metres between a robot's last pose and the end of its last planned path when there is no world
# to place its goal on (with a world: half a cell from one of the goal waypoint's slots)
ARRIVAL_TOLERANCE = 0.25


class Outcome(str, Enum):
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"   # ended after the dispatcher cancelled it or a newer plan began
    UNFINISHED = "unfinished"  # no end recorded


class KeySource(str, Enum):
    GIVEN = "given"           # --robot-key
    RECORDED = "recorded"     # the dispatcher's latched topic in the bag
    VOCABULARY = "vocabulary"  # not recorded: the domain's vocabulary (a scenario's, --domain)
    DEFAULT = "default"       # none of these: ROSPlan's default key v


class ContactKind(str, Enum):
    ROBOT_ROBOT = "robot-robot"
    ROBOT_WALL = "robot-wall"
    ROBOT_DOOR = "robot-door"
    OTHER = "other"


@dataclass(frozen=True)
class PlanSpan:
    index: int                # 1, 2, ...: the order in which plans were dispatched
    plan_id: int
    first_dispatch: float     # seconds since the run's first dispatch


def resolve_robot_key(run: Run, robot_key: Optional[str] = None) -> Tuple[str, KeySource]:
    if robot_key:
        return robot_key, KeySource.GIVEN
    if getattr(run, "robot_key", None):
        return str(run.robot_key), KeySource.RECORDED
    return DEFAULT_ROBOT_KEY, KeySource.DEFAULT


def action_robot(params: Dict[str, str], robot_key: str = DEFAULT_ROBOT_KEY) -> str:
    robot = robot_of(params, robot_key)
    return NO_ROBOT if robot is None else robot


def _params(msg: Any) -> Dict[str, str]:
    return {kv.key: kv.value for kv in msg.parameters}


def _reason(feedback: Any) -> str:
    """The `reason` an action interface gives with its feedback (ros/adapters/action_interface.py)."""
    for kv in getattr(feedback, "information", None) or []:
        if kv.key == "reason":
            return str(kv.value)
    return ""


def action_table(run: Run, robot_key: str = DEFAULT_ROBOT_KEY,
                 vocabulary: Vocabulary = DEFAULT_VOCABULARY) -> List[Row]:
    """One row per dispatched action (plan_id, action_id): robot, name, role (the operator's in
    the vocabulary: drive, door or act), parameters, dispatch, start (ACTION_ENABLED), end
    (success or failure), outcome and the interface's reason for a failure, times relative to
    the first dispatch. A failure after a cancel_action for the action, or after a newer plan's
    first dispatch, is a cancellation."""
    rows: Dict[Tuple[int, int], Row] = {}
    cancelled_at: Dict[Tuple[int, int], float] = {}
    plan_first: Dict[int, float] = {}
    t0 = first_dispatch(run)
    for t, m in run.dispatches:
        key = (m.plan_id, m.action_id)
        if m.name == CANCEL_ACTION:
            cancelled_at.setdefault(key, t)
            continue
        plan_first.setdefault(m.plan_id, t)
        params = _params(m)
        rows.setdefault(key, {
            "plan_id": m.plan_id, "action_id": m.action_id, "name": m.name,
            "role": vocabulary.role(m.name), "robot": action_robot(params, robot_key),
            "parameters": params, "planned_duration": float(m.duration), "dispatch": t - t0,
            "start": None, "end": None, "outcome": Outcome.UNFINISHED.value, "reason": ""})
    later_plan: Dict[int, Optional[float]] = {}
    for pid, t in plan_first.items():
        later = [u for q, u in plan_first.items() if q != pid and u > t]
        later_plan[pid] = min(later) if later else None
    for t, f in run.feedback:
        key = (f.plan_id, f.action_id)
        row = rows.get(key)
        if row is None:
            continue
        if f.status == ENABLED and row["start"] is None:
            row["start"] = t - t0
        elif f.status in (SUCCEEDED, FAILED, PRECONDITION_FALSE) and row["end"] is None:
            row["end"] = t - t0
            if f.status == SUCCEEDED:
                row["outcome"] = Outcome.SUCCEEDED.value
                continue
            row["reason"] = _reason(f)
            newer = later_plan[f.plan_id]
            if (key in cancelled_at and cancelled_at[key] <= t) or (newer is not None and newer <= t):
                row["outcome"] = Outcome.CANCELLED.value
            else:
                row["outcome"] = Outcome.FAILED.value
    return sorted(rows.values(), key=lambda r: (r["dispatch"], r["plan_id"], r["action_id"]))


def plan_spans(run: Run) -> List[PlanSpan]:
    """Every dispatched plan in order of its first dispatch (plan ids may restart)."""
    t0 = first_dispatch(run)
    first: Dict[int, float] = {}
    for t, m in run.dispatches:
        if m.name != CANCEL_ACTION:
            first.setdefault(m.plan_id, t)
    ordered = sorted(first.items(), key=lambda kv: kv[1])
    return [PlanSpan(i + 1, pid, t - t0) for i, (pid, t) in enumerate(ordered)]


def first_dispatch(run: Run) -> float:
    times: List[float] = [t for t, m in run.dispatches if m.name != CANCEL_ACTION]
    return min(times) if times else run.start


def path_length(track: List[Tuple[float, float, float]]) -> float:
    return sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in pairwise(track))


def planned_length(steps: Iterable[Any]) -> float:
    pts = [(s.pose.x, s.pose.y) for s in steps]
    return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in pairwise(pts))


def interpolate(track: Sequence[Tuple[float, float, float]], t: float) -> Optional[Tuple[float, float]]:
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


def robot_distances(tracks: Dict[str, Track],
                    dt: float = 0.1) -> Tuple[List[float], Dict[Tuple[str, str], List[float]]]:
    """Times and, per pair of robots, their centre distance (sampled every dt)."""
    names = natural_sorted(n for n in tracks if tracks[n])
    if len(names) < 2:
        return [], {}
    start = max(tracks[n][0][0] for n in names)
    end = min(tracks[n][-1][0] for n in names)
    times: List[float] = []
    pairs: Dict[Tuple[str, str], List[float]] = {p: [] for p in combinations(names, 2)}
    t = start
    while t <= end:
        pos: Dict[str, Tuple[float, float]] = {}
        for n in names:
            at = interpolate(tracks[n], t)
            assert at is not None       # start..end lies within every track
            pos[n] = at
        times.append(t)
        for a, b in pairs:
            pairs[(a, b)].append(math.hypot(pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]))
        t += dt
    return times, pairs


def idle_time(rows: Iterable[Row], robot: str, horizon: float) -> float:
    """Time within [0, horizon] in which `robot` runs no action."""
    spans = sorted((r["start"] if r["start"] is not None else r["dispatch"],
                    r["end"] if r["end"] is not None else horizon)
                   for r in rows if r["robot"] == robot)
    busy, cur_s = 0.0, 0.0
    cur_e: Optional[float] = None      # the busy span being merged: [cur_s, cur_e]
    for s, e in spans:
        if cur_e is None or s > cur_e:
            if cur_e is not None:
                busy += cur_e - cur_s
            cur_s, cur_e = s, e
        else:
            cur_e = max(cur_e, e)
    if cur_e is not None:
        busy += cur_e - cur_s
    return float(max(0.0, horizon - busy))


def contact_kind(contact: Any, robots: Set[str]) -> ContactKind:
    a, b = _body(contact.body_a), _body(contact.body_b)
    if a in robots and b in robots:
        return ContactKind.ROBOT_ROBOT
    other = b if a in robots else a
    if a not in robots and b not in robots:
        return ContactKind.OTHER
    if other == "wall":
        return ContactKind.ROBOT_WALL
    if other.startswith("door_"):
        return ContactKind.ROBOT_DOOR
    return ContactKind.OTHER


def _body(name: str) -> str:
    return name.split("/")[0].split(":")[0]


def tolerance_for(world: Optional[World] = None, tolerance: Optional[float] = None) -> float:
    """Metres within which a robot has arrived: the given one, else half a cell of the world
    (nav/slots.py's default), else ARRIVAL_TOLERANCE."""
    if tolerance is not None:
        return tolerance
    return world.resolution / 2 if world is not None else ARRIVAL_TOLERANCE


def arrivals(run: Run, rows: List[Row], tracks: Dict[str, Track], world: Optional[World] = None,
             tolerance: Optional[float] = None,
             vocabulary: Vocabulary = DEFAULT_VOCABULARY) -> Dict[str, Dict[str, Any]]:
    """Per robot with a recorded pose that the plan drove: its last goal (the destination, the
    vocabulary's to_key, of its last drive action, whatever its outcome), its last pose, the
    distance between them and whether it arrived. With a world placing the goal: the distance
    is to the nearest of the waypoint's slots and the robot has arrived when waypoint_at_pose
    puts it at the goal (within `tolerance`, default half a cell); `at` is the waypoint it is
    at, if any. Without a world: the goal is the end of the last path planned for the robot
    since that drive's dispatch. Door and other actions are never goals."""
    t0 = first_dispatch(run)
    tol = tolerance_for(world, tolerance)
    out: Dict[str, Dict[str, Any]] = {}
    for robot in natural_sorted(tracks):
        if not tracks[robot]:
            continue
        last = next((r for r in reversed(rows) if r["robot"] == robot and r["name"] == vocabulary.drive),
                    None)
        if last is None:
            continue
        to = last["parameters"].get(vocabulary.to_key)
        _, x, y = tracks[robot][-1]
        entry: Dict[str, Any] = {"goal": to, "action": "(%s %s)" % (last["name"], " ".join(last["parameters"].values())),
                       "final_xy": [round(x, 3), round(y, 3)]}
        if world is not None and to in world.waypoints:
            gx, gy = world.waypoint_position(to)
            at = waypoint_at_pose(world, x, y, tol, prefer=[to])
            entry.update(goal_xy=[round(gx, 3), round(gy, 3)],
                         distance=round(slot_distance(world, to, x, y), 3), at=at, arrived=at == to)
        else:
            ends = [(t, p) for t, p in run.paths if p.robot_name == robot and p.steps
                    and t - t0 >= last["dispatch"] - 1e-6]
            if not ends:
                continue
            step = ends[-1][1].steps[-1]
            distance = math.hypot(x - step.pose.x, y - step.pose.y)
            entry.update(goal=to or "end of its last planned path",
                         goal_xy=[round(step.pose.x, 3), round(step.pose.y, 3)],
                         distance=round(distance, 3), at=None, arrived=distance <= tol)
        out[robot] = entry
    return out


def compute_metrics(run: Run, robot_radius: float = 0.18, robot_key: Optional[str] = None,
                    world: Optional[World] = None, arrival_tolerance: Optional[float] = None,
                    vocabulary: Optional[Vocabulary] = None) -> Dict[str, Any]:
    """The run's metrics; vocabulary: the domain's names (which operator drives, its destination
    parameter; default: the doors domain's); its robot key is used unless robot_key is given or
    the bag recorded one."""
    vocab = vocabulary or DEFAULT_VOCABULARY
    key, source = resolve_robot_key(run, robot_key)
    if source == KeySource.DEFAULT and vocabulary is not None:
        key, source = vocabulary.robot_key, KeySource.VOCABULARY
    rows = action_table(run, key, vocab)
    ends = [r["end"] for r in rows if r["end"] is not None]
    makespan = max(ends) if ends else 0.0
    final = [m for _, m in run.mission if m.final]
    last = run.mission[-1][1] if run.mission else None
    spans = plan_spans(run)
    if final:
        goal = bool(final[-1].goal_achieved)
    else:
        last_plan = spans[-1].plan_id if spans else None
        goal = bool(rows) and all(r["outcome"] == Outcome.SUCCEEDED.value for r in rows
                                  if r["plan_id"] == last_plan)
    tracks = run.ground_truth or run.odometry
    action_robots = {r["robot"] for r in rows} - {NO_ROBOT}
    robots = natural_sorted(action_robots | set(run.ground_truth))
    times, pairs = robot_distances(tracks)
    pair_min = {"%s-%s" % p: min(v) for p, v in pairs.items() if v}
    min_dist = min(pair_min.values()) if pair_min else None
    # the simulator's /min_robot_distance is the gap between the robots' surfaces
    min_gap = min(d for _, d in run.min_distance) if run.min_distance else None
    body_robots = set(robots) | set(tracks) | {_body(c.body_a) for _, c in run.contacts}
    kinds = {k: 0 for k in ContactKind}
    for _, c in run.contacts:
        kinds[contact_kind(c, body_robots)] += 1
    planned: Dict[str, float] = {}
    for _, p in run.paths:
        planned[p.robot_name] = planned.get(p.robot_name, 0.0) + planned_length(p.steps)
    tol = tolerance_for(world, arrival_tolerance)
    arrived = arrivals(run, rows, tracks, world, tol, vocab)
    count = {o: sum(r["outcome"] == o.value for r in rows) for o in Outcome}
    return {
        "goal_achieved": goal,
        "makespan": round(makespan, 3),
        "robot_key": key,
        "robot_key_source": source.value,
        "robots": robots,
        "actions": rows,
        "actions_succeeded": count[Outcome.SUCCEEDED],
        "actions_failed": count[Outcome.FAILED],
        "actions_cancelled": count[Outcome.CANCELLED],
        "actions_unfinished": count[Outcome.UNFINISHED],
        "replans": int(last.replans) if last is not None else max(0, len(spans) - 1),
        "plans": len(spans),
        "plan_starts": [{"plan": s.index, "plan_id": s.plan_id, "first_dispatch": round(s.first_dispatch, 3)}
                        for s in spans],
        "contacts": len(run.contacts),
        "robot_robot_contacts": kinds[ContactKind.ROBOT_ROBOT],
        "robot_wall_contacts": kinds[ContactKind.ROBOT_WALL],
        "robot_door_contacts": kinds[ContactKind.ROBOT_DOOR],
        "robots_with_poses": natural_sorted(n for n in tracks if tracks[n]),
        "min_robot_distance": None if min_dist is None else round(min_dist, 3),
        "min_robot_gap": None if min_gap is None else round(min_gap, 3),
        "min_robot_distance_per_pair": {k: round(v, 3) for k, v in pair_min.items()},
        "path_length_executed": {n: round(path_length(tracks[n]), 3) for n in natural_sorted(tracks)},
        "path_length_planned": {n: round(planned[n], 3) for n in natural_sorted(planned)},
        "idle_time": {n: round(idle_time(rows, n, makespan), 3) for n in robots
                      if any(r["robot"] == n for r in rows)},
        "drive": vocab.drive,
        "drive_in_plan": any(r["role"] == "drive" for r in rows),
        "arrival_tolerance": tol,
        "arrivals": arrived,
        "robots_arrived": sum(a["arrived"] for a in arrived.values()),
        "duration_recorded": round(run.end - run.start, 3),
    }
