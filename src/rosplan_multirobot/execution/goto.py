"""One robot's goto, without ROS: follow the space-time path nav gives it, repair locally when the
path is refused or the drive fails, drive the yield moves nav gives it between actions, and,
when the action gives up, recover a waypoint for its robot_at.

The ROS interface (ros/nodes/goto_waypoint.py) gives the core its ports (`GotoPorts`): the
clock, the odometry, nav's services, the velocity command and the board's topics. The rules:

- A dispatch is checked first: the robot must be at its `from` (within the tolerance of one of
  the waypoint's slots), unless it left that waypoint for a yield move (then it drives from
  where it stands).
- A refused path or a failed drive is repaired locally (execution/repair.py): the robot stands
  where it stopped (nav's park: never unreserved) and asks again from there, within the
  action's time budget. A robot nav queued at a busy goal drives to its waiting place first.
- When it gives up, recovery records robot_at only for a waypoint the robot is at, else drives
  it to the nearest waypoint it can reach first.
- Between actions the robot drives the yield moves nav gives it (it stands in somebody's way);
  robot_at stays the waypoint it left.
- While its odometry is older than max_pose_age the robot is stopped and holds its place (the
  drive goes on when the odometry is fresh again; each such episode is logged once).
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Any, Callable, List, Optional, Protocol, Sequence, Tuple

from ..actions.recovery import recovered_waypoint, waypoints_by_distance
from ..angles import heading_of_yaw
from ..nav.navigator import Cell, Outcome, PathKind, Pose
from ..nav.slots import at_waypoint
from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from .controller import RUNNING, SUCCEEDED, ControllerGains, FollowerBase, PathFollower
from .repair import DriveFailure, RepairPolicy, path_timeout
from .sync import PlanBoard, Step
from .timed import TimedPathFollower

# (ok, why it failed, nav's outcome, reason)
Drive = Tuple[bool, Optional[DriveFailure], Optional[Outcome], str]


@dataclass
class PlanAnswer:
    """nav's answer to one path request: the path (steps, and `wire`, the message's own steps,
    republished as they came), or why there is none."""
    steps: List[Step] = field(default_factory=list)
    wire: Sequence[Any] = ()
    outcome: Optional[Outcome] = None
    failure: Optional[DriveFailure] = None
    why: str = ""
    message: str = ""       # nav's own words (a queued robot's waiting place)
    reserved: bool = False  # nav answered with a path (or a waiting place) it now holds


@dataclass
class Standing:
    """Where nav holds a parked robot: one step (and its message, republished as it came)."""
    step: Step
    wire: Any


class CancellableGoal(Protocol):
    """The accepted action a drive belongs to (ActionGoal)."""

    action_id: int
    cancelled: threading.Event

    def wait(self, seconds: float) -> bool: ...


class GotoPorts(Protocol):
    """What the core asks of the robot's ROS side."""

    def now(self) -> float: ...                      # sim time, s

    def wall(self) -> float: ...                     # wall time, s (monotonic)

    def shutdown(self) -> bool: ...

    def pose(self) -> Tuple[Optional[Pose], Optional[float]]: ...   # latest pose, its stamp

    def current_pose(self, timeout: float = 5.0) -> Optional[Pose]: ...

    def pose_at_rest(self, timeout: float = 3.0) -> Optional[Pose]: ...

    def plan(self, start: Cell, heading: int, goal: Cell) -> PlanAnswer: ...

    def park(self, pose: Pose) -> Tuple[bool, Optional[Standing]]: ...   # (nav answered, standing)

    def publish_path(self, action_id: int, wire: Sequence[Any]) -> None: ...

    def command(self, linear: float, angular: float) -> None: ...

    def report(self, step: Optional[Step]) -> None: ...   # None: nothing to repeat any more

    def merge_reservations(self, board: PlanBoard, lock: threading.Lock) -> None: ...

    def settle(self) -> None: ...                    # the wall-time pause before following

    def ticker(self) -> Callable[[], None]: ...      # sleeps one control period

    def path_kind(self) -> PathKind: ...

    def log(self, level: str, text: str) -> None: ...   # 'info', 'warn', 'error'


@dataclass
class GotoSettings:
    gains: ControllerGains
    block_timeout: float = 30.0
    parked_timeout: float = 5.0
    sync_distance: float = 0.44
    path_timeout: float = 0.0            # s, fixed; 0: from the plan
    path_timeout_factor: float = 3.0
    path_timeout_margin: float = 20.0
    action_timeout_factor: float = 0.0
    max_pose_age: float = FollowerBase.max_pose_age
    tolerance: float = 0.0               # m from a waypoint's slot that counts as at it
    fail_drive: int = 0                  # the drive that stops half-way (an injected failure)
    from_key: str = DEFAULT_VOCABULARY.from_key   # the dispatch's parameter naming where it starts
    location_predicate: str = DEFAULT_VOCABULARY.at
    odom_topic: str = "odom"             # for the messages: where odometry comes from
    policy: RepairPolicy = field(default_factory=RepairPolicy)


@dataclass
class _Yield:
    steps: List[Step]
    wire: Sequence[Any]
    stamp: float


class GotoCore:
    """One robot's drives (see the module's docstring); `busy` is held by whoever drives."""

    def __init__(self, robot: str, world: Any, settings: GotoSettings, ports: GotoPorts,
                 location: Optional[str], board: Optional[PlanBoard] = None,
                 board_lock: Optional[threading.Lock] = None) -> None:
        """board, board_lock: a board shared with the other robots of this process (kept up to
        date by its owner, not by on_path / on_report); default: the robot's own."""
        self.robot, self.world, self.settings, self.ports = robot, world, settings, ports
        self.board = board if board is not None else PlanBoard()
        self.board_lock = board_lock if board_lock is not None else threading.Lock()
        self.busy = threading.Lock()    # one robot drives one path at a time
        # the waypoint the knowledge base has this robot at (what recovery moves), and the one
        # it left for a yield move (its robot_at is kept: the next goto from it is fine)
        self.location = location
        self.displaced_from: Optional[str] = None
        self.drives = 0
        self.yield_lock = threading.Lock()
        self.pending_yield: Optional[_Yield] = None   # the latest yield move nav gave this robot
        # set when a yield move may be driven now (one arrived, or an action ended with one
        # pending): the worker that drives them between actions waits on it, where polling it
        # woke a hundred threads ten times a second in a fleet host
        self.yield_ready = threading.Event()
        self.driving_yield: Optional[_Yield] = None   # the yield move being driven now
        # sim time this robot's latest path or parking was answered: nav replaced any yield move
        # it gave the robot before (a yield stamped earlier is not driven)
        self.reserved_at = 0.0

    # ------------------------------------------------------------ the board
    def on_path(self, robot: str, steps: List[Step]) -> None:
        if robot != self.robot:
            with self.board_lock:
                self.board.set_path(robot, steps)

    def on_report(self, robot: str, step: float, cell: Cell) -> None:
        with self.board_lock:
            self.board.report(robot, step, cell)

    def on_yield(self, robot: str, steps: List[Step], wire: Sequence[Any], stamp: float) -> None:
        """nav gave a robot a yield move: every board learns it at once (the yielder's own path
        follows when it starts); ours is driven between actions."""
        if robot != self.robot:
            self.on_path(robot, steps)
            return
        self.take_yield(steps, wire, stamp)

    def take_yield(self, steps: List[Step], wire: Sequence[Any], stamp: float) -> None:
        """A yield move nav gave this robot, to be driven between actions."""
        with self.yield_lock:
            driving = self.driving_yield
            if driving is not None and _same_steps(steps, driving.steps):
                return          # the move it is driving, told again: not to be driven twice
            self.pending_yield = _Yield(steps, wire, stamp)
        self.yield_ready.set()

    # ------------------------------------------------------------ the action
    def goto(self, goal: CancellableGoal, source: Optional[str], target: str, accepted: float,
             duration: float, recovered: Callable[[str, str], None]) -> Tuple[bool, str]:
        """The action: drive from `source` to waypoint `target`; (ok, why not). `recovered`
        (waypoint, why) is told where a failed action left the robot."""
        if not self.busy.acquire(timeout=1.0):
            # a yield move may be under way: it ends soon, the action then plans from there
            if not self._acquire_busy(goal, 60.0):
                return False, "robot %s is still driving another path" % self.robot
        try:
            # a yield move nav gave this robot comes first: nav has it as the robot's path
            self.drive_pending_yield()
            if source is not None:
                refused, recover = self._check_source(goal, source)
                if recover:
                    self.recover(goal, refused, None, source, recovered)
                if refused:
                    return False, refused
            deadline = None
            if self.settings.action_timeout_factor > 0 and duration > 0:
                deadline = accepted + duration * self.settings.action_timeout_factor
            ok, reason = self.drive_with_repair(goal, target, deadline)
            if ok:
                self.location, self.displaced_from = target, None
                return True, ""
            self.recover(goal, reason, target, source, recovered)
            return False, reason
        finally:
            self.ports.command(0.0, 0.0)
            self.busy.release()
            if self.yield_pending():
                self.yield_ready.set()

    def _check_source(self, goal: CancellableGoal, source: str) -> Tuple[str, bool]:
        """('', False) when the robot is at `source` (or left it for a yield move), else (why
        not, whether to recover its location: not without odometry)."""
        pose = self.ports.current_pose()
        if pose is None:
            return "no odometry on %s" % self.settings.odom_topic, False
        if source == self.displaced_from == self.location:
            self.ports.log("info", "action %d from %s: the robot left %s for a yield move and "
                           "drives from where it stands" % (goal.action_id, source, source))
            return "", False
        if at_waypoint(self.world, source, pose[0], pose[1], self.settings.tolerance):
            return "", False
        where = recovered_waypoint(self.world, pose[0], pose[1], self.settings.tolerance)
        return "robot %s is not at %s (the dispatch's %s): it is at %s" % (
            self.robot, source, self.settings.from_key,
            where or "(%.2f, %.2f), no waypoint" % pose[:2]), True

    def _acquire_busy(self, goal: CancellableGoal, seconds: float) -> bool:
        end = self.ports.wall() + seconds
        while self.ports.wall() < end and not self.ports.shutdown() and not goal.cancelled.is_set():
            if self.busy.acquire(timeout=0.2):
                return True
        return False

    def drive_with_repair(self, goal: CancellableGoal, target: str,
                          deadline: Optional[float]) -> Tuple[bool, str]:
        """Drive to `target`; after a refused path or a failed drive, stand where the robot is
        and ask again (local repair) until the policy gives up."""
        attempt = 0
        queued_since: Optional[float] = None
        while True:
            attempt += 1
            ok, failure, outcome, reason = self.drive(self.world.waypoints[target], goal, goal.action_id)
            if outcome is Outcome.QUEUED:
                attempt -= 1           # a turn to wait for is no failed attempt
                queued_since = self.ports.now() if queued_since is None else queued_since
            if ok:
                if attempt > 1:
                    self.ports.log("info", "action %d reached %s after %d local repairs"
                                   % (goal.action_id, target, attempt - 1))
                return True, ""
            self.ports.command(0.0, 0.0)
            assert failure is not None, "a failed drive says why"
            # after a refused path the robot has not moved: nav holds it where it asked from,
            # or has just given it a yield move (a head-on meeting), which a parking would undo
            drove = failure not in (DriveFailure.NO_PATH, DriveFailure.NAV_UNAVAILABLE)
            parked = self.park_here() if drove else None
            now = self.ports.now()
            decision = self.settings.policy.decide(
                failure, outcome, attempt, now, deadline, now - queued_since if queued_since is not None else 0.0)
            if not decision.retry:
                return False, "%s (%s)" % (reason, decision.reason)
            self.ports.log("warn", "action %d: %s; local repair, %s in %.1f s"
                           % (goal.action_id, reason, decision.reason, decision.delay))
            if parked is not None and self._settle_on_standing(*parked):
                self.park_here()           # nav lets go of the cell it no longer reaches into
            self.drive_pending_yield()     # the others' paths wait for it to get out of the way
            if not goal.wait(decision.delay):
                return False, "cancelled"
            self.drive_pending_yield()

    def _plan(self, goal_cell: Cell) -> PlanAnswer:
        """One path request from where the robot stands."""
        pose = self.ports.current_pose()
        if pose is None:
            return PlanAnswer(failure=DriveFailure.NO_ODOMETRY, why="no odometry on %s" % self.settings.odom_topic)
        cell = self.world.cell_of(pose[0], pose[1])
        answer = self.ports.plan(cell, heading_of_yaw(pose[2]), goal_cell)
        if answer.reserved:
            # a refused request leaves nav's reservation of the robot as it was: its
            # standing, or a yield move nav gave it in the same batch (to be driven)
            self.reserved_at = self.ports.now()
        return answer

    def drive(self, goal_cell: Cell, goal: Optional[CancellableGoal], action_id: int) -> Drive:
        """Plan and follow one path (`goal`: the action whose cancel stops it, or None)."""
        answer = self._plan(goal_cell)
        if answer.failure is not None:
            if answer.outcome is Outcome.QUEUED and answer.steps:
                # nav queued the robot at a busy goal: drive to the waiting place it reserved,
                # then ask again from there (a failed drive there is repaired as any other)
                self.ports.log("info", answer.message)
                drove = self.follow(answer.steps, answer.wire, goal, action_id)
                if not drove[0]:
                    return drove
            return False, answer.failure, answer.outcome, answer.why
        return self.follow(answer.steps, answer.wire, goal, action_id)

    def _follower(self, steps: List[Step]) -> FollowerBase:
        s = self.settings
        follower: FollowerBase
        if self.ports.path_kind() is PathKind.TIMED_POSES:
            follower = TimedPathFollower(self.robot, steps, self.board, s.gains, s.block_timeout,
                                         s.sync_distance, parked_timeout=s.parked_timeout)
        else:
            follower = PathFollower(self.robot, steps, self.world.cell_center, self.board, s.gains,
                                    s.block_timeout, s.parked_timeout)
        follower.max_pose_age = s.max_pose_age
        return follower

    def follow(self, steps: List[Step], wire: Sequence[Any], goal: Optional[CancellableGoal],
               action_id: int, settle: bool = False) -> Drive:
        """Publish and follow one path. `settle`: the robot's standing, driven onto its centre
        (no drive the injected failure counts, and nothing to report: nav has it standing there)."""
        self.ports.report(None)
        self.ports.publish_path(action_id, wire)
        self.ports.log("info", "path of %d steps from %s to %s (steps %d..%d)" % (
            len(steps), steps[0].cell, steps[-1].cell, steps[0].step, steps[-1].step))
        # Paths planned just before ours travel on another connection; give them a moment to
        # arrive (in wall time: sim time may run many times faster) so the board is complete.
        self.ports.settle()
        self.ports.merge_reservations(self.board, self.board_lock)
        with self.board_lock:
            follower = self._follower(steps)
        stop_at = None
        if not settle:
            self.drives += 1
            stop_at = len(steps) // 2 if self.drives == self.settings.fail_drive else None
        s = self.settings
        limit = s.path_timeout or path_timeout(steps[-1].time, s.path_timeout_factor, s.path_timeout_margin)
        self._control_loop(follower, steps, goal, limit, stop_at, settle)
        if follower.status is SUCCEEDED:
            return True, None, None, ""
        return False, follower.failure or DriveFailure.CANCELLED, None, (
            follower.reason or "path following stopped")

    def _control_loop(self, follower: FollowerBase, steps: List[Step], goal: Optional[CancellableGoal],
                      limit: float, stop_at: Optional[int], settle: bool) -> None:
        """Tick the follower on the odometry at the control rate until it ends: cancels, the
        path's time limit and the injected stop end it early."""
        tick_sleep = self.ports.ticker()
        last_blocked = None
        started = self.ports.now()
        stale_since: Optional[float] = None    # sim time the odometry went stale, while it is
        while not self.ports.shutdown():
            if goal is not None and goal.cancelled.is_set():
                follower.cancel("cancelled")
            if limit > 0 and self.ports.now() - started > limit:
                follower.cancel("path not done after %.1f s (planned %.1f s)"
                                % (limit, steps[-1].time), DriveFailure.PATH_TIMEOUT)
            if stop_at is not None and follower.index >= stop_at:
                follower.cancel("stopped on its way at step %d of %d (~fail_drives: drive %d)"
                                % (follower.index, len(steps), self.settings.fail_drive),
                                DriveFailure.STOPPED)
            pose, pose_time = self.ports.pose()
            assert pose is not None, "a path is followed once odometry has arrived"
            now = self.ports.now()
            stale_since = self._odometry_episode(stale_since, now, pose_time)
            with self.board_lock:
                tick = follower.tick(pose, now, pose_time)
            for reached in tick.reached:
                if not settle:
                    self.ports.report(reached)
            if tick.blocked_by != last_blocked and tick.blocked_by:
                self.ports.log("info", "waiting for %s" % tick.blocked_by)
            last_blocked = tick.blocked_by
            if tick.status is not RUNNING:
                break
            if stale_since is None:
                self.ports.command(tick.linear, tick.angular)
            else:
                self.ports.command(0.0, 0.0)   # the follower holds too; no command on old data
            tick_sleep()

    def _odometry_episode(self, stale_since: Optional[float], now: float,
                          pose_time: Optional[float]) -> Optional[float]:
        """When the odometry went stale (older than max_pose_age), None while it is fresh; the
        start and the end of each stale episode are logged once. The robot stops and holds its
        place meanwhile (the drive is not failed for it; its path time limit still runs): a
        command held on a pose the robot has long left drives it on past where it must stop.
        A clock skew between the odometry's stamps and this node's clock holds it for good,
        which the message names."""
        age = 0.0 if pose_time is None else now - pose_time
        limit = self.settings.max_pose_age
        if age > limit:
            if stale_since is None:
                self.ports.log("warn", "odometry on %s is %.2f s old (~max_pose_age %.2f s): the "
                               "robot stops and holds until it is fresh (or the odometry's "
                               "stamps and this node's clock disagree)"
                               % (self.settings.odom_topic, age, limit))
                return now
            return stale_since
        if stale_since is not None:
            self.ports.log("info", "odometry on %s fresh again after %.1f s held: driving on"
                           % (self.settings.odom_topic, now - stale_since))
        return None

    def park_here(self) -> Optional[Tuple[Standing, Pose]]:
        """Stand where the robot came to rest: nav replaces its path by a standing there in one
        step, and every board learns it. (standing, pose parked at), or None."""
        pose = self.ports.pose_at_rest()
        if pose is None:
            self.ports.log("error", "no odometry: cannot tell nav where the robot stands")
            return None
        answered, standing = self.ports.park(pose)
        if answered:
            self.reserved_at = self.ports.now()
        if standing is None:
            return None
        # the standing is this robot's path now: others' boards learn it (parked at once)
        self.ports.report(None)
        self.ports.publish_path(-1, [standing.wire])
        return standing, pose

    def _settle_on_standing(self, standing: Standing, pose: Pose) -> bool:
        """A robot that stopped between two cells stands on the cell its centre is in, but its
        disc reaches into the next: nav holds both, the others' boards only the standing's
        cell, so a robot planned into the other one earlier drives in beside it (3.6 cm off
        in a warehouse run). Drive it onto its cell's centre at once (grid paths: a roadmap
        standing is where the robot stands), when the robot is to drive on anyway (a local
        repair; a cancelled robot stays where it stopped). True when it drove."""
        if self.ports.path_kind() is PathKind.TIMED_POSES:
            return False
        cx, cy = self.world.cell_center(standing.step.cell)
        if math.hypot(cx - pose[0], cy - pose[1]) <= self.settings.gains.position_tolerance:
            return False
        ok, _, _, reason = self.follow([standing.step], [standing.wire], None, -1, settle=True)
        if not ok:
            self.ports.log("warn", "could not settle on cell %s: %s" % (standing.step.cell, reason))
        self.ports.command(0.0, 0.0)
        return True

    # ------------------------------------------------------------ yields
    def yield_pending(self) -> bool:
        with self.yield_lock:
            return self.pending_yield is not None

    def drive_pending_yield(self) -> None:
        """Drive the yield move nav gave this robot (the caller holds `busy`)."""
        with self.yield_lock:
            move, self.pending_yield = self.pending_yield, None
        if move is None or not move.steps:
            return
        try:
            with self.yield_lock:
                self.driving_yield = move
            self._drive_yield(move)
        finally:
            with self.yield_lock:
                self.driving_yield = None

    def _drive_yield(self, move: _Yield) -> None:
        if move.stamp <= self.reserved_at:
            # given before nav answered this robot's own path or parking, which replaced it
            # (nav serves one request at a time and publishes a batch's yields before its
            # answers): driven now, it would start where the robot no longer is
            self.ports.log("info", "yield move of %d steps from %.2f s dropped: nav has given this "
                           "robot a path or parking since" % (len(move.steps), move.stamp))
            return
        self.ports.log("info", "yield move of %d steps to %s" % (len(move.steps), move.steps[-1].cell))
        ok, _, _, reason = self.follow(move.steps, move.wire, None, -1)
        if not ok:
            self.ports.log("warn", "yield move failed: %s" % reason)
            self.ports.command(0.0, 0.0)
            self.park_here()
        pose = self.ports.pose_at_rest()
        if pose is None or self.location is None:
            return
        if not at_waypoint(self.world, self.location, pose[0], pose[1], self.settings.tolerance):
            # robot_at stays its waypoint (the plan may still send it on from there): the next
            # goto from it starts where the robot stands
            self.displaced_from = self.location
            self.ports.log("info", "moved away from %s to let others pass; %s kept"
                           % (self.location, self.settings.location_predicate))
        else:
            self.displaced_from = None

    # ------------------------------------------------------------ recovery
    def recover(self, goal: CancellableGoal, reason: str, target: Optional[str], source: Optional[str],
                recovered: Callable[[str, str], None]) -> None:
        """After the action gave up: robot_at for the waypoint the robot is at, or, when it is
        at none, for the nearest one it can drive to first; it stands where it ends up."""
        pose = self.ports.pose_at_rest()
        if pose is None:
            self.ports.log("error", "action %d failed (%s) and there is no odometry: %s not restored"
                           % (goal.action_id, reason, self.settings.location_predicate))
            return
        where = recovered_waypoint(self.world, pose[0], pose[1], self.settings.tolerance,
                                   [p for p in (source, target) if p])
        if where is None:
            where = self._drive_to_nearest(goal, pose)
        if where is None:
            self.ports.log("error", "action %d failed (%s); the robot is at no waypoint: %s not restored"
                           % (goal.action_id, reason, self.settings.location_predicate))
            self.location = None
            return
        recovered(where, "recovery of action %d (%s)" % (goal.action_id, reason))
        self.location, self.displaced_from = where, None

    def _drive_to_nearest(self, goal: CancellableGoal, pose: Pose) -> Optional[str]:
        # even after a cancel: a robot recorded nowhere cannot be replanned
        for name in waypoints_by_distance(self.world, pose[0], pose[1])[:3]:
            self.ports.log("warn", "action %d failed at (%.2f, %.2f), at no waypoint: driving to %s"
                           % (goal.action_id, pose[0], pose[1], name))
            ok, _, _, why = self.drive(self.world.waypoints[name], None, goal.action_id)
            if ok:
                return name
            self.ports.command(0.0, 0.0)
            self.park_here()
            self.ports.log("warn", "cannot reach %s: %s" % (name, why))
        return None


def _same_steps(a: Sequence[Step], b: Sequence[Step]) -> bool:
    return [(s.step, s.x, s.y) for s in a] == [(s.step, s.x, s.y) for s in b]
