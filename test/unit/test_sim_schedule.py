"""The simulator's publication schedule: each stream keeps its own rate in sim time, whatever the
physics step, and the stepping loop never skips a due step."""
import pytest

from rosplan_multirobot.sim import PublishSchedule, Stream


def publications(schedule, sim_seconds):
    """Step the way bullet_sim's loop does: from due step to due step."""
    step, stop = 0, int(round(sim_seconds / schedule.physics_step))
    due = {s: [0] for s in schedule.due(0)}
    while True:
        step = schedule.next_step(step)
        if step > stop:
            return due
        for stream in schedule.due(step):
            due.setdefault(stream, []).append(step)


def test_every_stream_at_its_own_rate():
    schedule = PublishSchedule(0.01, {Stream.CLOCK: 100, Stream.ODOM: 50, Stream.TF: 10,
                                      Stream.GROUND_TRUTH: 25, Stream.DISTANCE: 5})
    due = publications(schedule, 2.0)
    assert {s: len(steps) for s, steps in due.items()} == {
        Stream.CLOCK: 201, Stream.ODOM: 101, Stream.TF: 21, Stream.GROUND_TRUTH: 51,
        Stream.DISTANCE: 11}
    assert due[Stream.TF] == list(range(0, 201, 10))
    assert due[Stream.GROUND_TRUTH] == list(range(0, 201, 4))


def test_the_rates_do_not_depend_on_the_physics_step():
    for step in (0.001, 0.002, 0.005, 0.01):
        due = publications(PublishSchedule(step, {Stream.ODOM: 50, Stream.TF: 20}), 1.0)
        assert len(due[Stream.ODOM]) == 51
        assert len(due[Stream.TF]) == 21


def test_zero_turns_a_stream_off_and_the_loop_still_comes_back():
    schedule = PublishSchedule(0.01, {Stream.CLOCK: 1, Stream.TF: 0}, max_gap=0.02)
    assert Stream.TF not in schedule.periods
    assert schedule.rate(Stream.TF) == 0.0
    assert schedule.next_step(0) == 2            # commands are taken in every 0.02 s
    assert publications(schedule, 3.0)[Stream.CLOCK] == [0, 100, 200, 300]


def test_a_rate_above_the_physics_rate_is_capped_and_an_uneven_one_rounded():
    schedule = PublishSchedule(0.01, {Stream.ODOM: 1000, Stream.TF: 30})
    assert schedule.rate(Stream.ODOM) == pytest.approx(100.0)
    assert schedule.rate(Stream.TF) == pytest.approx(33.333, abs=1e-3)


@pytest.mark.parametrize("rate", [-1, float("nan"), float("inf")])
def test_a_bad_rate_is_refused_by_name(rate):
    with pytest.raises(ValueError, match="tf rate"):
        PublishSchedule(0.01, {Stream.TF: rate})


def test_a_bad_physics_step_is_refused():
    with pytest.raises(ValueError, match="physics_step"):
        PublishSchedule(0.0, {Stream.ODOM: 50})


def test_the_due_streams_repeat_and_the_cached_answers_match_the_rates():
    schedule = PublishSchedule(0.01, {Stream.CLOCK: 50, Stream.TF: 10, Stream.DISTANCE: 3})
    for step in (0, 2, 10, 30, 34, 990, 123456):
        expected = {s for s, p in schedule.periods.items() if step % p == 0}
        assert schedule.due(step) == expected
        assert schedule.due(step) == expected       # the second answer comes from the cache


def test_mismatches_name_the_streams_that_get_another_rate():
    rates = {Stream.ODOM: 50, Stream.TF: 30, Stream.GROUND_TRUTH: 0}
    schedule = PublishSchedule(0.01, rates)
    assert schedule.mismatches(rates) == {Stream.TF: pytest.approx(33.333, abs=1e-3)}
