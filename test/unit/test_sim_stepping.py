"""The simulator's stepping loop without ROS (sim/stepping.py): requests from other threads,
pauses held as leases, stepping from due step to due step, pacing; and the node's parameters
read into the core's settings (sim/settings.py)."""
import math
import threading

import pytest

from rosplan_multirobot.sim import Pacer, PublishSchedule, RobotSpec, Simulator, Stream
from rosplan_multirobot.sim.settings import MAX_SEND_DELAY, node_settings
from rosplan_multirobot.sim.stepping import Inbox, LoopEvents, PauseGate, SteppingLoop
from rosplan_multirobot.world import parse_world

WORLD = parse_world({
    "resolution": 0.5,
    "grid": ["#######",
             "#..D..#",
             "#######"],
    "waypoints": {"w1": [1, 1], "w2": [5, 1]},
    "doors": {"d": {"cells": [[3, 1]], "between": ["w1", "w2"]}},
}, "stepping-test")


class Clock:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def __call__(self):
        return self.now

    def sleep(self, seconds):
        self.slept.append(seconds)
        self.now += seconds


class Events(LoopEvents):
    def __init__(self):
        self.doors, self.lapsed, self.behind = [], [], []

    def door_answered(self, door, open_, ok, message):
        self.doors.append((door, open_, ok, message))

    def pause_lapsed(self, holders, resumes):
        self.lapsed.append((holders, resumes))

    def fell_behind(self, lag):
        self.behind.append(lag)


@pytest.fixture
def loop():
    sim = Simulator(WORLD, [RobotSpec("robot1", 0.75, 0.75, 0.0)])
    clock, events = Clock(), Events()
    schedule = PublishSchedule(0.01, {Stream.CLOCK: 50, Stream.TF: 10}, max_gap=0.02)
    gate = PauseGate(lease=5.0, clock=clock)
    loop = SteppingLoop(sim, schedule, Pacer(1.0), Inbox(), gate, events, clock, clock.sleep)
    yield loop, clock, events
    sim.close()


def test_a_cycle_steps_to_the_next_due_step_and_says_what_is_due(loop):
    loop, clock, _ = loop
    assert loop.cycle() == frozenset({Stream.CLOCK})
    assert loop.sim.step_count == 2
    for _ in range(4):
        due = loop.cycle()
    assert loop.sim.step_count == 10
    assert due == frozenset({Stream.CLOCK, Stream.TF})


def test_pace_sleeps_while_ahead_of_the_real_time_factor_and_reports_falling_behind_once(loop):
    loop, clock, events = loop
    loop.cycle()                    # 0.02 s of sim time in no wall time: 0.02 s ahead
    loop.pace()
    assert clock.slept == [pytest.approx(0.02)]
    clock.now += 1.0                # the process did not get the CPU for a second
    loop.cycle()
    loop.pace()
    loop.cycle()
    clock.now += 1.0
    loop.pace()
    assert len(events.behind) == 1 and events.behind[0] == pytest.approx(0.98)


def test_commands_and_door_requests_reach_the_simulator_in_the_loop_thread(loop):
    loop, clock, events = loop
    loop.inbox.command("robot1", 0.4, 0.0)
    loop.inbox.command("robot1", 0.3, 0.0)      # the latest command wins
    answers = []
    asker = threading.Thread(target=lambda: answers.append(loop.inbox.set_door("d", True)))
    asker.start()
    while not loop.inbox._doors:
        pass
    loop.cycle()
    asker.join(5.0)
    assert answers == [(True, "door d opened")]
    assert events.doors == [("d", True, True, "door d opened")]
    assert loop.sim.drive.target_v[0] == pytest.approx(0.3)
    assert loop.sim.door_open == {"d": True}


def test_a_door_request_nobody_answers_times_out():
    assert Inbox().set_door("d", True, timeout=0.05) == (False, "simulator did not answer "
                                                          "within 0.05 s")


def test_nothing_steps_while_paused_and_a_lapsed_lease_resumes(loop):
    loop, clock, events = loop
    holder = threading.Thread(target=lambda: loop.gate.hold("/mission"))
    holder.start()
    while not loop.gate.paused:
        pass
    assert loop.cycle() == frozenset()      # the loop sees the pause: hold() returns
    holder.join(5.0)
    assert not holder.is_alive()
    steps = loop.sim.step_count
    for _ in range(10):
        loop.cycle()
    assert loop.sim.step_count == steps
    clock.now += 5.0                        # the holder stopped renewing its lease
    loop.cycle()
    assert events.lapsed == [(["/mission"], True)]
    assert not loop.gate.paused
    loop.cycle()
    assert loop.sim.step_count == steps + 2


def test_unpause_by_the_holder_resumes_and_by_another_leaves_the_other_pauses():
    gate = PauseGate(lease=5.0)
    gate.hold("/a", wait=0.0)
    gate.hold("/b", wait=0.0)
    assert gate.release("/a") == (False, ["/b"])
    assert gate.paused
    assert gate.release("/b") == (True, [])
    assert not gate.paused


def params(**values):
    return lambda name, default: values.get(name, default)


def test_settings_defaults():
    s = node_settings(params())
    assert s.config.physics_step == 0.01 and s.config.command_timeout == 0.5
    assert s.real_time_factor == 1.0 and s.max_catch_up == 0.1 and s.pause_lease == 5.0
    assert s.rates == {Stream.CLOCK: 50.0, Stream.ODOM: 50.0, Stream.TF: 50.0,
                       Stream.GROUND_TRUTH: 50.0, Stream.DISTANCE: 5.0}
    # paced: every message in a send of its own; flat out: gathered
    assert s.max_send_delay == 0.0
    assert node_settings(params(real_time_factor=0)).max_send_delay == MAX_SEND_DELAY
    assert node_settings(params(real_time_factor=0, max_send_delay=0)).max_send_delay == 0.0


def test_settings_rates_follow_publish_rate_unless_set():
    s = node_settings(params(publish_rate=20, tf_rate=0, max_linear_speed=0.5))
    assert s.rates[Stream.ODOM] == 20.0 and s.rates[Stream.TF] == 0.0
    assert s.config.limits.max_linear_speed == 0.5


@pytest.mark.parametrize("name, value", [
    ("real_time_factor", -1), ("cmd_vel_timeout", math.nan), ("physics_step", 0),
    ("max_catch_up", 0), ("pause_lease", "long"), ("odom_rate", math.inf),
    ("max_linear_speed", 0), ("max_send_delay", -0.001), ("odom_noise", -1)])
def test_a_bad_parameter_is_refused_by_name(name, value):
    with pytest.raises(ValueError, match="~%s must be a number" % name):
        node_settings(params(**{name: value}))


def test_the_clock_cannot_be_turned_off():
    with pytest.raises(ValueError, match="~clock_rate"):
        node_settings(params(publish_rate=0))


@pytest.mark.parametrize("factor", [1.0, 4.0])
def test_a_late_cycle_is_not_made_up_by_a_burst_the_sim_slows_down(factor):
    # The process is 0.06 wall s late (within the pacer's 0.1 s allowance). Made up, the next
    # cycles would run without sleeping for 0.06 x factor sim s: the robots carrying out the
    # commands of nodes starved with the simulator. Only the cycle that finds itself late runs
    # without a sleep after it (the next one sleeps as in time); each cycle steps the physics
    # by its fixed step, never more than max_gap (0.02 sim s).
    sim = Simulator(WORLD, [RobotSpec("robot1", 0.75, 0.75, 0.0)])
    clock = Clock()
    schedule = PublishSchedule(0.01, {Stream.CLOCK: 50}, max_gap=0.02)
    loop = SteppingLoop(sim, schedule, Pacer(factor, max_catch_up=0.1), Inbox(),
                        PauseGate(lease=5.0, clock=clock), Events(), clock, clock.sleep)
    try:
        for _ in range(5):
            loop.cycle()
            loop.pace()
        clock.now += 0.06                       # the process did not get the CPU
        resumed_wall, resumed_sim = clock.now, sim.time
        flat_out = None
        for _ in range(50):
            before, slept = sim.step_count, len(clock.slept)
            loop.cycle()
            assert sim.step_count - before <= schedule.max_gap_steps
            loop.pace()
            if flat_out is None and len(clock.slept) > slept:
                flat_out = sim.time - resumed_sim   # up to and with the first cycle that slept
        assert sim.config.physics_step == 0.01
        assert flat_out is not None and flat_out <= 2 * 0.02 + 1e-9
        # from there on the factor is kept, and the 0.06 s are not made up
        assert sim.time - resumed_sim <= factor * (clock.now - resumed_wall) + 0.02 + 1e-9
        assert sim.time - resumed_sim >= factor * (clock.now - resumed_wall) - 0.02 - 1e-9
    finally:
        sim.close()
