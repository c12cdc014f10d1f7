"""Kinematics of the simulated differential-drive robots: a commanded twist moves the body as
expected, and the speed and acceleration limits are applied."""
import math

import pytest

from rosplan_multirobot.sim import DriveLimits, RobotSpec, SimConfig, Simulator
from rosplan_multirobot.world import open_world

LIMITS = DriveLimits(max_linear_speed=0.5, max_angular_speed=2.0, max_linear_accel=1.0,
                     max_angular_accel=4.0)


@pytest.fixture
def sim():
    s = Simulator(open_world(20, 20), [RobotSpec("robot1", 5.0, 5.0, 0.0)],
                  SimConfig(limits=LIMITS))
    yield s
    s.close()


def run(sim, seconds):
    sim.step(int(round(seconds / sim.config.physics_step)))


def test_straight_drive_covers_speed_times_time_minus_ramp(sim):
    sim.set_command("robot1", 0.3, 0.0)
    run(sim, 3.0)
    x, y, yaw = sim.pose("robot1")
    # ramp to 0.3 m/s at 1 m/s^2 loses 0.3^2 / 2 = 0.045 m
    assert x - 5.0 == pytest.approx(0.3 * 3.0 - 0.045, abs=0.005)
    assert y == pytest.approx(5.0, abs=1e-6) and yaw == pytest.approx(0.0, abs=1e-6)


def test_turn_in_place(sim):
    sim.set_command("robot1", 0.0, 1.0)
    run(sim, 1.5)
    x, y, yaw = sim.pose("robot1")
    assert yaw == pytest.approx(1.5 - 1.0 / (2 * 4.0), abs=0.01)
    assert math.hypot(x - 5.0, y - 5.0) < 1e-3


def test_arc_follows_a_circle_of_radius_v_over_w(sim):
    sim.set_command("robot1", 0.4, 0.8)          # radius 0.5 m
    run(sim, 1.0)                                 # past both ramps
    x0, y0, yaw0 = sim.pose("robot1")
    cx, cy = x0 - 0.5 * math.sin(yaw0), y0 + 0.5 * math.cos(yaw0)
    for _ in range(8):
        run(sim, 0.5)
        x, y, _ = sim.pose("robot1")
        assert math.hypot(x - cx, y - cy) == pytest.approx(0.5, abs=0.01)


def test_speed_limits_clamp_the_command(sim):
    sim.set_command("robot1", 5.0, -9.0)
    run(sim, 1.0)
    assert sim.velocity("robot1") == pytest.approx((0.5, -2.0))


def test_acceleration_limit_ramps_the_speed(sim):
    sim.set_command("robot1", 0.5, 2.0)
    run(sim, 0.1)
    v, w = sim.velocity("robot1")
    assert v == pytest.approx(0.1) and w == pytest.approx(0.4)
    sim.set_command("robot1", 0.0, 0.0)
    run(sim, 0.05)
    assert sim.velocity("robot1") == pytest.approx((0.05, 0.2))


def test_non_finite_command_stops_the_robot(sim):
    sim.set_command("robot1", 0.3, 0.0)
    run(sim, 1.0)
    sim.set_command("robot1", float("nan"), 0.0)
    run(sim, 1.0)
    assert sim.velocity("robot1") == (0.0, 0.0)


def test_command_timeout_stops_a_silent_robot():
    s = Simulator(open_world(20, 20), [RobotSpec("robot1", 5.0, 5.0)],
                  SimConfig(limits=LIMITS, command_timeout=0.5))
    s.set_command("robot1", 0.3, 0.0)
    s.step(100)
    assert s.velocity("robot1") == (0.0, 0.0)
    x_stopped = s.pose("robot1")[0]
    s.step(100)
    assert s.pose("robot1")[0] == pytest.approx(x_stopped)
    s.close()


def test_unknown_robot_is_a_key_error(sim):
    with pytest.raises(KeyError, match="unknown robot 'robot9'"):
        sim.set_command("robot9", 0.1, 0.0)


def test_noise_free_odometry_equals_the_true_motion(sim):
    sim.set_command("robot1", 0.3, 0.4)
    run(sim, 4.0)
    x, y, yaw = sim.pose("robot1")
    odom = sim.odom("robot1")
    assert (odom.x, odom.y, odom.yaw) == pytest.approx((x - 5.0, y - 5.0, yaw), abs=1e-3)
    assert odom.v == pytest.approx(0.3, abs=1e-3) and odom.w == pytest.approx(0.4, abs=1e-3)


def drive_square(config):
    s = Simulator(open_world(20, 20), [RobotSpec("robot1", 5.0, 5.0)], config)
    s.set_command("robot1", 0.4, 0.3)
    s.step(500)
    result = s.pose("robot1"), s.odom("robot1")
    s.close()
    return result


def test_odometry_noise_is_seeded_and_drift_bends_the_heading():
    truth, clean = drive_square(SimConfig(limits=LIMITS))
    truth_a, noisy_a = drive_square(SimConfig(limits=LIMITS, odom_noise=0.05, seed=1))
    truth_b, noisy_b = drive_square(SimConfig(limits=LIMITS, odom_noise=0.05, seed=1))
    _, noisy_c = drive_square(SimConfig(limits=LIMITS, odom_noise=0.05, seed=2))
    assert truth_a == truth == truth_b          # noise is in the estimate, not the motion
    assert noisy_a == noisy_b
    assert noisy_a != noisy_c and noisy_a != clean
    _, drifted = drive_square(SimConfig(limits=LIMITS, odom_drift=0.1))
    travelled = 0.4 * 5.0 - 0.4 ** 2 / 2
    assert drifted.yaw - clean.yaw == pytest.approx(0.1 * travelled, abs=0.01)


def test_same_inputs_same_trajectory():
    def run_pair():
        s = Simulator(open_world(12, 12), [RobotSpec("robot1", 1.5, 3.0), RobotSpec("robot2", 4.5, 3.0, math.pi)])
        s.set_command("robot1", 0.5, 0.05)
        s.set_command("robot2", 0.5, -0.05)
        s.step(600)
        out = s.poses().tolist(), s.contacts.summary()
        s.close()
        return out
    first, second = run_pair(), run_pair()
    assert first == second
    assert first[1]["robot_robot"] == 1
