"""NavigatorCore: what both navigation backends share -- request validation, batches, shared
waypoints, the rules by which robots standing without a path yield, and yield moves. A backend
(nav/grid/navigator.py for the grid, nav/roadmap/navigator.py for the roadmap) supplies the geometry and the
search through the hooks at the end of the class.

Priority is request order; requests that arrive together are planned as a batch (plan_batch):
nobody has moved yet, so the batch is ordered by each robot's distance to its goal (robots done
soon stand aside soon; the outcome does not depend on the arrival order) and, when a robot finds
no path, planned again from the same reservations with that robot first (nav/priorities.py).

Robots standing without a path yield, in this order, until a path is found:
  1. the one standing on the goal;
  2. the one whose place alone cuts the goal off from the start once everybody stands still;
  3. those near the shortest static path that keeps clear of the robots that do not yield;
  4. all of them.
A robot that yields and is not itself asking in this request or batch is given a yield move
(reserved at once, reported in NavAnswer.yields): back to its own place once the path has passed
when it only stands in the way, otherwise to the nearest free cell no other reservation uses --
a slot of its own waypoint first, then a cell of no waypoint. When no yield move exists, the request is
BLOCKED by that robot and nothing changes. A robot of the batch that got no path is such a yielder
too (two robots meeting head-on in an aisle, each planned through the other): the paths through
it are planned again, waiting at their starts while it gets out of the way, and then it asks
once more around them (_retry_around). A robot whose path is taken back holds again what it
held before the batch (BLOCKED: nothing changed for it); when that is a path not yet driven, the
paths planned since around its new one that would cross it are taken back first (_withdraw), so
the reservations never hold two paths in conflict.

Shared waypoints (nav/slots.py): a request whose goal is a waypoint's cell may end on any free
slot of that waypoint: the waypoint's cell when nobody holds it for good, else the free slot
nearest the start; only when none is free does the robot standing on the waypoint's cell yield.

Prioritized planning is incomplete (issue 26): when it leaves a request of the batch BLOCKED,
the backend may plan the batch again by a complete search (_complete_batch: the grid's is
nav/grid/complete_bridge.py, the roadmap's nav/roadmap/complete_bridge.py), every robot standing without a path being an agent it may move
(reported as yield moves). Its answers replace the prioritized ones only when they give more
paths (_rescue).
"""
from __future__ import annotations

import math
import random
import threading
from collections import deque
from dataclasses import dataclass, field
from typing import (
    AbstractSet,
    Any,
    Callable,
    Dict,
    FrozenSet,
    Iterable,
    List,
    Optional,
    Sequence,
    Set,
    Tuple,
    Union,
)

from .cells import NEIGHBOURS
from .navigator import (
    INT32_MAX,
    MAX_NAME,
    MAX_START_DELAY,
    Ack,
    Cell,
    NavAnswer,
    Outcome,
    PathKind,
    PathStep,
    PlanRequest,
    Pose,
    as_cell,
    bad_request,
    clip,
    heading_of_yaw,
    is_int,
)
from .priorities import next_order


@dataclass
class Found:
    """A backend's search result."""
    outcome: Outcome
    reason: str = ""
    blocking: Set[str] = field(default_factory=set)
    expansions: int = 0
    path: Any = None             # the backend's own form (grid: states; roadmap: trajectory)
    waited: int = 0

    @property
    def success(self) -> bool:
        return self.outcome is Outcome.PLANNED


class NavigatorCore:
    path_kind: PathKind = PathKind.CELLS
    table: Any                   # the backend's reservation table (copy(), standing_robots)
    YIELD_CANDIDATES = 10        # goals tried for one yield move

    def __init__(self, world: Any, robots: Optional[Iterable[str]] = None,
                 slots: Optional[Dict[Cell, Tuple[Cell, ...]]] = None,
                 robot_radius: float = 0.18):
        """world: anything with width, height, resolution, origin, cell_center, cell_of (a World).
        robots: the robot names served (None: any name; empty: none). slots: goal cell -> the
        cells a robot asking for it may end on (nav/slots.goal_slots)."""
        self.world = world
        self._robots = None if robots is None else frozenset(robots)
        self.slots = dict(slots or {})
        self.robot_radius = robot_radius
        self._lock = threading.RLock()
        self._headings: Dict[str, int] = {}
        self._taken: Dict[str, Any] = {}     # what a robot held before its latest plan
        # the current batch: yield moves planned so far (yielder -> the standing it had, and
        # the move's steps) and the robots whose paths were reserved in it
        self._soft: Dict[str, Any] = {}
        self._yield_steps: Dict[str, List[PathStep]] = {}
        self._batch: Set[str] = set()
        # progress reports are checked against time too when a clock is given (ROS time, the
        # simulator's): a robot cannot have driven its path faster than max_speed m/s
        self.clock: Optional[Callable[[], float]] = None
        self.max_speed = 1.0
        self._since: Dict[str, Tuple[float, int]] = {}   # robot -> (time, step) of its path or report

    # --- the Navigator interface -----------------------------------------------------------
    @property
    def robots(self) -> List[str]:
        return sorted(self._robots or ())

    @property
    def standing_robots(self) -> List[str]:
        with self._lock:
            return list(self.table.standing_robots)

    @property
    def open_doors(self) -> List[str]:
        return sorted(self._open)

    def set_door(self, door: str, is_open: bool) -> Ack:
        """Open or close a door of the world. Closing is refused (nothing changes) while a
        robot is planned through the door or stands in it, unless doors never block
        (doors_passable)."""
        with self._lock:
            if door not in self._doors:
                return Ack(False, "unknown door '%s' (known: %s)"
                           % (clip(door), ", ".join(sorted(self._doors)) or "none"))
            if not is_open and not self.doors_passable:
                users = self._door_users(door)
                if users:
                    return Ack(False, "door %s cannot close: %s planned through it or standing "
                               "in it" % (door, ", ".join(sorted(users))))
            (self._open.add if is_open else self._open.discard)(door)
            self._doors_changed()
            return Ack(True, "door %s %s" % (door, "open" if is_open else "closed"))

    def _init_doors(self, doors: Dict[str, Any], open_doors: Optional[Iterable[str]],
                    doors_passable: bool) -> None:
        """The world's doors (name -> Door); open_doors: those open now (None: each door's
        initial state); doors_passable: doors never block, whatever set_door says."""
        self._doors = dict(doors)
        if open_doors is None:
            open_doors = [d.name for d in self._doors.values() if d.initially_open]
        self._open: Set[str] = set(open_doors)
        self.doors_passable = doors_passable

    def plan(self, request: PlanRequest) -> NavAnswer:
        with self._lock:
            bad = self._validate(request)
            if bad is not None:
                return bad
            before = self._save()
            self._begin_batch()
            answers = {0: self._plan(request, frozenset([request.robot]))}
            self._finish_batch([request], answers)
            answers = self._rescue([request], answers, before)
            self._paths_answered([(request.robot, answers[0])])
            return answers[0]

    def plan_batch(self, requests: Sequence[PlanRequest], attempts: int = 8,
                   seed: int = 1) -> List[NavAnswer]:
        """Requests that arrived together, planned as one batch; answers in request order; the
        reservations of the order with the most paths are kept (orders are tried until every
        robot has a path, `attempts` orders, or STALE_ATTEMPTS orders in a row gave no more
        paths). A request that cannot be planned (bad, blocked, or a planner error) never fails
        the others."""
        with self._lock:
            requests = list(requests)
            answers: Dict[int, NavAnswer] = {}
            seen: Set[str] = set()
            valid = []
            for i, r in enumerate(requests):
                bad = self._validate(r)
                if bad is None and r.robot in seen:
                    bad = bad_request("robot %s asks twice in one batch" % clip(r.robot))
                if bad is not None:
                    answers[i] = bad
                    continue
                seen.add(r.robot)
                valid.append(i)
            asking = frozenset(requests[i].robot for i in valid)
            before = self._save()
            order = sorted(valid, key=lambda i: (self._free_distance(requests[i]),
                                                 requests[i].robot))
            best = None
            rng = random.Random(seed)
            stale = 0
            for attempt in range(max(1, attempts)):
                self._load(before)
                self._begin_batch()
                planned = {i: self._plan_guarded(requests[i], asking) for i in order}
                self._finish_batch(requests, planned)
                solved = sum(a.success for a in planned.values())
                if best is None or solved > best[0]:
                    best, stale = (solved, planned, self._save()), 0
                else:
                    stale += 1
                    if stale >= self.STALE_ATTEMPTS:
                        break
                # a robot planned first and still blocked is not helped by another order
                stuck = [i for i in order if planned[i].outcome is Outcome.BLOCKED
                         and i != order[0]]
                if not stuck:
                    break
                order = next_order(order, stuck[0], attempt, rng)
            assert best is not None      # at least one attempt
            _, planned, state = best
            self._load(state)
            planned = self._rescue(requests, planned, before)
            answers.update(planned)
            self._paths_answered([(requests[i].robot, a) for i, a in planned.items()])
            return [answers[i] for i in range(len(requests))]

    def _plan_guarded(self, r: PlanRequest, asking: FrozenSet[str]) -> NavAnswer:
        """_plan, with a planner error answered for this request alone (state rolled back)."""
        saved = self._save()
        try:
            return self._plan(r, asking)
        except Exception as e:   # a planner bug must not fail the robots planned with it
            self._load(saved)
            return NavAnswer(Outcome.SEARCH_LIMIT, "robot %s: the planner failed on this "
                             "request: %s: %s" % (r.robot, type(e).__name__, e))

    def park(self, robot: str, pose: Pose) -> NavAnswer:
        """`robot` stands at `pose` (m, m, rad) from now on, for good, replacing its path or
        standing in one step. Forced: a robot stands where it stands. PLANNED when nobody else
        is planned there; BLOCKED (naming them) when other robots' reservations use the place:
        the standing is held either way, and they must replan."""
        with self._lock:
            bad = self._check_robot(robot)
            if bad is not None:
                return bad
            if (not isinstance(pose, (tuple, list)) or len(pose) != 3
                    or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in pose)):
                return bad_request("robot %s: pose %r is not three finite numbers"
                                   % (clip(robot), pose))
            x, y, yaw = (float(v) for v in pose)
            cell = self.world.cell_of(x, y)
            why = self._cell_problem(cell)
            if why is not None:
                return bad_request("robot %s: pose (%.2f, %.2f) is on cell %s, %s"
                                   % (clip(robot), x, y, list(cell), why))
            self._headings[robot] = heading_of_yaw(yaw)
            conflicts = sorted(self._stand(robot, (x, y, yaw)))
            step = self._standing_step(robot, cell)
            if conflicts:
                return NavAnswer(Outcome.BLOCKED, "robot %s stands at (%.2f, %.2f) from step %d; "
                                 "%s planned through it and must replan"
                                 % (robot, x, y, self.base_time, ", ".join(conflicts)),
                                 [step], tuple(conflicts))
            return NavAnswer(Outcome.PLANNED, "robot %s stands at (%.2f, %.2f) from step %d"
                             % (robot, x, y, self.base_time), [step])

    def park_on(self, robot: str, cell: Cell, heading: int = 0) -> NavAnswer:
        """park() at the centre of `cell`, facing grid heading `heading`."""
        if not (isinstance(cell, (tuple, list)) and len(cell) == 2 and all(map(is_int, cell))):
            return bad_request("robot %s: cell %r is not two integers" % (clip(robot), cell))
        if heading not in (0, 1, 2, 3):
            return bad_request("robot %s: heading %r: expected 0 (east), 1 (north), 2 (west) "
                               "or 3 (south)" % (clip(robot), heading))
        why = self._cell_problem(as_cell(cell))
        if why is not None:
            return bad_request("robot %s: cell %s is %s" % (clip(robot), list(cell), why))
        x, y = self.world.cell_center(tuple(cell))
        return self.park(robot, (x, y, heading * math.pi / 2))

    def progress(self, robot: str, cell: Cell, step: int) -> Ack:
        """`robot` reached `cell` at `step` of its path: release what it held before. Refused
        (state unchanged) when it is not on the robot's path, or when the robot cannot have got
        there: a robot planned on the way before it has not reported leaving."""
        with self._lock:
            bad = self._check_robot(robot)
            if bad is not None:
                return Ack(False, bad.message)
            if not (isinstance(cell, (tuple, list)) and len(cell) == 2
                    and all(map(is_int, cell))) or not is_int(step):
                return Ack(False, "robot %s: progress needs a cell [x, y] and a step, got %r, %r"
                           % (clip(robot), cell, step))
            too_fast = self._too_fast(robot, int(step))
            if too_fast:
                return Ack(False, too_fast)
            ack = self._progress(robot, (int(cell[0]), int(cell[1])), int(step))
            if ack.ok and self.clock is not None and robot in self._since \
                    and step > self._since[robot][1]:
                self._since[robot] = (self.clock(), int(step))
            return ack

    def _too_fast(self, robot: str, step: int) -> str:
        """Why a report of `step` is ahead of what the robot can have driven since its path was
        answered or its last accepted report ('' when it is not)."""
        if self.clock is None or robot not in self._since:
            return ""
        then, last = self._since[robot]
        if step <= last:
            return ""
        metres = self._travel(robot, last, step)
        elapsed = max(0.0, self.clock() - then)
        if metres <= self.max_speed * elapsed + self.world.resolution / 2:
            return ""
        return ("robot %s cannot have reached step %d yet (the report is in the future): its path covers %.2f m from step %d, "
                "%.2f s ago (at most %.2f m/s)" % (robot, step, metres, last, elapsed,
                                                     self.max_speed))

    def _paths_answered(self, answered: Sequence[Tuple[str, NavAnswer]]) -> None:
        """Remember when each new path (and yield move) was answered: the time origin of the
        robots' progress."""
        if self.clock is None:
            return
        now = self.clock()
        for robot, a in answered:
            if not a.success:
                continue
            self._since[robot] = (now, a.steps[0].step)
            for yielder, steps in a.yields.items():
                self._since[yielder] = (now, steps[0].step)

    def cancel(self, robot: str) -> Ack:
        """`robot` gives up its path: it stands where it last reported, for good."""
        with self._lock:
            bad = self._check_robot(robot)
            if bad is not None:
                return Ack(False, bad.message)
            return self._cancel(robot)

    # --- validation ------------------------------------------------------------------------
    def _check_robot(self, robot: object) -> Optional[NavAnswer]:
        if not isinstance(robot, str) or not robot:
            return bad_request("empty robot name")
        if len(robot) > MAX_NAME:
            return bad_request("robot name of %d characters (at most %d): %s"
                               % (len(robot), MAX_NAME, clip(robot)))
        if self._robots is not None and robot not in self._robots:
            return bad_request("robot %s: unknown robot (known: %s)"
                               % (clip(robot), ", ".join(sorted(self._robots)) or
                                  "none: nav_multirobot's ~robots and ~robot_starts are empty"))
        return None

    def _validate(self, r: PlanRequest) -> Optional[NavAnswer]:
        """The whole request checked before anything changes (None: fine)."""
        bad = self._check_robot(r.robot)
        if bad is not None:
            return bad

        def fail(msg: str) -> NavAnswer:
            return bad_request("robot %s: %s" % (r.robot, msg))

        for what, cell in (("start", r.start), ("goal", r.goal)):
            if not (isinstance(cell, (tuple, list)) and len(cell) == 2 and all(map(is_int, cell))):
                return fail("%s cell %r is not two integers" % (what, cell))
            why = self._cell_problem(as_cell(cell))
            if why is not None:
                return fail("%s cell %s is %s" % (what, list(cell), why))
        if r.heading not in (0, 1, 2, 3) or not is_int(r.heading):
            return fail("start heading %r: expected 0 (east), 1 (north), 2 (west), 3 (south)"
                        % (r.heading,))
        e = r.earliest_start_step
        if not is_int(e) or e < -1:
            return fail("earliest_start_step %r: expected -1 (the base time) or a step >= 0"
                        % (e,))
        if e > self.base_time + MAX_START_DELAY:
            return fail("earliest_start_step %d is more than %d steps after the base time %d "
                        "(a path's steps must stay far within int32)"
                        % (e, MAX_START_DELAY, self.base_time))
        return None

    def _cell_problem(self, cell: Cell) -> Optional[str]:
        w = self.world
        if not (0 <= cell[0] < w.width and 0 <= cell[1] < w.height):
            return "off the %dx%d map" % (w.width, w.height)
        if self._blocked_cell(cell):
            return "a wall or a closed door"
        return None

    # --- planning --------------------------------------------------------------------------
    # s a path may wait at its start so that the robots it overrules get out of its way
    YIELD_DELAYS = (2.0, 4.0, 8.0, 16.0)
    FIXED_TRIES = 3              # searches around standing robots that have no yield move
    STALE_ATTEMPTS = 2           # batch orders tried in a row without more paths, at most

    def _save(self) -> Tuple[Any, ...]:
        return self._snapshot(), dict(self._soft), dict(self._yield_steps), set(self._batch), \
            dict(self._taken)

    def _load(self, saved: Tuple[Any, ...]) -> None:
        backend, soft, steps, batch, taken = saved
        self._restore(backend)
        self._soft, self._yield_steps = dict(soft), dict(steps)
        self._batch, self._taken = set(batch), dict(taken)

    def _begin_batch(self) -> None:
        self._soft, self._yield_steps, self._batch, self._taken = {}, {}, set(), {}

    def _plan(self, r: PlanRequest, asking: FrozenSet[str]) -> NavAnswer:
        saved = self._save()
        self._unyield_soft()          # this batch's yielders stand again while r is planned
        start_step = self.base_time if r.earliest_start_step < 0 else max(
            r.earliest_start_step, self.base_time)
        holders = self._start_holders(r.robot, as_cell(r.start), start_step)
        if holders:
            self._load(saved)
            return NavAnswer(Outcome.BLOCKED, "robot %s: start cell %s is held by %s before step "
                             "%d" % (r.robot, list(r.start), ", ".join(sorted(holders)), start_step),
                             blocking=tuple(sorted(holders)))
        taken = self._take(r.robot)
        failure: Optional[NavAnswer] = None
        expansions = 0
        for goal in self._goal_order(r):
            fixed: Set[str] = set()        # standing robots found to have no yield move
            for _ in range(self.FIXED_TRIES):
                found, overruled = self._search_yielding(r, goal, start_step, fixed)
                expansions += found.expansions
                if not found.success:
                    answer = NavAnswer(found.outcome, "robot %s: no path from %s to %s from step "
                                       "%d: %s" % (r.robot, list(r.start), list(goal), start_step,
                                                   found.reason),
                                       blocking=tuple(sorted(found.blocking)))
                    break
                answer = self._commit(r, goal, found, overruled, asking, start_step)
                expansions += answer.expansions
                if answer.success:
                    answer.expansions = expansions
                    self._taken[r.robot] = taken
                    return answer
                if not answer.blocking or answer.blocking[0] in fixed:
                    break
                fixed.add(answer.blocking[0])   # find a way around it instead
            if failure is None or (failure.outcome is not Outcome.BLOCKED
                                   and answer.outcome is Outcome.BLOCKED):
                failure = answer
            if answer.outcome in (Outcome.BAD_REQUEST, Outcome.DISCONNECTED):
                break
        self._load(saved)
        assert failure is not None      # every goal ended in an answer that failed
        failure.expansions = expansions
        return failure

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

    def _search_yielding(self, r: PlanRequest, goal: Cell, start_step: int,
                         fixed: AbstractSet[str] = frozenset()) -> Tuple[Found, Set[str]]:
        """The search, with robots standing without a path yielding by the rules (module doc),
        but for the `fixed` ones."""
        standing = {robot: place for robot, place in self._standing_places(r.robot).items()
                    if robot not in fixed}
        overruled = {robot for robot, place in standing.items() if self._place_covers(place, goal)}
        found = self._search(r, goal, start_step, overruled)
        for rule in (self._cutting_standing, self._standing_in_the_way, self._all_standing):
            # only robots standing in the way of the failed search can make room
            if found.outcome is not Outcome.BLOCKED or not (found.blocking & (
                    set(standing) - overruled)):
                break
            extra = rule(r, goal, standing, overruled)
            if not extra:
                continue
            overruled |= extra
            again = self._search(r, goal, start_step, overruled)
            again.expansions += found.expansions
            found = again
        return found, overruled

    def _cutting_standing(self, r: PlanRequest, goal: Cell, standing: Dict[str, Any],
                          overruled: Set[str]) -> Set[str]:
        rest = {robot: p for robot, p in standing.items() if robot not in overruled}
        if not rest or self._reachable(r, goal, list(rest.values())):
            return set()
        for robot in sorted(rest):
            if self._reachable(r, goal, [p for q, p in rest.items() if q != robot]):
                return {robot}
        return set()

    def _standing_in_the_way(self, r: PlanRequest, goal: Cell, standing: Dict[str, Any],
                             overruled: Set[str]) -> Set[str]:
        rest = {robot: p for robot, p in standing.items() if robot not in overruled}
        return self._near_static_path(r, goal, rest) if rest else set()

    def _all_standing(self, r: PlanRequest, goal: Cell, standing: Dict[str, Any],
                      overruled: Set[str]) -> Set[str]:
        return set(standing) - set(overruled)

    def _commit(self, r: PlanRequest, goal: Cell, found: Found, overruled: Set[str],
                asking: FrozenSet[str], start_step: int) -> NavAnswer:
        """Reserve the path and re-plan this batch's yield moves around it; when a yielder has
        no move, the path is tried again a little later (it waits at its start) before the
        request is refused."""
        stuck = None
        answer_reason = ""
        expansions = 0
        delays = sorted({int(math.ceil(d / self.step_seconds - 1e-9)) for d in self.YIELD_DELAYS})
        for delay in [0] + delays:
            if delay:
                found = self._search(r, goal, start_step, overruled, delay)
                expansions += found.expansions
                if not found.success:
                    break
            try:
                self._reserve(r.robot, found, overruled)
            except ValueError as e:      # the search and the table disagree: not this delay
                stuck = None
                answer_reason = str(e)
                continue
            steps = self._steps(r.robot, found, start_step, r.heading)
            if steps[-1].step > INT32_MAX:
                self._take(r.robot)
                return bad_request("robot %s: the path would end at step %d, beyond int32"
                                   % (r.robot, steps[-1].step))
            self._batch.add(r.robot)
            stuck = self._replan_yields(asking)
            if stuck is None:
                return self._planned(r, goal, found, steps, overruled, asking, expansions)
            self._batch.discard(r.robot)
            self._take(r.robot)
            self._unyield_soft()
        if stuck is None:
            answer = NavAnswer(Outcome.BLOCKED, "robot %s: the path could not be reserved: %s"
                               % (r.robot, answer_reason or "no later start works"))
        else:
            answer = NavAnswer(Outcome.BLOCKED, "robot %s: %s stands in the way and has no "
                               "yield move" % (r.robot, stuck), blocking=(stuck,))
        answer.expansions = expansions
        return answer

    def _planned(self, r: PlanRequest, goal: Cell, found: Found, steps: List[PathStep],
                 overruled: Set[str], asking: FrozenSet[str], expansions: int) -> NavAnswer:
        self._headings[r.robot] = steps[-1].heading
        msg = "planned %d steps, arrival at step %d" % (len(steps) - 1, steps[-1].step)
        if tuple(goal) != as_cell(r.goal):
            msg += " on slot %s of the waypoint at %s" % (list(goal), list(r.goal))
        if found.waited:
            msg += " (waits %d steps at its start so that others get away)" % found.waited
        waiting = sorted(robot for robot in overruled if robot in asking and robot != r.robot
                         and self._crosses(found, robot))
        if waiting:
            msg += " (through where %s stand%s without a path: they must leave first)" % (
                ", ".join(waiting), "" if len(waiting) > 1 else "s")
        answer = NavAnswer(Outcome.PLANNED, "robot %s: %s" % (r.robot, msg), steps,
                           waited=int(found.waited))
        answer.expansions = expansions
        return answer

    def _replan_yields(self, asking: FrozenSet[str]) -> Optional[str]:
        """Yield moves for every standing robot (not asking) whose place a path of this batch
        uses; the first robot without one (None: all moved)."""
        self._unyield_soft()
        need = sorted(robot for robot in self._standing_places("")
                      if robot not in asking and self._users_of_place(robot) & self._batch)
        for robot in need:
            moved = self._plan_yield(robot)
            if moved is None:
                return robot
            self._yield_steps[robot], self._soft[robot] = moved
        return None

    def _unyield_soft(self) -> None:
        """Take back this batch's yield moves: the yielders stand where they stood."""
        for robot, (taken, heading) in self._soft.items():
            self._take(robot)
            self._put_back(robot, taken)
            self._headings[robot] = heading
        self._soft, self._yield_steps = {}, {}

    def _finish_batch(self, requests: Sequence[PlanRequest], planned: Dict[int, NavAnswer]) -> None:
        """The batch's yield moves become final and are reported with the answers whose paths
        pass where the yielders stood. Robots of the batch that got no path stand idle: they
        yield too, or the paths through them are taken back."""
        by_robot = {requests[i].robot: i for i in planned}
        retried: Set[Tuple[str, str]] = set()
        for _ in range(2 * len(planned) + 1):
            keep = frozenset(requests[i].robot for i, a in planned.items() if a.success)
            stuck = self._replan_yields(keep)
            if stuck is None:
                break
            users = sorted(self._users_of_place(stuck) & self._batch)
            if not users:
                break
            self._unyield_soft()     # planned again around what comes back (next round)
            for o in users:
                self._withdraw(o, "%s stands in the way and has no yield move" % stuck,
                               (stuck,), planned, by_robot)
            if stuck in by_robot:
                self._retry_around(stuck, users, requests, planned, by_robot, retried)
        else:
            # never settled: every path of the batch is taken back, which leaves the
            # reservations as they were before it (conflict-free)
            self._unyield_soft()
            for o in sorted(self._batch):
                self._withdraw(o, "the batch's yield moves did not settle", (), planned,
                               by_robot)
        moves = dict(self._yield_steps)
        self._soft, self._yield_steps = {}, {}
        self._attach_yields(planned, moves)

    def _withdraw(self, robot: str, why: str, blocking: Tuple[str, ...],
                  planned: Dict[int, NavAnswer], by_robot: Dict[str, int]) -> None:
        """Take back `robot`'s path of this batch: it is answered BLOCKED and, as that answer
        promises, holds again what it held before the batch. A path it held before (answered
        earlier, not yet driven to its end) may collide with paths planned since for other
        robots of the batch -- they were planned around its new path, not its old one (issue
        26): those are taken back first, the same way, and only then does the old path come
        back. What each of them holds again is from before the batch too, and reservations
        from before the batch were conflict-free with one another, so nothing comes back in
        conflict; each call takes one robot out of the batch, so the recursion ends."""
        if robot not in self._batch:
            return
        self._take(robot)
        self._batch.discard(robot)
        previous = self._taken.pop(robot, None)
        for other in sorted(self._put_back_conflicts(robot, previous) & self._batch):
            self._withdraw(other, "its path crossed the one %s holds from before, which %s "
                           "keeps (%s)" % (robot, robot, why), (robot,), planned, by_robot)
        self._put_back(robot, previous)
        i = by_robot.get(robot)
        if i is not None:
            planned[i] = NavAnswer(Outcome.BLOCKED, "robot %s: %s" % (robot, why),
                                   blocking=blocking)

    @staticmethod
    def _attach_yields(planned: Dict[int, NavAnswer], moves: Dict[str, List[PathStep]]) -> None:
        """Report each yield move with the answers whose paths pass where the yielder stood (the
        first answer with a path when none does)."""
        if not moves:
            return
        done = [i for i, a in planned.items() if a.success]
        for robot, steps in moves.items():
            place = steps[0].cell
            hit = [i for i in done if any(s.cell == place for s in planned[i].steps)]
            for i in hit or done[:1]:
                planned[i].yields[robot] = steps
        for i in done:
            if planned[i].yields:
                planned[i].message += " (yield moves for %s)" % ", ".join(sorted(planned[i].yields))

    # answers of prioritized planning the complete search may improve on
    RESCUED = (Outcome.BLOCKED, Outcome.SEARCH_LIMIT)

    def _rescue(self, requests: Sequence[PlanRequest], planned: Dict[int, NavAnswer],
                before: Tuple[Any, ...]) -> Dict[int, NavAnswer]:
        """Prioritized planning left requests of the batch BLOCKED (or its search failed on
        them): the backend's complete search (_complete_batch) plans the batch again from the
        state `before` it, standing robots included. Its answers replace the prioritized ones
        when they give more paths; otherwise the prioritized state and answers stay, the failed
        ones saying why the complete search did not help."""
        failed = [i for i, a in planned.items() if a.outcome in self.RESCUED]
        if not failed or not self._has_complete_search():
            return planned
        after = self._save()
        self._load(before)
        self._begin_batch()
        todo = {i: requests[i] for i, a in planned.items()
                if a.outcome not in (Outcome.BAD_REQUEST, Outcome.DISCONNECTED)}
        try:
            rescued = self._complete_batch(todo)
        except Exception as e:     # a bug of the fallback must not lose the prioritized answers
            rescued = "it failed: %s: %s" % (type(e).__name__, e)
        if isinstance(rescued, dict):
            found = sum(a.success for a in rescued.values())
            had = sum(a.success for a in planned.values())
            if found > had:
                out = dict(planned)
                out.update(rescued)
                return out
            rescued = "%d paths, not more than prioritized planning's %d" % (found, had)
        self._load(after)
        if isinstance(rescued, str) and rescued:
            for i in failed:
                planned[i].message += " (complete search: %s)" % rescued
        return planned

    def _complete_goals(self, r: PlanRequest) -> List[Cell]:
        """Where a request may end in the complete search: its goal, then the other slots of
        the goal's waypoint, nearest the start first."""
        goal = as_cell(r.goal)
        rest = sorted((c for c in self.slots.get(goal, ()) if c != goal),
                      key=lambda c: (abs(c[0] - r.start[0]) + abs(c[1] - r.start[1]), c))
        return [goal] + rest

    def _retry_around(self, stuck: str, users: Sequence[str], requests: Sequence[PlanRequest],
                      planned: Dict[int, NavAnswer], by_robot: Dict[str, int],
                      retried: Set[Tuple[str, str]]) -> None:
        """`stuck` asked in this batch, got no path and has no yield move from the paths just
        taken back: two robots meeting head-on in an aisle, each planned through the other.
        While it was asking, nobody's path waited for it; now it yields like any standing
        robot, so the users' paths are planned again and may wait at their starts while it
        turns and gets out of the way (_commit's delays). Then `stuck` asks once more around
        them: a path that first dodges replaces its yield move."""
        again = False
        for o in users:
            i = by_robot.get(o)
            if i is None or (o, stuck) in retried:
                continue
            retried.add((o, stuck))
            asking = frozenset(requests[k].robot for k, a in planned.items() if a.success) | {o}
            answer = self._plan_guarded(requests[i], asking)
            if answer.success:
                planned[i], again = answer, True
        j = by_robot[stuck]
        if again and not planned[j].success:
            asking = frozenset(requests[k].robot for k, a in planned.items() if a.success)
            answer = self._plan_guarded(requests[j], asking | {stuck})
            if answer.success:
                planned[j] = answer

    def _plan_yield(self, robot: str) -> Optional[Tuple[List[PathStep], Any]]:
        """A yield move for standing `robot`, reserved, with what it replaced (the standing and
        the heading); or None (its standing kept)."""
        place = self._standing_places("").get(robot)
        if place is None:
            return None
        start = self._place_cell(place)
        heading = self._headings.get(robot, 0)
        taken = self._take(robot)
        for goal in self._yield_goals(robot, start):
            req = PlanRequest(robot, start, heading, goal)
            found = self._search(req, goal, self.base_time, set())
            if found.success:
                self._reserve(robot, found, set())
                steps = self._steps(robot, found, self.base_time, heading)
                self._headings[robot] = steps[-1].heading
                return steps, (taken, heading)
        self._put_back(robot, taken)
        return None

    def _yield_goals(self, robot: str, start: Cell) -> List[Cell]:
        """Where a yielding robot may go: back to its own cell, else the nearest cells that no
        other reservation uses -- slots of its own waypoint first (it stays at its waypoint),
        then cells of no waypoint (it keeps other robots' goals free), then any."""
        own = [c for cells in self.slots.values() if start in cells for c in cells]
        slot_cells = {c for cells in self.slots.values() for c in cells}
        near = self._cells_by_distance(start, 12)
        rank = {c: i for i, c in enumerate(near)}
        mine = sorted((c for c in set(own) if c in rank), key=lambda c: rank[c])
        goals = [start] + mine
        goals += [c for c in near if c not in slot_cells and c not in goals]
        goals += [c for c in near if c not in goals]
        ok = [g for g in goals if g == start or not self._used_by_other(g, robot)]
        return ok[:self.YIELD_CANDIDATES]

    def _cells_by_distance(self, start: Cell, radius: int) -> List[Cell]:
        """Free cells within `radius` moves of `start`, nearest first (breadth first)."""
        seen = {start}
        queue = deque([(start, 0)])
        out = []
        while queue:
            cell, d = queue.popleft()
            if cell != start:
                out.append(cell)
            if d >= radius:
                continue
            for dx, dy in NEIGHBOURS:
                n = (cell[0] + dx, cell[1] + dy)
                if n in seen or self._cell_problem(n) is not None:
                    continue
                seen.add(n)
                queue.append((n, d + 1))
        return out

    # --- hooks of a backend ----------------------------------------------------------------
    def _has_complete_search(self) -> bool:
        """Whether _complete_batch may help (default: the backend has none)."""
        return False

    def _complete_batch(self, requests: Dict[int, PlanRequest]) -> Union[Dict[int, NavAnswer], str]:
        """The batch planned by a complete search, from the current state: answers by request
        index (the state then holds their paths and the yield moves they report), or why there
        are none (the state may be left changed: the caller goes back). Default: no complete
        search."""
        return ""

    @property
    def base_time(self) -> int:
        raise NotImplementedError

    @property
    def step_seconds(self) -> float:
        """Planned seconds per step."""
        raise NotImplementedError

    def _blocked_cell(self, cell: Cell) -> bool:
        """A wall or a closed door."""
        raise NotImplementedError

    def _door_users(self, door: str) -> Set[str]:
        """The robots planned through the door's cells or standing in them."""
        raise NotImplementedError

    def _doors_changed(self) -> None:
        """A door opened or closed (self._open changed): update what the search uses."""

    def _snapshot(self) -> Any:
        """A copy of everything a batch attempt changes: the backend's reservation table (its
        `table`, which has copy()) and the headings."""
        return self.table.copy(), dict(self._headings)

    def _restore(self, snapshot: Any) -> None:
        """Go back to a snapshot (which stays usable for another restore)."""
        table, headings = snapshot
        self.table = table.copy()
        self._headings = dict(headings)
        self._taken = {}

    def _take(self, robot: str) -> Any:
        """Remove the robot's reservation and return it (None when it held none)."""
        raise NotImplementedError

    def _put_back(self, robot: str, taken: Any) -> None:
        raise NotImplementedError

    def _put_back_conflicts(self, robot: str, taken: Any) -> Set[str]:
        """The other robots whose paths or parkings `taken` (what _take returned for `robot`)
        would collide with were it put back now; standings are not counted (they yield)."""
        raise NotImplementedError

    def _start_holders(self, robot: str, start: Cell, start_step: int) -> Set[str]:
        """Other robots holding the start cell between the base time and the start step."""
        raise NotImplementedError

    def _search(self, r: PlanRequest, goal: Cell, start_step: int, overruled: Set[str],
                delay: int = 0) -> Found:
        """The backend's search from `start_step`; with `delay`, the path waits that many steps
        at its start first."""
        raise NotImplementedError

    def _reserve(self, robot: str, found: Found, overruled: Set[str]) -> None:
        raise NotImplementedError

    def _steps(self, robot: str, found: Found, start_step: int, heading: int) -> List[PathStep]:
        raise NotImplementedError

    def _standing_places(self, robot: str) -> Dict[str, Any]:
        """Standing robot (other than `robot`) -> its place in the backend's form."""
        raise NotImplementedError

    def _place_cell(self, place: Any) -> Cell:
        raise NotImplementedError

    def _place_covers(self, place: Any, goal: Cell) -> bool:
        """A robot standing at `place` is in the way of a robot parking on `goal`."""
        raise NotImplementedError

    def _reachable(self, r: PlanRequest, goal: Cell, still: List[Any]) -> bool:
        """The goal can be reached from the start around `still` places and the parked robots."""
        raise NotImplementedError

    def _near_static_path(self, r: PlanRequest, goal: Cell, standing: Dict[str, Any]) -> Set[str]:
        raise NotImplementedError

    def _crosses(self, found: Found, robot: str) -> bool:
        """The found path passes or parks where standing `robot` is."""
        raise NotImplementedError

    def _held_by_other(self, cell: Cell, robot: str) -> bool:
        """Another robot holds `cell` for good (parks or stands there)."""
        raise NotImplementedError

    def _used_by_other(self, cell: Cell, robot: str) -> bool:
        """Another robot's reservation (path, parking or standing) uses `cell`."""
        raise NotImplementedError

    def _users_of_place(self, robot: str) -> Set[str]:
        """Robots whose reservations use the place where `robot` stands."""
        raise NotImplementedError

    def _free_distance(self, r: PlanRequest) -> float:
        raise NotImplementedError

    def _stand(self, robot: str, pose: Pose) -> Set[str]:
        """Forced standing at `pose`; the robots whose reservations use that place."""
        raise NotImplementedError

    def _standing_step(self, robot: str, cell: Cell) -> PathStep:
        raise NotImplementedError

    def _progress(self, robot: str, cell: Cell, step: int) -> Ack:
        raise NotImplementedError

    def _cancel(self, robot: str) -> Ack:
        raise NotImplementedError

    def _travel(self, robot: str, from_step: int, to_step: int) -> float:
        """Metres the robot's reserved path covers between two of its steps."""
        raise NotImplementedError
