"""Odometry-only controller for one grid path: turn to the planned heading, drive to the cell
centre, with the synchronisation rule of sync.PlanBoard in front of
every cell entry.

Pure and clock-injected: tick(pose, now) returns the velocity command and what happened, so the
same code runs against a kinematic model in the unit tests and against /odom in the ROS node.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Callable, List, Optional, Sequence, Tuple

from ..angles import HEADING_YAW, wrap_angle
from ..geometry import clamp
from .repair import DriveFailure
from .sync import Cell, PlanBoard, Pose, Step


class FollowerStatus(Enum):
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


RUNNING, SUCCEEDED, FAILED = FollowerStatus.RUNNING, FollowerStatus.SUCCEEDED, FollowerStatus.FAILED


@dataclass(frozen=True)
class ControllerGains:
    max_linear: float = 0.5          # m/s
    max_angular: float = 2.5         # rad/s
    k_linear: float = 2.0            # 1/s, speed per metre to go
    k_angular: float = 4.0           # 1/s, turn rate per radian of error
    min_linear: float = 0.05         # m/s, so the last centimetres do not take forever
    heading_tolerance: float = 0.08  # rad: turned enough
    drive_heading_limit: float = 0.12  # rad: stop and turn in place beyond this error (narrow
                                     # corridors leave 7 cm a side: no arcs at corners)
    # rad/s^2 a turn is planned to stop with (the simulated drive brakes at 4: some left for
    # the loop's delay and the speed perturbation)
    angular_deceleration: float = 2.8
    # m/s^2 a stop at a cell centre is planned with. The drive (a Kobuki) brakes at 1: the
    # proportional approach alone (k_linear x distance) asks for k_linear x speed, 1.2 m/s^2
    # at 0.6 m/s, and kept full speed until 0.3 m before the centre, so one late command on a
    # loaded machine left the robot 10 cm past the cell it turns in, towards the robot in the
    # next. Half the drive's braking leaves the rest for such delays.
    linear_deceleration: float = 0.5
    position_tolerance: float = 0.04  # m: reached a cell centre
    # m before the centre: reached, when driving straight on. Reaching a cell is the report that
    # lets the next robot into the cell behind, so a robot that reports it must not reach back
    # into that cell: pass_tolerance + radius stays under half a cell (0.05 + 0.18 < 0.25; at
    # 0.12 a robot held right after the report stood 5 cm inside the cell it had left, and the
    # robot let in there touched it)
    pass_tolerance: float = 0.05
    # A starved loop sends no next command: the last one stays in force until the base's
    # watchdog stops the robot (bullet_sim's ~cmd_vel_timeout, 0.5 s), braking at its own
    # limit (1 m/s^2). At 100 robots on two cores a loop went quiet for 0.5 s at 0.45 m/s a
    # quarter cell before its stop and coasted 15 cm past it into the robot standing in the
    # next cell. So a stop is approached no faster than the robot can go and still stop within
    # lapse_overshoot past it when its command lapses (0 lapse time: no such cap).
    command_lapse: float = 0.5       # s a command stays in force without a next one
    lapse_deceleration: float = 1.0  # m/s^2 the base brakes with when it lapses
    lapse_overshoot: float = 0.05    # m past the stop a lapsed command may leave the robot


@dataclass
class Tick:
    linear: float = 0.0
    angular: float = 0.0
    reached: List[Step] = field(default_factory=list)   # cells reached this tick (sub-goals)
    blocked_by: List[Tuple[str, float]] = field(default_factory=list)
    status: FollowerStatus = RUNNING
    reason: str = ""


class FollowerBase:
    """What both path followers (cells: PathFollower; timed poses: TimedPathFollower) share:
    the status, cancel, and the estimate of the control loop's period."""

    # The loop is a delay: the pose a tick sees is one period old and its command holds for a
    # period. At a high real-time factor on a busy machine that period is tenths of a simulated
    # second, and a proportional turn with gain k overshoots and oscillates for ever once
    # k * period nears 1.5 (the robot never settles within heading_tolerance: the previous 8x
    # failure). The gains are capped to keep k * period <= LOOP_MARGIN, and the floor on the
    # turn rate to less than one tolerance per period.
    LOOP_MARGIN = 0.5
    # s (the clock of tick's `now`): a pose older than this is not driven on; the robot is held
    # until odometry is fresh again. A command holds until the next one, so a follower that
    # keeps commanding the speed for a pose the robot has long left drives it through the cell
    # it should stop in (on a loaded machine a robot ran 0.3 m past its turn into an aisle
    # another robot was coming down). Below that age, the age adds to the loop's delay.
    max_pose_age = 0.25
    # m: a path whose first step is farther than this from the robot at its first tick is not
    # driven (a path planned for where the robot no longer is, such as a yield move given
    # before the robot drove on: following it drives straight across whatever stands
    # between); nav starts a path within the robot's cell
    start_tolerance = 0.5

    def __init__(self, robot: str, steps: Sequence[Step], board: PlanBoard,
                 gains: ControllerGains, block_timeout: float,
                 parked_timeout: Optional[float] = None):
        """block_timeout: s a robot may be held by the plan order before the drive fails;
        parked_timeout (default 5 s, at most block_timeout): s it may be held by robots that
        stand where it has to go (waiting will not help: nav plans again around them)."""
        if not steps:
            raise ValueError("robot %s: empty path" % robot)
        self.robot = robot
        self.steps = list(steps)
        self.board = board
        self.gains = gains
        self.block_timeout = block_timeout
        self.parked_timeout = min(block_timeout, 5.0 if parked_timeout is None else parked_timeout)
        self.failure: Optional[DriveFailure] = None
        self.index = 0               # the last step (pose) reached
        self.blocked_since: Optional[float] = None
        self.total_blocked = 0.0
        self.status = RUNNING
        self.reason = ""
        self._started = False
        self._last_now: Optional[float] = None
        self._period = 0.0           # smoothed time between ticks (the loop's delay)
        self._pose_age = 0.0         # age of the pose of the latest tick

    def _held(self, out: Tick, now: float, blockers: List[Tuple[str, float]]) -> bool:
        """This tick the sync rule holds the robot for `blockers`; True once that has lasted
        longer than the block timeout, or the parked timeout when every blocker stands where
        this robot has to go for good (the caller fails)."""
        if self.blocked_since is None:
            self.blocked_since = now
        out.blocked_by = blockers
        parked = all(math.isinf(b[1]) for b in blockers)
        if now - self.blocked_since > (self.parked_timeout if parked else self.block_timeout):
            self.failure = DriveFailure.PARKED_IN_THE_WAY if parked else DriveFailure.BLOCKED
            return True
        return False

    def _blocked_since(self) -> float:
        """When the current hold began (only asked while the robot is held)."""
        assert self.blocked_since is not None, "the robot is not held"
        return self.blocked_since

    def _released(self, now: float) -> None:
        if self.blocked_since is not None:
            self.total_blocked += now - self.blocked_since
            self.blocked_since = None

    def gain_cap(self) -> float:
        """The highest feedback gain (1/s) the loop's delay allows: LOOP_MARGIN / (period +
        age of the pose) (no cap before the period is known)."""
        delay = self._period + self._pose_age
        return self.LOOP_MARGIN / delay if self._period > 0.0 else math.inf

    def braking_rate(self, distance: float, deceleration: float) -> float:
        """The highest speed from which the robot still stops within `distance` (m or rad):
        it keeps that speed for the loop's delay (period + pose age) before a new command
        takes effect, then brakes with `deceleration`. A turn commanded at full rate until the
        heading is reached overshoots by rate x delay + rate^2 / (2 deceleration): 45 degrees
        at 2.4 rad/s on a loaded machine, and the robot then drove off across its cell."""
        delay = self._period + self._pose_age
        return deceleration * (math.sqrt(delay * delay + 2.0 * max(0.0, distance) / deceleration)
                               - delay)

    def lapse_speed(self, distance: float) -> float:
        """The highest speed from which a robot whose command now lapses (no next one: it
        holds for the pose's age plus command_lapse, then the base brakes at
        lapse_deceleration) stops within lapse_overshoot past `distance` m."""
        g = self.gains
        if g.command_lapse <= 0.0:
            return math.inf
        hold = g.command_lapse + self._pose_age
        a = g.lapse_deceleration
        room = max(0.0, distance) + g.lapse_overshoot
        return a * (math.sqrt(hold * hold + 2.0 * room / a) - hold)

    def _pose_is_stale(self, now: float, pose_time: Optional[float]) -> bool:
        """Record the age of this tick's pose (taken at `pose_time`; None: now); True when it
        is older than max_pose_age (the caller holds the robot)."""
        self._pose_age = 0.0 if pose_time is None else max(0.0, now - pose_time)
        return self._pose_age > self.max_pose_age

    def _track_period(self, now: float) -> float:
        """Smooth the time between ticks (the loop's delay, which caps the gains) and return
        this tick's step, clipped so that a long gap does not jump a plan ahead."""
        dt = 0.0
        if self._last_now is not None:
            dt = now - self._last_now
            if 0.0 < dt < 2.0:
                self._period = dt if self._period == 0.0 else 0.7 * self._period + 0.3 * dt
            dt = max(0.0, min(dt, 0.5))
        self._last_now = now
        return dt

    def tick(self, pose: Pose, now: float, pose_time: Optional[float] = None) -> Tick:
        """One control step: the velocity command at time `now` for the robot at `pose`, as
        measured at `pose_time` (None: now)."""
        raise NotImplementedError

    def cancel(self, reason: str = "cancelled",
               failure: DriveFailure = DriveFailure.CANCELLED) -> None:
        """Stop following (the caller stops the robot): failed with `reason` and `failure`."""
        if self.status == RUNNING:
            self.status, self.reason, self.failure = FAILED, reason, failure

    def start_position(self) -> Tuple[float, float]:
        """World (x, y) of the path's first step."""
        raise NotImplementedError

    def _begin_tick(self, pose: Pose) -> Tick:
        """This tick's answer so far: the status, and the first step reported on the first
        tick; on the first tick, FAILED (DriveFailure.OFF_START) when the robot at `pose` is
        more than start_tolerance from the path's start (nothing is reported or driven)."""
        if self.status == RUNNING and not self._started:
            fx, fy = self.start_position()
            off = math.hypot(fx - pose[0], fy - pose[1])
            if off > self.start_tolerance:
                self.status, self.failure = FAILED, DriveFailure.OFF_START
                self.reason = ("the path starts at (%.2f, %.2f), %.2f m from the robot at "
                               "(%.2f, %.2f) (more than %.2f m): not driven"
                               % (fx, fy, off, pose[0], pose[1], self.start_tolerance))
        out = Tick(status=self.status, reason=self.reason)
        if self.status == RUNNING and not self._started:
            self._started = True
            out.reached.append(self.steps[0])
        return out


def describe_blocker(blocker: Tuple[str, float], what: str) -> str:
    robot, step = blocker
    if math.isinf(step):
        return "%s, which stands there" % robot
    return "%s to %s %s" % (robot, what, ("%d" % step) if float(step).is_integer() else
                            ("%.1f" % step))


class PathFollower(FollowerBase):
    """Follows one robot's planned steps. cell_center maps a cell to world (x, y)."""

    def __init__(self, robot: str, steps: Sequence[Step],
                 cell_center: Callable[[Cell], Tuple[float, float]], board: PlanBoard,
                 gains: ControllerGains = ControllerGains(), block_timeout: float = 30.0,
                 parked_timeout: Optional[float] = None) -> None:
        super().__init__(robot, steps, board, gains, block_timeout, parked_timeout)
        self.cell_center = cell_center   # index: the step whose cell and heading were reached

    @property
    def current(self) -> Step:
        return self.steps[self.index]

    def start_position(self) -> Tuple[float, float]:
        return self.cell_center(self.steps[0].cell)

    def tick(self, pose: Tuple[float, float, float], now: float,
             pose_time: Optional[float] = None) -> Tick:
        out = self._begin_tick(pose)
        if out.status != RUNNING:
            return out
        self._track_period(now)
        if self._pose_is_stale(now, pose_time):
            return out
        g = self.gains
        x, y, yaw = pose
        # Skip steps that need no motion: waits (the dependency rule replaces the planned
        # waiting) and turns already done.
        while self.index + 1 < len(self.steps):
            nxt = self.steps[self.index + 1]
            if nxt.cell != self.current.cell:
                break
            if abs(wrap_angle(HEADING_YAW[nxt.heading % 4] - yaw)) > g.heading_tolerance:
                break
            self.index += 1
        if self.index + 1 >= len(self.steps):
            # Arrived: settle on the centre and the final heading, then done.
            if self._settle_on_centre(out, x, y, yaw):
                return out
            err = wrap_angle(HEADING_YAW[self.current.heading % 4] - yaw)
            if abs(err) > g.heading_tolerance:
                out.angular = self._turn_rate(err)
                return out
            self.status = out.status = SUCCEEDED
            return out
        nxt = self.steps[self.index + 1]
        if nxt.cell == self.current.cell:            # a turn in place, from the cell's centre
            if not self._settle_on_centre(out, x, y, yaw):
                out.angular = self._turn_rate(wrap_angle(HEADING_YAW[nxt.heading % 4] - yaw))
            return out
        # Entering a new cell: only once everyone planned there earlier has left it.
        blockers = self.board.blockers(self.robot, nxt.cell, nxt.step)
        if blockers:
            if self._held(out, now, blockers):
                self.status = out.status = FAILED
                self.reason = out.reason = (
                    "blocked for %.1f s before cell (%d, %d) step %d waiting for %s" % (
                        now - self._blocked_since(), nxt.x, nxt.y, nxt.step,
                        ", ".join(describe_blocker(b, "reach step") for b in blockers)))
                return out
            self._settle_on_centre(out, x, y, yaw)
            return out
        self._released(now)
        tx, ty = self.cell_center(nxt.cell)
        dx, dy = tx - x, ty - y
        dist = math.hypot(dx, dy)
        planned = HEADING_YAW[nxt.heading % 4]
        along = dx * math.cos(planned) + dy * math.sin(planned)
        # Driving straight on through the next cell too (and allowed to): no stop at the centre.
        through = self._straight_on(self.index + 1)
        reach = g.pass_tolerance if through else g.position_tolerance
        if dist < g.position_tolerance or along < reach:
            # Reached, or past the centre along the heading with only a sideways offset left.
            self.index += 1
            out.reached.append(nxt)
            return out
        if abs(wrap_angle(planned - yaw)) > g.drive_heading_limit:
            out.angular = self._turn_rate(wrap_angle(planned - yaw))   # turn to the planned heading
            return out
        k_lin, k_ang, _ = self._effective_gains()
        speed = g.max_linear if through else self._stopping_speed(along, k_lin)
        out.linear = max(g.min_linear, min(g.max_linear, speed))
        bearing = math.atan2(dy, dx) if dist > 0.1 else planned
        out.angular = clamp(k_ang * wrap_angle(bearing - yaw), g.max_angular)
        return out

    def _settle_on_centre(self, out: Tick, x: float, y: float, yaw: float) -> bool:
        """Stopped in the current cell (held before the next, about to turn, or arrived):
        drive forwards or backwards along the heading to its centre first; True when that
        sets this tick's command. A robot that reached its cell driving straight on is up to
        pass_tolerance short of the centre, and one that braked late stands past it; both are
        nearer than planned to the robots in the cells around, and a turn from past the
        centre sends it diagonally towards the next cell's walls. Only the cell's own length
        is driven: the robot never reaches back into the cell it has left."""
        g = self.gains
        cx, cy = self.cell_center(self.current.cell)
        heading = HEADING_YAW[self.current.heading % 4]
        along = (cx - x) * math.cos(heading) + (cy - y) * math.sin(heading)
        if abs(along) <= g.position_tolerance or abs(wrap_angle(heading - yaw)) > g.drive_heading_limit:
            return False
        k_lin, _, _ = self._effective_gains()
        speed = max(g.min_linear, min(g.max_linear, self._stopping_speed(abs(along), k_lin)))
        out.linear = math.copysign(speed, along)
        return True

    def _stopping_speed(self, distance: float, k_lin: float) -> float:
        """The speed to stop at `distance` m ahead: proportional to it, and no more than the
        drive can brake from within it (braking_rate at linear_deceleration), nor than a
        lapsed command allows (lapse_speed)."""
        return min(k_lin * distance, self.braking_rate(distance, self.gains.linear_deceleration),
                   self.lapse_speed(distance))

    def _effective_gains(self) -> Tuple[float, float, float]:
        g = self.gains
        if self._period <= 0.0:
            return g.k_linear, g.k_angular, 0.3
        cap = self.gain_cap()
        floor = min(0.3, 0.8 * g.heading_tolerance / self._period)
        return min(g.k_linear, cap), min(g.k_angular, cap), floor

    def _straight_on(self, i: int) -> bool:
        """Step i is followed by a forward move in the same heading that may start now."""
        if i + 1 >= len(self.steps):
            return False
        a, b = self.steps[i], self.steps[i + 1]
        if b.cell == a.cell or b.heading != a.heading:
            return False
        return not self.board.blockers(self.robot, b.cell, b.step)

    def _turn_rate(self, err: float) -> float:
        g = self.gains
        _, k_ang, floor = self._effective_gains()
        rate = k_ang * err
        # A floor on the rate so the last hundredths of a radian do not crawl.
        if abs(rate) < floor:
            rate = math.copysign(floor, err)
        brake = self.braking_rate(abs(err), g.angular_deceleration)
        return clamp(rate, min(g.max_angular, max(brake, min(floor, abs(rate)))))
