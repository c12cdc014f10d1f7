"""Sleeps in ROS time that a stopped clock cannot hold for ever.

With /use_sim_time the ROS clock is the simulator's /clock: when the simulator dies the clock
stops, and rospy.sleep and Rate.sleep wait for it for ever. A loop that has to notice the death
(the dispatcher's liveness checks) or has to end (the mission runner) sleeps with a bound in wall
seconds as well: whichever of the two passes first ends the sleep.
"""
import time
from typing import Callable

import rospy

# How often a bounded sleep looks at the ROS clock (wall seconds)
POLL = 0.01


def bounded_sleep(duration: float, wall_limit: float,
                  ros_now: Callable[[], float] = rospy.get_time,
                  wall_now: Callable[[], float] = time.monotonic,
                  wait: Callable[[float], None] = time.sleep,
                  shutdown: Callable[[], bool] = rospy.is_shutdown) -> bool:
    """Sleep until `duration` ROS seconds or `wall_limit` wall seconds have passed; True when
    the ROS time went by (or jumped back: a restarted simulator), False when the wall limit ended
    the sleep (the ROS clock is slow or stopped). rospy.ROSInterruptException at shutdown."""
    start_ros, start_wall = ros_now(), wall_now()
    while True:
        if shutdown():
            raise rospy.ROSInterruptException("ROS shutdown request")
        now_ros = ros_now()
        if now_ros - start_ros >= duration or now_ros < start_ros:
            return True
        left = wall_limit - (wall_now() - start_wall)
        if left <= 0:
            return False
        wait(min(POLL, left))


class RosClock:
    """The pure cores' clock (now() in seconds) on the ROS clock: sim time under /use_sim_time."""

    def now(self) -> float:
        return float(rospy.get_time())


class RosLog:
    """The pure cores' logger interface (info, warning, error) on rospy's log functions."""

    def info(self, text: str, /, *args: object) -> None:
        rospy.loginfo(text, *args)

    def warning(self, text: str, /, *args: object) -> None:
        rospy.logwarn(text, *args)

    def error(self, text: str, /, *args: object) -> None:
        rospy.logerr(text, *args)
