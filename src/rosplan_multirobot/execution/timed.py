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
from typing import Optional, Sequence, Tuple

from .controller import FAILED, RUNNING, SUCCEEDED, ControllerGains, FollowerBase, Tick
from .sync import PlanBoard, Step
from .timed_sync import mid_segment_step, timed_blockers, without_mutual_waits
from .tracking import TrackingGains, reference_velocity, tracking_command, wrap_angle


class TimedPathFollower(FollowerBase):
    LOOK_AHEAD = 0.05      # s of plan time for the reference's feedforward velocity

    def __init__(self, robot: str, steps: Sequence[Step], board: PlanBoard,
                 gains: ControllerGains = ControllerGains(), block_timeout: float = 30.0,
                 sync_distance: float = 0.42, tracking: TrackingGains = TrackingGains(),
                 lag_limit: float = 0.12, arrive_tolerance: float = 0.08,
                 check_every_tick: bool = True):
        if not steps:
            raise ValueError("robot %s: empty path" % robot)
        missing = [s.step for s in steps if s.pose is None]
        if missing:
            raise ValueError("robot %s: steps %s have no pose (not a timed-pose path)"
                             % (robot, missing[:5]))
        self.robot = robot
        self.steps = list(steps)
        self.board = board
        self.gains = gains
        self.block_timeout = block_timeout
        self.sync_distance = sync_distance
        self.tracking = tracking
        self.lag_limit = lag_limit                # m behind the reference: plan time stops
        self.arrive_tolerance = arrive_tolerance  # m from a pose: reached (and reported)
        # The rule again on every tick from the current plan pose: a robot released onto a
        # segment behind a slower one must stop when that one stops mid-segment (it waits for a
        # third robot), not drive into it. False: checked at segment starts only.
        self.check_every_tick = check_every_tick
        self.index = 0                 # the last pose reached
        self.plan_time = self.steps[0].time
        self.moving = False            # released onto the segment index -> index + 1
        self.blocked_since: Optional[float] = None
        self.total_blocked = 0.0
        self.status = RUNNING
        self.reason = ""
        self._started = False
        self._last_now: Optional[float] = None
        self._period = 0.0

    def reference(self, plan_time: float) -> Tuple[float, float, float]:
        """The planned pose at plan_time on the current segment (or the last pose)."""
        a = self.steps[self.index]
        if self.index + 1 >= len(self.steps) or plan_time <= a.time:
            return a.pose
        b = self.steps[self.index + 1]
        span = b.time - a.time
        f = 1.0 if span <= 0 else min(1.0, (plan_time - a.time) / span)
        return (a.pose[0] + f * (b.pose[0] - a.pose[0]), a.pose[1] + f * (b.pose[1] - a.pose[1]),
                wrap_angle(a.pose[2] + f * wrap_angle(b.pose[2] - a.pose[2])))

    def tick(self, pose: Tuple[float, float, float], now: float) -> Tick:
        out = self._begin_tick()
        if out.status != RUNNING:
            return out
        dt = self._track_period(now)
        g = self.gains
        while True:
            cur = self.steps[self.index]
            if self.index + 1 >= len(self.steps):
                # Arrived: settle on the final pose, then done.
                dist = math.hypot(cur.pose[0] - pose[0], cur.pose[1] - pose[1])
                if (dist < self.arrive_tolerance
                        and abs(wrap_angle(cur.pose[2] - pose[2])) < g.heading_tolerance):
                    self.status = out.status = SUCCEEDED
                    return out
                return self._settle(out, pose, cur.pose)
            nxt = self.steps[self.index + 1]
            if not self.moving:
                translates = math.hypot(nxt.pose[0] - cur.pose[0], nxt.pose[1] - cur.pose[1]) > 1e-6
                blockers = (timed_blockers(self.board, self.robot, cur, nxt, self.sync_distance)
                            if translates else [])
                if blockers:
                    if self.blocked_since is None:
                        self.blocked_since = now
                    out.blocked_by = blockers
                    if now - self.blocked_since > self.block_timeout:
                        return self._fail_blocked(out, now, cur, blockers, "at")
                    return self._settle(out, pose, cur.pose)   # hold here
                if self.blocked_since is not None:
                    self.total_blocked += now - self.blocked_since
                    self.blocked_since = None
                self.moving = True
                self.plan_time = max(self.plan_time, cur.time)
            elif self.check_every_tick:
                blockers = self._blockers_ahead(cur, nxt)
                if blockers:
                    # hold plan time, stop where we are (the drive decelerates within its limits)
                    if self.blocked_since is None:
                        self.blocked_since = now
                    out.blocked_by = blockers
                    if now - self.blocked_since > self.block_timeout:
                        return self._fail_blocked(out, now, cur, blockers, "between poses")
                    out.linear = out.angular = 0.0
                    return out
                if self.blocked_since is not None:
                    self.total_blocked += now - self.blocked_since
                    self.blocked_since = None
            ref = self.reference(self.plan_time)
            lag = math.hypot(ref[0] - pose[0], ref[1] - pose[1])
            # plan time runs at full rate up to half the lag limit, stops at the limit
            rate = max(0.0, min(1.0, 2.0 * (1.0 - lag / self.lag_limit)))
            self.plan_time = min(nxt.time, self.plan_time + rate * dt)
            if self.plan_time >= nxt.time:
                dist = math.hypot(nxt.pose[0] - pose[0], nxt.pose[1] - pose[1])
                if dist < self.arrive_tolerance:
                    self.index += 1
                    self.moving = False
                    out.reached.append(nxt)
                    continue          # the next segment may start in this same tick
                return self._settle(out, pose, nxt.pose)
            ref = self.reference(self.plan_time)
            ahead = self.reference(self.plan_time + self.LOOK_AHEAD)
            v_ref, w_ref = reference_velocity(ref, ahead, self.LOOK_AHEAD)
            return self._command(out, pose, ref, rate * v_ref, rate * w_ref)

    def _blockers_ahead(self, cur: Step, nxt: Step):
        """timed_sync's rule from the current plan pose to the segment end, without robots
        that are themselves held by this one (no waits-for cycle)."""
        if math.hypot(nxt.pose[0] - cur.pose[0], nxt.pose[1] - cur.pose[1]) <= 1e-6:
            return []                 # turning on the spot: occupies nothing new
        here = mid_segment_step(cur, nxt, self.plan_time, self.reference(self.plan_time))
        blockers = timed_blockers(self.board, self.robot, here, nxt, self.sync_distance)
        return without_mutual_waits(self.board, self.robot, self.steps, cur.step, blockers,
                                    self.sync_distance)

    def _fail_blocked(self, out: Tick, now: float, cur: Step, blockers, where: str) -> Tick:
        self.status = out.status = FAILED
        self.reason = out.reason = (
            "blocked for %.1f s %s pose %d (step %d) waiting for %s" % (
                now - self.blocked_since, where, self.index, cur.step,
                ", ".join("%s to pass step %.1f" % b for b in blockers)))
        return out

    def _settle(self, out: Tick, pose, target) -> Tick:
        """Come to rest on a pose that does not move. The tracking law cannot: a purely
        sideways error gives no speed, and its turn term balances the heading term (a stall seen
        a few centimetres beside a pose). Drive to the point first, then turn on the spot."""
        dx, dy = target[0] - pose[0], target[1] - pose[1]
        dist = math.hypot(dx, dy)
        if dist < self.arrive_tolerance:
            return self._command(out, pose, (pose[0], pose[1], target[2]), 0.0, 0.0)
        err = wrap_angle(math.atan2(dy, dx) - pose[2])
        g, k = self.gains, self.tracking
        cap = self.LOOP_MARGIN / self._period if self._period > 0.0 else math.inf
        # forwards or backwards, whichever faces the point (cos < 0: reverse)
        out.linear = max(-g.max_linear, min(g.max_linear,
                                            min(k.gain_x, cap) * dist * math.cos(err)))
        err_axis = math.atan(math.tan(err)) if abs(math.cos(err)) > 1e-9 else err
        out.angular = max(-g.max_angular, min(g.max_angular, min(k.gain_yaw, cap) * err_axis))
        if abs(err_axis) > 0.3:
            out.linear = 0.0              # turn first: a wide arc could hit a wall
        return out

    def _command(self, out: Tick, pose, ref, v_ref: float, w_ref: float) -> Tick:
        g, k = self.gains, self.tracking
        if self._period > 0.0:
            # The loop is a delay (PathFollower.LOOP_MARGIN): cap every feedback gain.
            cap = self.LOOP_MARGIN / self._period
            k = TrackingGains(min(k.gain_x, cap),
                              min(k.gain_y, cap / max(v_ref, k.min_lateral_speed)),
                              min(k.gain_yaw, cap), k.min_lateral_speed)
        v, w = tracking_command(pose, ref, v_ref, w_ref, k)
        out.linear = max(-g.max_linear, min(g.max_linear, v))
        out.angular = max(-g.max_angular, min(g.max_angular, w))
        return out

