"""Sim time stands still while a stage runs: the simulator's physics is paused around it.

bullet_sim (like Gazebo) serves <simulator>/pause_physics and <simulator>/unpause_physics
(std_srvs/Empty). Wrapping the mission's planning stage in them keeps the planner's wall time out
of the run: the plan starts at the sim time, and from the state, the problem was generated in,
however long the planner takes and whatever the real-time factor. Without a simulator (real
robots, or none answering within `wait` wall seconds) the stage just runs: nothing is
dispatched while it plans, so the world stays in the state the plan assumes.
"""
from __future__ import annotations

from typing import Callable, Optional, TypeVar

import rospy
from std_srvs.srv import Empty

T = TypeVar("T")


class SimulationPause:
    def __init__(self, simulator: str, wait: float = 1.0) -> None:
        """simulator: the namespace of the pause services ('' never pauses)."""
        self.simulator = simulator.rstrip("/")
        self.wait = wait
        self._available: Optional[bool] = None if simulator else False

    def _call(self, name: str) -> bool:
        service = self.simulator + "/" + name
        try:
            if self._available is None:
                rospy.wait_for_service(service, self.wait)
            rospy.ServiceProxy(service, Empty)()
            self._available = True
            return True
        except (rospy.ROSException, rospy.ServiceException) as e:
            if self._available is None:
                rospy.loginfo("no simulator to pause at %s (%s): planning in running time",
                              self.simulator, e)
            elif self._available:
                rospy.logwarn("cannot call %s: %s", service, e)
            self._available = self._available or False
            return False

    def around(self, stage: Callable[[], T]) -> Callable[[], T]:
        """stage, run with the simulator paused (when there is one)."""
        def paused() -> T:
            if self._available is False:
                return stage()
            pausing = self._call("pause_physics")
            try:
                return stage()
            finally:
                if pausing:
                    self._call("unpause_physics")
        return paused
