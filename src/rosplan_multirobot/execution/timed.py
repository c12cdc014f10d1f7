"""Follower of a timed-pose path (the roadmap backend's answer): the robot tracks the pose the
plan gives for its own plan time with the tracking law of tracking.py, and holds at a pose while
timed_sync's rule says others must go first.

Plan time advances with the clock while the robot keeps up; when it lags (slower than planned,
or blocked by the physics) plan time slows down and stops, so the reference never runs away and
the robot's progress reports mean "is here". Each pose is reported once the robot is there.
Same tick(pose, now) interface as controller.PathFollower: pure and clock-injected.
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

from ..angles import wrap_angle
from ..geometry import clamp
from .controller import (
    FAILED,
    RUNNING,
    SUCCEEDED,
    ControllerGains,
    FollowerBase,
    Tick,
    describe_blocker,
)
from .sync import PlanBoard, Pose, Step, pose_of
from .timed_sync import mid_segment_step, timed_blockers, without_mutual_waits
from .tracking import TrackingGains, reference_velocity, tracking_command


def drives(a: Step, b: Step) -> bool:
    """Whether the segment from pose a to pose b moves the robot (not a turn or a wait)."""
    (ax, ay, _), (bx, by, _) = pose_of(a), pose_of(b)
    return math.hypot(bx - ax, by - ay) > 1e-6


class TimedPathFollower(FollowerBase):
    LOOK_AHEAD = 0.05      # s of plan time for the reference's feedforward velocity
    TURN_FIRST = 0.5       # rad of heading error beyond which the robot turns on the spot
    REVERSE_WITHIN = 0.1   # m: a pose behind the robot closer than this is reached backwards
    STRAIGHT_RUN = 0.3     # rad: drives into and out of a pose this close in direction run on

    def __init__(self, robot: str, steps: Sequence[Step], board: PlanBoard,
                 gains: ControllerGains = ControllerGains(), block_timeout: float = 30.0,
                 sync_distance: float = 0.44, tracking: TrackingGains = TrackingGains(),
                 lag_limit: float = 0.12, arrive_tolerance: float = 0.08,
                 turn_tolerance: float = 0.02,
                 check_every_tick: bool = True, deceleration: float = 0.7,
                 angular_deceleration: float = 2.8, parked_timeout: Optional[float] = None,
                 start_tolerance: float = 0.5, goal_tolerance: float = 0.03):
        super().__init__(robot, steps, board, gains, block_timeout, parked_timeout)
        missing = [s.step for s in steps if s.pose is None]
        if missing:
            raise ValueError("robot %s: steps %s have no pose (not a timed-pose path)"
                             % (robot, missing[:5]))
        self.sync_distance = sync_distance
        self.tracking = tracking
        self.lag_limit = lag_limit                # m behind the reference: plan time stops
        self.arrive_tolerance = arrive_tolerance  # m from a pose: reached (and reported)
        # m from a pose where the plan turns on the spot: the turn is made there, so the drive
        # after it starts on its line (reached 8 cm short, a robot drove 7 cm beside it and
        # grazed the rack corners of one-cell aisles, which the plan clears by 3 cm)
        self.turn_tolerance = turn_tolerance
        # The rule again on every tick from the current plan pose: a robot released onto a
        # segment behind a slower one must stop when that one stops mid-segment (it waits for a
        # third robot), not drive into it. False: checked at segment starts only.
        self.check_every_tick = check_every_tick
        # m/s^2 the follower counts on to stop (below the drive's limit: the loop's delay and
        # the estimate of the speed take the rest)
        self.deceleration = deceleration
        self.angular_deceleration = angular_deceleration   # rad/s^2, the same for turns
        self.start_tolerance = start_tolerance
        # m from the last pose: done. Tighter than arrive_tolerance: robots parked on
        # neighbouring cells (a waypoint's slots) are planned 0.5 m apart, 0.14 m more than two
        # discs; each 7.5 cm short or past its pose towards the other (within 0.08 m), two
        # touched
        self.goal_tolerance = goal_tolerance
        self.plan_time = self.steps[0].time
        self.moving = False            # released onto the segment index -> index + 1
        self._last_pose: Optional[Tuple[float, float]] = None
        self._speed = 0.0              # m/s, estimated from the poses between ticks
        self._stamped: Optional[Tuple[float, Pose]] = None   # the latest new pose and its stamp
        self._velocity = (0.0, 0.0, 0.0)   # m/s, m/s, rad/s between the two latest new poses

    def reference(self, plan_time: float) -> Tuple[float, float, float]:
        """The planned pose at plan_time on the current segment (or the last pose)."""
        a = self.steps[self.index]
        if self.index + 1 >= len(self.steps) or plan_time <= a.time:
            return pose_of(a)
        b = self.steps[self.index + 1]
        span = b.time - a.time
        f = 1.0 if span <= 0 else min(1.0, (plan_time - a.time) / span)
        pa, pb = pose_of(a), pose_of(b)
        return (pa[0] + f * (pb[0] - pa[0]), pa[1] + f * (pb[1] - pa[1]),
                wrap_angle(pa[2] + f * wrap_angle(pb[2] - pa[2])))

    def start_position(self) -> Tuple[float, float]:
        first = pose_of(self.steps[0])
        return first[0], first[1]

    def tick(self, pose: Tuple[float, float, float], now: float,
             pose_time: Optional[float] = None) -> Tick:
        out = self._begin_tick(pose)
        if out.status != RUNNING:
            return out
        dt = self._track_period(now)
        if self._pose_is_stale(now, pose_time):
            return out
        if self._last_pose is not None and dt > 0.0:
            moved = math.hypot(pose[0] - self._last_pose[0], pose[1] - self._last_pose[1])
            self._speed = 0.5 * self._speed + 0.5 * moved / dt
        self._last_pose = (pose[0], pose[1])
        pose = self._predicted(pose, now if pose_time is None else pose_time)
        g = self.gains
        while True:
            cur = self.steps[self.index]
            if self.index + 1 >= len(self.steps):
                # Arrived: settle on the final pose, then done.
                dist = math.hypot(pose_of(cur)[0] - pose[0], pose_of(cur)[1] - pose[1])
                goal = min(self.goal_tolerance, self.arrive_tolerance)
                if (dist < goal
                        and abs(wrap_angle(pose_of(cur)[2] - pose[2])) < g.heading_tolerance):
                    self.status = out.status = SUCCEEDED
                    return out
                return self._settle(out, pose, pose_of(cur), goal)
            nxt = self.steps[self.index + 1]
            held = self._hold_or_go(out, pose, now, cur, nxt)
            if held is not None:
                return held
            lag = self._lag(pose, cur, nxt)
            # plan time runs at full rate up to half the lag limit, stops at the limit
            rate = max(0.0, min(1.0, 2.0 * (1.0 - lag / self.lag_limit)))
            self.plan_time = min(nxt.time, self.plan_time + rate * dt)
            if self.plan_time >= nxt.time:
                dist = math.hypot(pose_of(nxt)[0] - pose[0], pose_of(nxt)[1] - pose[1])
                turned = (drives(cur, nxt)
                          or abs(wrap_angle(pose_of(nxt)[2] - pose[2])) < g.heading_tolerance)
                tolerance = self._tolerance_at(self.index + 1)
                # a turn on the spot ends facing the next drive: starting it askew drifts sideways
                if (dist < tolerance or self._passed(pose, self.index + 1)) and turned:
                    self.index += 1
                    self.moving = False
                    out.reached.append(nxt)
                    continue          # the next segment may start in this same tick
                return self._settle(out, pose, pose_of(nxt), tolerance)
            ref = self.reference(self.plan_time)
            if not drives(cur, nxt):
                # a turn on the spot: straight to the planned heading, braking in time (the
                # turn rate lags the command; turning on, the robot would start its next drive
                # askew and drift sideways)
                out.linear = 0.0
                out.angular = self._turn_rate(wrap_angle(pose_of(nxt)[2] - pose[2]))
                return out
            if rate == 0.0:
                # Plan time stands still: the reference is a fixed point, and the tracking law
                # stalls on one beside the robot (its turn term balances the lateral term).
                return self._settle(out, pose, ref)
            ahead = self.reference(self.plan_time + self.LOOK_AHEAD)
            v_ref, w_ref = reference_velocity(ref, ahead, self.LOOK_AHEAD)
            self._command(out, pose, ref, rate * v_ref, rate * w_ref)
            return self._brake_for_next(out, pose, nxt)

    def _predicted(self, pose: Pose, stamp: float) -> Pose:
        """Where the robot is now: its pose (measured at `stamp`) carried on for the pose's age
        at the velocity between the two latest poses. On the loaded machine odometry is 0.1 to
        0.25 s old; at 0.45 m/s the robot is up to 11 cm further than it says, and one began a
        turn 12 cm past the corner where the plan turns, 6 mm from a robot waiting there."""
        last = self._stamped
        if last is None or stamp > last[0] + 1e-6:
            if last is not None:
                span = stamp - last[0]
                (x0, y0, yaw0) = last[1]
                self._velocity = ((pose[0] - x0) / span, (pose[1] - y0) / span,
                                  wrap_angle(pose[2] - yaw0) / span)
            self._stamped = (stamp, pose)
        age = self._pose_age
        if age <= 0.0:
            return pose
        vx, vy, w = self._velocity
        return (pose[0] + vx * age, pose[1] + vy * age, wrap_angle(pose[2] + w * age))

    def _passed(self, pose: Pose, i: int) -> bool:
        """Pose i is behind the robot on a straight run: the drives into and out of it point the
        same way and the robot is past it along them, within arrive_tolerance sideways. Settling
        on it would turn the robot round and drive it back: a robot that came to rest 0.2 m past
        its pose (odometry held it) drove back into the robot following it."""
        steps = self.steps
        if not 0 < i < len(steps) - 1 or not (drives(steps[i - 1], steps[i])
                                              and drives(steps[i], steps[i + 1])):
            return False
        (ax, ay, _), (bx, by, _), (cx, cy, _) = (pose_of(steps[i - 1]), pose_of(steps[i]),
                                                 pose_of(steps[i + 1]))
        ux, uy = bx - ax, by - ay
        wx, wy = cx - bx, cy - by
        nu, nw = math.hypot(ux, uy), math.hypot(wx, wy)
        if (ux * wx + uy * wy) < math.cos(self.STRAIGHT_RUN) * nu * nw:
            return False
        dx, dy = pose[0] - bx, pose[1] - by
        return (dx * ux + dy * uy) / nu > 0.0 and abs(dx * uy - dy * ux) / nu < self.arrive_tolerance

    def _lag(self, pose: Pose, cur: Step, nxt: Step) -> float:
        """How far the robot is behind its reference. Ahead of it (it coasted on after a stop)
        counts only sideways: plan time then runs on until the reference has caught up, rather
        than stopping and pulling the robot back."""
        ref = self.reference(self.plan_time)
        dx, dy = ref[0] - pose[0], ref[1] - pose[1]
        (cx, cy, _), (nx, ny, _) = pose_of(cur), pose_of(nxt)
        ux, uy = nx - cx, ny - cy
        length = math.hypot(ux, uy)
        if length > 1e-6:
            along = (dx * ux + dy * uy) / length
            if along < 0.0:
                return abs(dx * uy - dy * ux) / length
        return math.hypot(dx, dy)

    def _brake_for_next(self, out: Tick, pose: Pose, nxt: Step) -> Tick:
        """Cap the speed so that the robot can stop on the next pose where it has to stop:
        where the plan stops (a turn on the spot, a wait, the goal) or where the rule will hold
        it. The plan stops instantly and the rule is checked at the pose; arriving at full
        speed, the robot would stop one braking distance (~0.2 m) past it, into the robot it
        waits for or beside its path. Poses within that distance are looked at, one by one."""
        speed = max(self._speed, abs(out.linear))
        reach = (speed * speed / (2.0 * self.deceleration) + speed * self._period
                 + self.arrive_tolerance)
        to_go = math.hypot(pose_of(nxt)[0] - pose[0], pose_of(nxt)[1] - pose[1])
        j = self.index + 1
        while to_go <= reach:
            if j + 1 >= len(self.steps):
                break                                  # the goal
            a, b = self.steps[j], self.steps[j + 1]
            if not drives(a, b):
                break                                  # the plan stops here
            held = timed_blockers(self.board, self.robot, a, b, self.sync_distance)
            if held:
                out.blocked_by = held
                break
            (ax, ay, _), (bx, by, _) = pose_of(a), pose_of(b)
            to_go += math.hypot(bx - ax, by - ay)
            j += 1
        else:
            return out                                 # nowhere to stop within reach
        room = max(0.0, to_go - speed * self._period)
        cap = math.sqrt(2.0 * self.deceleration * room)
        out.linear = clamp(out.linear, cap)
        return out

    def _hold_or_go(self, out: Tick, pose: Pose, now: float, cur: Step, nxt: Step) -> Optional[Tick]:
        """The sync rule before and along the segment cur -> nxt: the tick's answer when it holds
        the robot (or fails it), None when the robot goes on (the segment started if it stood)."""
        if not self.moving:
            blockers = (timed_blockers(self.board, self.robot, cur, nxt, self.sync_distance)
                        if drives(cur, nxt) else [])
            if blockers:
                if self._held(out, now, blockers):
                    return self._fail_blocked(out, now, cur, blockers, "at")
                return self._settle(out, pose, pose_of(cur))   # hold here
            self._released(now)
            self.moving = True
            self.plan_time = max(self.plan_time, cur.time)
        elif self.check_every_tick:
            blockers = self._blockers_ahead(cur, nxt)
            if blockers:
                # hold plan time, stop where we are (the drive decelerates within its limits)
                if self._held(out, now, blockers):
                    return self._fail_blocked(out, now, cur, blockers, "between poses")
                out.linear = out.angular = 0.0
                return out
            self._released(now)
        return None

    def _blockers_ahead(self, cur: Step, nxt: Step) -> List[Tuple[str, float]]:
        """timed_sync's rule from the current plan pose to the segment end, without robots
        that are themselves held by this one (no waits-for cycle)."""
        if not drives(cur, nxt):
            return []                 # turning on the spot: occupies nothing new
        here = mid_segment_step(cur, nxt, self.plan_time, self.reference(self.plan_time))
        blockers = timed_blockers(self.board, self.robot, here, nxt, self.sync_distance)
        return without_mutual_waits(self.board, self.robot, self.steps, cur.step, blockers,
                                    self.sync_distance)

    def _fail_blocked(self, out: Tick, now: float, cur: Step, blockers: Sequence[Tuple[str, float]],
                      where: str) -> Tick:
        self.status = out.status = FAILED
        self.reason = out.reason = (
            "blocked for %.1f s %s pose %d (step %d) waiting for %s" % (
                now - self._blocked_since(), where, self.index, cur.step,
                ", ".join(describe_blocker(b, "pass step") for b in blockers)))
        return out

    def _tolerance_at(self, i: int) -> float:
        """How near the robot must come to pose i to have reached it: turn_tolerance where
        the plan turns on the spot next (drives into pose i, then only turns), else
        arrive_tolerance."""
        steps = self.steps
        if 0 < i < len(steps) - 1 and drives(steps[i - 1], steps[i]) \
                and not drives(steps[i], steps[i + 1]) \
                and abs(wrap_angle(pose_of(steps[i + 1])[2] - pose_of(steps[i])[2])) \
                >= self.gains.heading_tolerance:
            return min(self.turn_tolerance, self.arrive_tolerance)
        return self.arrive_tolerance

    def _settle(self, out: Tick, pose: Pose, target: Pose, tolerance: Optional[float] = None) -> Tick:
        """Come to rest on a pose that does not move (within `tolerance`, default
        arrive_tolerance). The tracking law cannot: a purely sideways error gives no speed,
        and its turn term balances the heading term (a stall seen a few centimetres beside a
        pose). Drive to the point first, then turn on the spot."""
        dx, dy = target[0] - pose[0], target[1] - pose[1]
        dist = math.hypot(dx, dy)
        if dist < (self.arrive_tolerance if tolerance is None else tolerance):
            return self._command(out, pose, (pose[0], pose[1], target[2]), 0.0, 0.0)
        bearing = wrap_angle(math.atan2(dy, dx) - pose[2])
        err = bearing
        g, k = self.gains, self.tracking
        cap = self.gain_cap()
        # a point just behind (an overshoot) backwards; anything else facing it: driving on
        # backwards, the tracking law would keep the robot reversed along its path. The speed
        # keeps the bearing's sign (backwards to a point behind): with the turn's angle it
        # would always be forwards, away from the point (a robot turned its back to a pose
        # 8 cm behind it, then drove 7 cm away from it, into a robot standing there)
        if dist < self.REVERSE_WITHIN and abs(math.cos(err)) > 1e-9:
            err = math.atan(math.tan(err))
        out.linear = clamp(min(k.gain_x, cap) * dist * math.cos(bearing), g.max_linear)
        out.angular = self._turn_rate(err)
        if abs(err) > 0.3:
            out.linear = 0.0              # turn first: a wide arc could hit a wall
        return out

    def _turn_rate(self, err: float) -> float:
        """Turn rate towards a heading `err` rad away: proportional, capped by the loop delay,
        and low enough near the end to stop there within the angular deceleration."""
        g = self.gains
        k = self.tracking.gain_yaw
        k = min(k, self.gain_cap())
        brake = math.sqrt(2.0 * self.angular_deceleration * abs(err))
        return clamp(clamp(k * err, brake), g.max_angular)

    def _command(self, out: Tick, pose: Pose, ref: Pose, v_ref: float, w_ref: float) -> Tick:
        g, k = self.gains, self.tracking
        err = wrap_angle(ref[2] - pose[2])
        if abs(err) > self.TURN_FIRST:
            # far off the path's heading (after a hold or a push): the tracking law would
            # drive an arc beside the path, or backwards along it
            out.linear, out.angular = 0.0, self._turn_rate(err)
            return out
        if self._period > 0.0:
            # The loop is a delay (FollowerBase.gain_cap): cap every feedback gain.
            cap = self.gain_cap()
            k = TrackingGains(min(k.gain_x, cap),
                              min(k.gain_y, cap / max(v_ref, k.min_lateral_speed)),
                              min(k.gain_yaw, cap), k.min_lateral_speed)
        v, w = tracking_command(pose, ref, v_ref, w_ref, k)
        out.linear = clamp(v, g.max_linear)
        out.angular = clamp(w, g.max_angular)
        return out

