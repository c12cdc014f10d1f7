"""Sim time stands still while a stage runs: the simulator's physics is paused around it.

bullet_sim (like Gazebo) serves <simulator>/pause_physics and <simulator>/unpause_physics
(std_srvs/Empty). Wrapping the mission's planning stage in them keeps the planner's wall time out
of the run: the plan starts at the sim time, and from the state, the problem was generated in,
however long the planner takes and whatever the real-time factor. Without a simulator (real
robots, or none answering within `wait` wall seconds) the stage just runs: nothing is
dispatched while it plans, so the world stays in the state the plan assumes.

The simulator holds a pause as a lease (sim/pause_lease.py, bullet_sim's ~pause_lease): while the
stage runs, pause_physics is called again every `renew` wall seconds from a daemon thread, so a
holder that dies (kill -9 while it plans) stops renewing and the simulator resumes by itself.
"""
from __future__ import annotations

import threading
from typing import Callable, Optional, TypeVar

import rospy
from std_srvs.srv import Empty

T = TypeVar("T")


class SimulationPause:
    def __init__(self, simulator: str, wait: float = 1.0, renew: float = 1.0) -> None:
        """simulator: the namespace of the pause services ('' never pauses); renew: wall s
        between two renewals of the lease (well below the simulator's ~pause_lease)."""
        self.simulator = simulator.rstrip("/")
        self.wait = wait
        self.renew = renew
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
            done = threading.Event()
            renewer = threading.Thread(target=self._keep_paused, args=(done,), daemon=True,
                                       name="sim-pause-lease")
            if pausing:
                renewer.start()
            try:
                return stage()
            finally:
                done.set()
                if pausing:
                    # a renewal still on its way after the unpause would pause again
                    renewer.join(self.renew + 2.0)
                    self._call("unpause_physics")
        return paused

    def _keep_paused(self, done: threading.Event) -> None:
        """Renew the pause's lease until the stage is done (a failed renewal is logged by
        _call; the next one tries again)."""
        proxy = rospy.ServiceProxy(self.simulator + "/pause_physics", Empty)
        while not done.wait(self.renew) and not rospy.is_shutdown():
            try:
                proxy()
            except (rospy.ROSException, rospy.ServiceException) as e:
                rospy.logwarn_throttle(10.0, "cannot renew the pause of %s: %s"
                                       % (self.simulator, e))
