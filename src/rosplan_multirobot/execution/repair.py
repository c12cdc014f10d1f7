"""Local repair: what a goto does when a path is refused or a drive fails, before the action
reports failure (and the mission replans).

The robot first stands where it stopped (nav_multirobot's park: one step, never unreserved),
then asks again from there: at once after a failed drive (blocked too long, stopped, over its
path time), after a growing pause when nav refused the path because others were in the way
(they move on, standing robots get yield moves). It gives up when the request itself is wrong
(bad request, goal unreachable on the map), when the action was cancelled, after
`max_attempts` drives, or when what is left of the action's time budget would not cover another
try. A robot nav queued at a busy waypoint (nav/queues.py) drives to its waiting place and asks
again every few seconds while the budget lasts, without using up attempts. The ROS interface
(ros/nodes/goto_waypoint.py) and the simulator-core executor (execution/fleet.py) both ask this
policy.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Optional, Tuple

from ..nav.navigator import Outcome


class DriveFailure(Enum):
    NO_PATH = "no path"                  # nav refused the request (see the Outcome)
    BLOCKED = "blocked"                  # held by the plan order longer than the block timeout
    PARKED_IN_THE_WAY = "parked in the way"   # held by a robot that stands where it goes
    PATH_TIMEOUT = "path timeout"        # the drive took longer than its path allows
    STOPPED = "stopped"                  # the robot stopped on its way (an injected failure)
    OFF_START = "not at the path's start"   # the path begins away from where the robot stands
    CANCELLED = "cancelled"
    NAV_UNAVAILABLE = "nav unavailable"  # the path service did not answer
    NO_ODOMETRY = "no odometry"


@dataclass(frozen=True)
class RepairDecision:
    retry: bool
    delay: float = 0.0        # s to wait before the next request
    reason: str = ""


@dataclass(frozen=True)
class RepairPolicy:
    max_attempts: int = 12                    # drives of one action, the first included
    refused_delays: Tuple[float, ...] = (1.0, 2.0, 4.0, 8.0, 8.0)   # s after a refused path
    drive_delay: float = 0.2                  # s after a failed drive (it came to rest already)
    margin: float = 10.0                      # s of the budget kept for the recovery
    queued_delay: float = 2.0                 # s between two requests of a queued robot
    max_queue_wait: float = 120.0             # s a robot waits in a waypoint's queue at most

    def decide(self, failure: DriveFailure, outcome: Optional[Outcome], attempt: int,
               now: float, deadline: Optional[float], queued_for: float = 0.0
               ) -> RepairDecision:
        """After attempt number `attempt` (1 = the first drive) failed with `failure` (and
        nav's `outcome` for NO_PATH), at time `now`; `deadline`: when the action's time budget
        ends (None: no budget). A QUEUED answer is a turn to wait for, not a failed attempt:
        the robot asks again every `queued_delay` s while the budget lasts, `queued_for` s
        (since it joined the queue) at most `max_queue_wait`; callers do not count it as an
        attempt."""
        if failure is DriveFailure.NO_PATH and outcome is Outcome.QUEUED:
            if queued_for > self.max_queue_wait:
                return RepairDecision(False, reason="gave up after %.0f s in the waypoint's "
                                      "queue" % queued_for)
            if deadline is not None and now + self.queued_delay + self.margin > deadline:
                return RepairDecision(False, reason="gave up in the waypoint's queue: %.1f s "
                                      "of the action's time budget left"
                                      % max(0.0, deadline - now))
            return RepairDecision(True, self.queued_delay, "queued, asks again")
        if failure in (DriveFailure.CANCELLED, DriveFailure.NO_ODOMETRY):
            return RepairDecision(False, reason="not repaired: %s" % failure.value)
        if failure is DriveFailure.NO_PATH and outcome in (Outcome.BAD_REQUEST,
                                                           Outcome.DISCONNECTED):
            return RepairDecision(False, reason="not repaired: the request cannot succeed (%s)"
                                  % outcome.value)
        if attempt >= self.max_attempts:
            return RepairDecision(False, reason="gave up after %d attempts" % attempt)
        if failure in (DriveFailure.NO_PATH, DriveFailure.NAV_UNAVAILABLE):
            delays = self.refused_delays or (1.0,)
            delay = delays[min(attempt - 1, len(delays) - 1)]
        else:
            delay = self.drive_delay
        if deadline is not None and now + delay + self.margin > deadline:
            return RepairDecision(False, reason="gave up: %.1f s of the action's time budget "
                                  "left" % max(0.0, deadline - now))
        return RepairDecision(True, delay, "attempt %d after %s" % (attempt + 1, failure.value))


def path_timeout(planned_duration: float, factor: float, margin: float) -> float:
    """The time a drive may take: its planned duration times `factor`, plus `margin` s
    (0 or less for either: no limit)."""
    if factor <= 0:
        return 0.0
    return planned_duration * factor + max(0.0, margin)


def fail_drive_for(spec: str, robot: str) -> int:
    """The drive on which `robot` stops half-way, from a "robot3:1 robot9:2" list of injected
    failures (0: none; malformed entries are ignored)."""
    for part in (spec or "").split():
        name, _, count = part.partition(":")
        if name == robot and count.isdigit():
            return int(count)
    return 0
