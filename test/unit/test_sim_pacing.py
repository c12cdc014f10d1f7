"""Pacer: sim time at a real-time factor; lost time made up only up to max_catch_up."""
import pytest

from rosplan_multirobot.sim.pacing import Pacer


def run(pacer, stall_at, stall, until=10.0, step=0.01):
    """Step a sim of `step` sim s per cycle, the process stalled once for `stall` wall s at
    wall time `stall_at`, every cycle taking no wall time; returns the largest sim time the
    sim ran ahead of 'real-time factor x wall time since the stall ended' after the stall."""
    wall, sim, worst = 0.0, 0.0, 0.0
    pacer.restart(sim, wall)
    stalled = False
    while wall < until:
        if not stalled and wall >= stall_at:
            wall += stall
            stalled = True
            resumed_wall, resumed_sim = wall, sim
        sim += step
        wait = pacer.after_step(sim, wall)
        if wait > 0:
            wall += wait
        if stalled:
            worst = max(worst, (sim - resumed_sim) - pacer.real_time_factor * (wall - resumed_wall))
    return worst


def test_after_a_stall_the_sim_does_not_race_ahead_of_the_starved_nodes():
    # Made up in full (a 1 s stall at factor 3 then ran 3 s of sim time at once), the sim would
    # run far ahead of where the wall clock puts the nodes; now by at most the allowance.
    pacer = Pacer(3.0, max_catch_up=0.1)
    assert run(pacer, 2.0, 1.0) <= 3.0 * 0.1 + 0.02


def test_a_short_hiccup_is_made_up_and_the_factor_kept():
    pacer = Pacer(2.0, max_catch_up=0.1)
    wall, sim = 0.0, 0.0
    pacer.restart(sim, wall)
    wall += 0.05                       # 50 ms late: within the allowance
    sim += 0.01
    assert pacer.after_step(sim, wall) == 0.0          # no sleep: catching up
    sim = 0.1 + 0.01                   # the sim has caught up with 2 x 0.05 s and is ahead
    assert pacer.after_step(sim, wall) == pytest.approx(0.005)


def test_as_fast_as_possible_never_sleeps():
    pacer = Pacer(0.0)
    pacer.restart(0.0, 0.0)
    assert pacer.after_step(100.0, 0.0) == 0.0


@pytest.mark.parametrize("rtf, catch_up", [(-1.0, 0.1), (1.0, 0.0), (1.0, float("nan"))])
def test_bad_parameters_are_refused(rtf, catch_up):
    with pytest.raises(ValueError):
        Pacer(rtf, catch_up)


def test_lost_time_beyond_the_caller_s_burst_is_not_made_up():
    # 50 ms late at factor 4 is 0.2 sim s behind: within max_catch_up, but more than the
    # 0.02 sim s the caller lets it run flat out, so the pace restarts (and no sleep is skipped)
    pacer = Pacer(4.0, max_catch_up=0.1)
    pacer.restart(0.0, 0.0)
    assert pacer.after_step(0.02, 0.05, max_burst=0.02) == pytest.approx(-0.045)
    assert pacer.after_step(0.04, 0.05, max_burst=0.02) == pytest.approx(0.005)
    pacer.restart(0.0, 0.0)
    assert pacer.after_step(0.02, 0.006, max_burst=0.02) == 0.0     # 1 ms behind: made up
