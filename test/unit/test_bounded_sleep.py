"""ros/adapters/clock.bounded_sleep: a sleep in ROS time that a stopped ROS clock (a dead simulator's
/clock) cannot hold for ever; on injected clocks."""
import pytest
import rospy

from rosplan_multirobot.ros.adapters.clock import bounded_sleep


class Clocks:
    """A wall clock that each wait advances, and a ROS clock running at `rate` x wall (0: stopped)."""

    def __init__(self, rate=1.0, jump_back_at=None):
        self.wall, self.ros, self.rate, self.jump_back_at = 0.0, 100.0, rate, jump_back_at
        self.waits = []

    def wait(self, seconds):
        self.waits.append(seconds)
        self.wall += seconds
        self.ros += seconds * self.rate
        if self.jump_back_at is not None and self.wall >= self.jump_back_at:
            self.ros, self.jump_back_at = 0.0, None

    def sleep(self, duration, wall_limit, shutdown=lambda: False):
        return bounded_sleep(duration, wall_limit, ros_now=lambda: self.ros, wall_now=lambda: self.wall,
                             wait=self.wait, shutdown=shutdown)


def test_a_running_clock_ends_the_sleep_after_the_ros_duration():
    c = Clocks(rate=1.0)
    assert c.sleep(0.05, 0.5) is True
    assert c.wall == pytest.approx(0.05, abs=0.011)


def test_a_fast_simulator_ends_it_sooner_in_wall_time():
    c = Clocks(rate=10.0)
    assert c.sleep(0.5, 5.0) is True
    assert c.wall == pytest.approx(0.05, abs=0.011)      # one poll of 0.01 s at most past it


def test_a_stopped_clock_ends_the_sleep_at_the_wall_limit():
    """Before: rospy.Rate.sleep waited for ever for a dead simulator's /clock, and the
    dispatcher's liveness checks never ran."""
    c = Clocks(rate=0.0)
    assert c.sleep(0.05, 0.5) is False
    assert c.wall == pytest.approx(0.5)
    assert max(c.waits) <= 0.01 + 1e-9


def test_a_clock_that_jumps_back_ends_the_sleep():
    c = Clocks(rate=1.0, jump_back_at=0.02)
    assert c.sleep(1.0, 5.0) is True
    assert c.wall == pytest.approx(0.02, abs=0.011)


def test_shutdown_interrupts_as_rospy_sleep_does():
    c = Clocks(rate=0.0)
    calls = []

    def shutdown():
        calls.append(1)
        return len(calls) > 3
    with pytest.raises(rospy.ROSInterruptException):
        c.sleep(1.0, 10.0, shutdown=shutdown)
    assert c.wall < 0.05
