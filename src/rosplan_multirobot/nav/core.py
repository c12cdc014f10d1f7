"""NavigatorCore: the Navigator both backends share, made of the rules it mixes -- request
checks (validation.py), doors (doors.py), parking and progress (parking.py), yields (yields.py),
shared waypoints (slots.py) -- and the batches, here. A backend (nav/grid/navigator.py for the
grid, nav/roadmap/navigator.py for the roadmap) supplies the geometry and the search through
the hooks of nav/backend.py.

Priority is request order; requests that arrive together are planned as a batch (plan_batch):
nobody has moved yet, so the batch is ordered by each robot's distance to its goal (robots done
soon stand aside soon; the outcome does not depend on the arrival order) and, when a robot finds
no path, planned again from the same reservations with that robot first (nav/priorities.py).
Robots standing without a path yield to a request by the rules of yields.py. A request for a
waypoint whose every slot others hold for good, or that robots who came first wait for, is
answered QUEUED by the rules of queues.py.

Prioritized planning is incomplete (issue 26) and, at 32 robots on a roadmap, slow: when it
leaves a request of the batch BLOCKED, or spends more than its budget -- `prioritized_time_limit`
seconds of wall time, and no more than `prioritized_time_per_request` per request but at least
PRIORITIZED_FLOOR (the requests it has not planned by then are answered SEARCH_LIMIT), the
backend may plan the batch again by a complete search (_complete_batch: the grid's is
nav/grid/complete_bridge.py, the roadmap's nav/roadmap/complete_bridge.py), every robot
standing without a path being an agent it may move (reported as yield moves). Its answers replace the prioritized ones only when they give more
paths (_rescue).
"""
from __future__ import annotations

import copy
import math
import random
import threading
import time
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

from .backend import Found
from .doors import DoorRules
from .navigator import (
    INT32_MAX,
    Ack,
    Cell,
    NavAnswer,
    Outcome,
    PathStep,
    PlanRequest,
    Pose,
    as_cell,
    bad_request,
    clip,
)
from .parking import ParkingRules
from .priorities import next_order
from .queues import QueueRules, WaypointQueues
from .slots import SlotRules
from .yields import YieldRules


class NavigatorCore(DoorRules, ParkingRules, YieldRules, SlotRules, QueueRules):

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
        # robot -> the latest step of its paths it reported (Backend.report_floor)
        self._reported: Dict[str, int] = {}
        # wall seconds prioritized planning may spend on one batch before what it has not
        # planned yet goes to the complete search (0: no limit); a budget of planning time,
        # not of the robots' (sim) time, so its clock is the machine's
        self.prioritized_time_limit = 10.0
        # ... and at most this many per request of the batch: on a roadmap prioritized planning
        # of 32 robots spends its whole 10 s and still leaves robots without paths, which the
        # complete search then plans in 0.1-0.5 s (0: only the batch's limit)
        self.prioritized_time_per_request = 0.1
        self.planning_clock: Callable[[], float] = time.monotonic
        self._deadline: Optional[float] = None
        self.queues = WaypointQueues()
        # queues at busy waypoints (queues.py), off by default: on a live 32-robot warehouse the
        # robots waiting near a busy door waypoint crowded its corridor (docs/fleets.md)
        self.queueing = False
        self.late_replans = 0
        self._refused: Dict[str, float] = {}   # robot -> when its latest request was refused
        # the robots a refused progress report named as planned first (the last report's)
        self._report_blockers: Tuple[str, ...] = ()

    # --- the Navigator interface -----------------------------------------------------------
    @property
    def robots(self) -> List[str]:
        return sorted(self._robots or ())

    @property
    def standing_robots(self) -> List[str]:
        with self._lock:
            return list(self.table.standing_robots)

    def plan(self, request: PlanRequest) -> NavAnswer:
        with self._lock:
            bad = self._validate(request)
            if bad is not None:
                return bad
            now = self.planning_clock()
            ahead = self._queued_ahead(request, now)
            if ahead:
                answer = self._queue_answer(request, (), ahead, now)
            else:
                before = self._save()
                self._begin_batch()
                self._start_budget(1)
                answers = {0: self._plan(request, frozenset([request.robot]))}
                self._finish_batch([request], answers)
                answers = self._rescue([request], answers, before)
                answer = self._queue_if_held(request, answers[0], now)
            self._paths_answered([(request.robot, answer)])
            self._note_refusals([(request.robot, answer)], now)
            return answer

    def plan_batch(self, requests: Sequence[PlanRequest], attempts: int = 8,
                   seed: int = 1) -> List[NavAnswer]:
        """Requests that arrived together, planned as one batch; answers in request order; the
        reservations of the order with the most paths are kept (orders are tried until every
        robot has a path, `attempts` orders, or STALE_ATTEMPTS orders in a row gave no more
        paths). A request that cannot be planned (bad, blocked, or a planner error) never fails
        the others."""
        with self._lock:
            requests = list(requests)
            answers = self._invalid(requests)
            valid = [i for i in range(len(requests)) if i not in answers]
            now = self.planning_clock()
            behind = {i: ahead for i in valid
                      for ahead in [self._queued_ahead(requests[i], now)] if ahead}
            valid = [i for i in valid if i not in behind]
            before = self._save()
            self._start_budget(len(valid))
            planned, complete, tried = self._prioritized(requests, valid, before, attempts, seed)
            if not complete:
                planned = self._rescue(requests, planned, before, tried)
            for i in sorted(planned):
                planned[i] = self._queue_if_held(requests[i], planned[i], now)
            for i, ahead in sorted(behind.items()):
                planned[i] = self._queue_answer(requests[i], (), ahead, now)
            answers.update(planned)
            self._paths_answered([(requests[i].robot, a) for i, a in planned.items()])
            self._note_refusals([(requests[i].robot, a) for i, a in planned.items()], now)
            return [answers[i] for i in range(len(requests))]

    STUCK_SECONDS = 30.0         # planning-clock s a refused robot counts as waiting itself
    PRIORITIZED_FLOOR = 2.0      # s any batch may spend on prioritized planning (the limit allowing)
    # times a batch is planned again because progress reports it missed contradict it
    LATE_REPLANS = 2

    def plan_batch_current(self, requests: Sequence[PlanRequest],
                           late_reports: Callable[[], Sequence[Tuple[str, Cell, int]]],
                           attempts: int = 8) -> List[NavAnswer]:
        """plan_batch, never handed out stale. Robots drive on while a batch is planned, and
        their progress reports wait (`late_reports()`: the (robot, cell, step) reports that
        arrived meanwhile, in order; the node queues them). They are applied after the batch;
        when one is refused because a path of the batch now comes first where that robot has
        already driven (the batch was planned from a base time that has passed), the batch is
        undone, the reports are applied to the state before it, and it is planned again from
        there -- at most LATE_REPLANS times, after which the last plan stands and the robot's
        heartbeat repeats the refused report. `late_replans` counts the batches planned again."""
        with self._lock:
            asking = {r.robot for r in requests}
            for attempt in range(self.LATE_REPLANS + 1):
                before = self._checkpoint()
                answers = self.plan_batch(requests, attempts)
                reports = list(late_reports())
                stale = False
                for robot, cell, step in reports:
                    if not self.progress(robot, cell, step).ok and robot not in asking \
                            and asking & set(self._report_blockers):
                        stale = True
                if not stale or attempt == self.LATE_REPLANS:
                    return answers
                self.late_replans += 1
                self._rollback(before)
                for robot, cell, step in reports:
                    self.progress(robot, cell, step)
            raise AssertionError("unreachable: the last attempt returns")

    def _checkpoint(self) -> Tuple[Any, ...]:
        return (self._save(), dict(self._headings), dict(self._since),
                copy.deepcopy(self.queues))

    def _rollback(self, saved: Tuple[Any, ...]) -> None:
        state, headings, since, queues = saved
        self._load(state)
        self._headings, self._since, self.queues = dict(headings), dict(since), queues

    def _invalid(self, requests: Sequence[PlanRequest]) -> Dict[int, NavAnswer]:
        """The answers to the requests of a batch that are refused as they stand."""
        answers: Dict[int, NavAnswer] = {}
        seen: Set[str] = set()
        for i, r in enumerate(requests):
            bad = self._validate(r)
            if bad is None and r.robot in seen:
                bad = bad_request("robot %s asks twice in one batch" % clip(r.robot))
            if bad is not None:
                answers[i] = bad
            else:
                seen.add(r.robot)
        return answers

    def _prioritized(self, requests: Sequence[PlanRequest], valid: List[int],
                     before: Tuple[Any, ...], attempts: int, seed: int
                     ) -> Tuple[Dict[int, NavAnswer], bool, str]:
        """Prioritized planning of the batch's `valid` requests from the state `before`, in
        the orders plan_batch's doc says; the state then holds the best order's paths. When the
        budget runs out with requests left, the complete search plans the batch at once (the
        unfinished order is not completed first). (answers, whether the complete search planned
        them, why it could not when it was tried and failed: _rescue need not try again)."""
        asking = frozenset(requests[i].robot for i in valid)
        order = sorted(valid, key=lambda i: (self._free_distance(requests[i]),
                                             requests[i].robot))
        best = None
        rng = random.Random(seed)
        stale = 0
        tried = ""
        for attempt in range(max(1, attempts)):
            self._load(before)
            self._begin_batch()
            planned = {i: self._plan_guarded(requests[i], asking) for i in order}
            if not tried and self._budget_spent() and any(a.outcome in self.RESCUED for a in planned.values()) \
                    and self._has_complete_search():
                during = self._save()
                rescued = self._complete_from(requests, planned, before)
                if isinstance(rescued, dict) and set(rescued) == set(planned) \
                        and all(a.success for a in rescued.values()):
                    return rescued, True, ""
                self._load(during)
                tried = rescued if isinstance(rescued, str) else ""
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
            if not stuck or self._budget_spent():
                break
            order = next_order(order, stuck[0], attempt, rng)
        assert best is not None      # at least one attempt
        _, planned, state = best
        self._load(state)
        return planned, False, tried

    def _complete_from(self, requests: Sequence[PlanRequest], planned: Dict[int, NavAnswer],
                       before: Tuple[Any, ...]) -> Union[Dict[int, NavAnswer], str]:
        """The backend's complete search over the batch's plannable requests from the state
        `before`: its answers (the state then holds them), or why there are none (the state
        may be left changed: the caller goes back)."""
        self._load(before)
        self._begin_batch()
        todo = {i: requests[i] for i, a in planned.items()
                if a.outcome not in (Outcome.BAD_REQUEST, Outcome.DISCONNECTED)}
        try:
            return self._complete_batch(todo)
        except Exception as e:     # a bug of the fallback must not lose the prioritized answers
            return "it failed: %s: %s" % (type(e).__name__, e)

    def _queued_ahead(self, r: PlanRequest, now: float) -> List[str]:
        if not self.queueing:
            return []
        return self.queues.ahead(r.robot, as_cell(r.goal), now, free=not self._goal_holders(r))

    def _queue_if_held(self, r: PlanRequest, answer: NavAnswer, now: float) -> NavAnswer:
        """The final answer to `r`: a path gives up any place in a queue; a refusal because
        others hold the goal for good becomes a place in its queue (queues.py) -- unless each
        of them is refused a path itself: they wait too, maybe for this robot, and a queue would
        only wait longer for what a replan must solve."""
        if answer.success:
            self.queues.leave(r.robot)
            return answer
        if answer.outcome is Outcome.BLOCKED and self.queueing:
            holders = self._goal_holders(r)
            stuck = [h for h in holders if now - self._refused.get(h, -math.inf)
                     <= self.STUCK_SECONDS]
            if holders and len(stuck) == len(holders):
                answer.message += " (not queued: %s %s refused a path too)" % (
                    ", ".join(stuck), "was" if len(stuck) == 1 else "were")
                return answer
            if holders:
                return self._queue_answer(r, holders, [], now, answer.message)
        return answer

    def _note_refusals(self, answered: Sequence[Tuple[str, NavAnswer]], now: float) -> None:
        for robot, answer in answered:
            if answer.success:
                self._refused.pop(robot, None)
            elif answer.outcome is not Outcome.BAD_REQUEST:
                self._refused[robot] = now

    def _plan_alone(self, r: PlanRequest) -> NavAnswer:
        """`r` planned as a batch of its own, without the complete search; the state as it was
        when no path is found."""
        before = self._save()
        self._begin_batch()
        planned = {0: self._plan(r, frozenset([r.robot]))}
        self._finish_batch([r], planned)
        if not planned[0].success:
            self._load(before)
        return planned[0]

    def park(self, robot: str, pose: Pose) -> NavAnswer:
        with self._lock:
            answer = super().park(robot, pose)
            if answer.outcome is not Outcome.BAD_REQUEST:
                self.queues.leave(robot)
            return answer

    def cancel(self, robot: str) -> Ack:
        with self._lock:
            ack = super().cancel(robot)
            if ack.ok:
                self.queues.leave(robot)
            return ack

    def _start_budget(self, requests: int) -> None:
        limit = self.prioritized_time_limit
        if self.prioritized_time_per_request > 0:
            share = max(self.PRIORITIZED_FLOOR, self.prioritized_time_per_request * requests)
            limit = share if limit <= 0 else min(limit, share)
        self._deadline = self.planning_clock() + limit if limit > 0 else None

    def _budget_spent(self) -> bool:
        return self._deadline is not None and self.planning_clock() > self._deadline

    def _plan_guarded(self, r: PlanRequest, asking: FrozenSet[str]) -> NavAnswer:
        """_plan, with a planner error answered for this request alone (state rolled back);
        once the batch's prioritized budget is spent, SEARCH_LIMIT without a search (the
        complete search, _rescue, plans what is left)."""
        if self._budget_spent():
            return NavAnswer(Outcome.SEARCH_LIMIT, "robot %s: prioritized planning spent its "
                             "time for this batch" % r.robot)
        saved = self._save()
        try:
            return self._plan(r, asking)
        except Exception as e:   # a planner bug must not fail the robots planned with it
            self._load(saved)
            return NavAnswer(Outcome.SEARCH_LIMIT, "robot %s: the planner failed on this "
                             "request: %s: %s" % (r.robot, type(e).__name__, e))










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
        floor = self.report_floor(r.robot) - steps[0].step
        if found.waited > max(0, floor):
            msg += " (waits %d steps at its start so that others get away)" % found.waited
        elif found.waited:
            msg += " (waits %d steps at its start, past the step it last reported)" % found.waited
        waiting = sorted(robot for robot in overruled if robot in asking and robot != r.robot
                         and self._crosses(found, robot))
        if waiting:
            msg += " (through where %s stand%s without a path: they must leave first)" % (
                ", ".join(waiting), "" if len(waiting) > 1 else "s")
        answer = NavAnswer(Outcome.PLANNED, "robot %s: %s" % (r.robot, msg), steps,
                           waited=int(found.waited))
        answer.expansions = expansions
        return answer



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


    # answers of prioritized planning the complete search may improve on
    RESCUED = (Outcome.BLOCKED, Outcome.SEARCH_LIMIT)

    def _rescue(self, requests: Sequence[PlanRequest], planned: Dict[int, NavAnswer],
                before: Tuple[Any, ...], failed_already: str = "") -> Dict[int, NavAnswer]:
        """Prioritized planning left requests of the batch BLOCKED (or its search failed on
        them): the backend's complete search (_complete_batch) plans the batch again from the
        state `before` it, standing robots included. Its answers replace the prioritized ones
        when they give more paths; otherwise the prioritized state and answers stay, the failed
        ones saying why the complete search did not help. `failed_already`: why the complete
        search, already run from `before` for this batch, found nothing (it is not run again)."""
        failed = [i for i, a in planned.items() if a.outcome in self.RESCUED]
        if not failed or not self._has_complete_search():
            return planned
        after = self._save()
        rescued = failed_already or self._complete_from(requests, planned, before)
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


    def _complete_answers(self, requests: Dict[int, PlanRequest], steps: Dict[str, List[PathStep]],
                          waited: Dict[str, int], previous: Dict[str, Any], goals: Dict[str, Cell],
                          unplaced: Dict[str, str], search: Tuple[int, int, float],
                          holders: Callable[[PlanRequest], List[str]],
                          units: Tuple[str, str]) -> Dict[int, NavAnswer]:
        """The answers of a batch the backend's complete search planned (_complete_batch):
        `steps`/`waited` per robot that moves, `goals`/`unplaced` the search's, `search` its
        (agents, configurations, seconds), `holders(r)` who holds r's goals for good, `units`
        the backend's words for a path's parts and its waits ("steps", "steps"). The moves of
        robots that did not ask are reported as yield moves."""
        agents, explored, seconds = search
        note = ("by the complete search over %d robots, prioritized planning having left "
                "requests without a path: %d configurations, %.3f s" % (agents, explored, seconds))
        answers: Dict[int, NavAnswer] = {}
        for i, r in requests.items():
            if r.robot in unplaced:
                answers[i] = NavAnswer(Outcome.BLOCKED, "robot %s: no path to %s: %s (%s)" % (
                    r.robot, list(r.goal), unplaced[r.robot], note), blocking=tuple(holders(r)))
                continue
            if r.robot not in steps:
                continue
            path = steps[r.robot]
            msg = "robot %s: planned %d %s, arrival at step %d" % (
                r.robot, len(path) - 1, units[0], path[-1].step)
            goal = goals[r.robot]
            if goal != as_cell(r.goal):
                msg += " on slot %s of the waypoint at %s" % (list(goal), list(r.goal))
            if waited[r.robot]:
                msg += " (waits %d %s at its start)" % (waited[r.robot], units[1])
            answers[i] = NavAnswer(Outcome.PLANNED, "%s (%s)" % (msg, note), path,
                                   waited=waited[r.robot], expansions=explored)
            self._taken[r.robot] = previous[r.robot]
        asking = {r.robot for r in requests.values()}
        moves = {robot: s for robot, s in steps.items() if robot not in asking or robot in unplaced}
        self._attach_yields(answers, moves)
        return answers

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


































