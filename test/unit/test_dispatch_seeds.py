"""The seed scenarios' expected dispatch, in the offline simulator."""
import random
from itertools import pairwise

import pytest
from dispatch_helpers import load_seed, simulate

from rosplan_multirobot.dispatch import MODES
from rosplan_multirobot.planning.graph import build_plan_graph


def noise(n, seed):
    rng = random.Random(seed)
    return [rng.uniform(0.5, 1.5) for _ in range(n)]


@pytest.mark.parametrize("seed", [None, 1, 2, 3, 4])
def test_sim1_dependencies_in_multirobot_mode(seed):
    factors = None if seed is None else noise(7, seed)
    run = simulate("sim1", "multirobot", factors)
    d, end = run.dispatch_times, run.end_times
    assert run.succeeded and run.goal_achieved and run.replans == 0 and run.violations == 0
    assert d[0] == d[1] == 0.0                       # 1 and 2 at once
    assert d[2] == d[3] == end[0]                    # 3 and 4 as soon as 1 completes
    assert d[4] == pytest.approx(max(end[1], end[2]))  # 5 after 2 and 3
    assert d[5] >= end[4]                            # 6 only after 5 completes (interference)
    assert d[5] == pytest.approx(max(end[3], end[4]))
    assert d[6] == pytest.approx(max(end[4], d[5]))  # 7 after 5 (and never ahead of 6)


def test_sim1_exact_times_are_the_seed_ones():
    run = simulate("sim1", "multirobot")
    assert [run.dispatch_times[i] for i in range(7)] == [0, 0, 10, 10, 15, 25, 25]
    assert run.makespan == pytest.approx(35.0)


@pytest.mark.parametrize("seed", [None, 1, 2, 3])
def test_blocks_lesson_action5_never_before_action2_started(seed):
    run = simulate("blocks", "multirobot", None if seed is None else noise(8, seed))
    assert run.succeeded and run.goal_achieved and run.violations == 0
    assert run.dispatch_times[4] >= run.enable_times[1]


def test_blocks_concurrent_on_completion_finds_false_conditions_and_replans():
    # everything goes at once, but the dispatcher checks each action's conditions first: no
    # robot ever starts an action whose conditions are false; the plan fails and is repaired
    run = simulate("blocks", "concurrent_on_completion")
    assert run.violations == 0 and run.replans > 0
    assert all(f.startswith("precondition_false") for f in run.failures)


@pytest.mark.parametrize("mode", sorted(set(MODES) - {"concurrent_on_completion"}))
def test_every_mode_completes_the_rover_plan_with_exact_durations(mode):
    run = simulate("rover", mode)
    assert run.succeeded and run.goal_achieved
    assert run.replans == 0 and run.violations == 0


def test_concurrent_on_completion_on_the_rover_plan_replans_as_upstream_does():
    # everything at once: the dispatcher refuses the actions whose conditions are false
    # (upstream checks no interference: a move may still break a recharge's over-all condition)
    run = simulate("rover", "concurrent_on_completion")
    assert run.replans > 0
    assert not [text for _, text in run.violation_log if "rejected" in text]


def test_exact_durations_multirobot_equals_concurrent_timed():
    for name in ("sim1", "blocks", "rover"):
        timed, walk = simulate(name, "concurrent_timed"), simulate(name, "multirobot")
        assert walk.makespan == pytest.approx(timed.makespan, abs=0.01)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_with_noise_graph_reaches_the_lower_bound_and_timed_mode_replans(seed):
    domain, problem, steps = load_seed("rover")
    factors = noise(len(steps), seed)
    bound = build_plan_graph(domain, problem, steps).critical_path_length(
        [s.duration * f for s, f in zip(steps, factors, strict=True)])
    graph = simulate("rover", "graph", factors)
    walk = simulate("rover", "multirobot", factors)
    timed = simulate("rover", "concurrent_timed", factors)
    assert graph.succeeded and graph.makespan == pytest.approx(bound, abs=1e-6)
    assert walk.succeeded and walk.replans == 0 and walk.makespan >= bound - 1e-6
    assert timed.replans > 0


def test_sequential_on_completion_runs_one_action_at_a_time():
    run = simulate("sim1", "sequential_on_completion")
    order = sorted(run.dispatch_times, key=run.dispatch_times.get)
    for before, after in pairwise(order):
        assert run.dispatch_times[after] >= run.end_times[before]
    assert run.makespan == pytest.approx(60.0)


def test_sequential_timed_waits_for_planned_start_after_early_finish():
    run = simulate("sim1", "sequential_timed", [0.5] * 7)
    # action 3 is planned at 10.001: 1 and 2 finished by 5 + 5 = 10, it still waits
    assert run.dispatch_times[2] == pytest.approx(10.001)


@pytest.mark.parametrize("mode", ["multirobot", "graph", "concurrent_timed"])
def test_lpg_quality_rover_plan_beats_popf_makespan_with_exact_durations(mode):
    # LPG -quality -cputime 10 -seed 1: 29 actions, makespan 80.2 s against POPF's 98.916 s
    domain, problem, steps = load_seed("rover_quality")
    assert len(steps) == 29
    run = simulate("rover_quality", mode)
    assert run.succeeded and run.goal_achieved and run.violations == 0
    assert run.makespan == pytest.approx(80.2, abs=0.02)
