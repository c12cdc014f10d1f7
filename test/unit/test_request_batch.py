"""RequestBatcher (nav/request_batch.py): requests that arrive within the window of the first
are planned in one call, answered each with its own answer; later ones form the next batch."""
import threading
import time

import pytest

from rosplan_multirobot.nav.request_batch import RequestBatcher


class Recorder:
    def __init__(self, fail=False):
        self.batches = []
        self.fail = fail

    def __call__(self, requests):
        self.batches.append(list(requests))
        if self.fail:
            raise RuntimeError("planner bug")
        return ["answer %s" % r for r in requests]


def submit_together(batcher, names):
    """Submit every name from its own thread."""
    answers, errors = {}, {}

    def call(name):
        try:
            answers[name] = batcher.submit(name)
        except Exception as e:
            errors[name] = e

    threads = [threading.Thread(target=call, args=(n,)) for n in names]
    for t in threads:
        t.start()
    return threads, answers, errors


def test_requests_within_the_window_are_planned_in_one_call():
    plan = Recorder()
    window_open = threading.Event()
    release = threading.Event()

    def sleep(_):
        window_open.set()
        assert release.wait(5)

    batcher = RequestBatcher(plan, 0.3, sleep)
    first, answers, errors = submit_together(batcher, ["r1"])
    assert window_open.wait(5)
    rest, _, _ = submit_together(batcher, ["r2", "r3"])
    # r2 and r3 joined the open batch before the window closed
    deadline = time.monotonic() + 5
    while len(batcher._open.requests) < 3 and time.monotonic() < deadline:
        time.sleep(0.001)
    release.set()
    for t in first + rest:
        t.join(5)
    assert len(plan.batches) == 1 and sorted(plan.batches[0]) == ["r1", "r2", "r3"]
    assert plan.batches[0][0] == "r1"              # arrival order is the first priority
    assert answers == {"r1": "answer r1"} and not errors


def test_each_request_gets_its_own_answer_and_the_next_request_a_new_batch():
    plan = Recorder()
    batcher = RequestBatcher(plan, 0.0, lambda _: None)
    assert batcher.submit("a") == "answer a"
    assert batcher.submit("b") == "answer b"
    assert plan.batches == [["a"], ["b"]]


def test_a_planner_error_reaches_every_request_of_the_batch_and_the_next_batch_works():
    plan = Recorder(fail=True)
    batcher = RequestBatcher(plan, 0.0, lambda _: None)
    with pytest.raises(RuntimeError, match="planner bug"):
        batcher.submit("a")
    plan.fail = False
    assert batcher.submit("b") == "answer b"


def test_a_planner_that_loses_an_answer_is_an_error_not_a_wrong_answer():
    batcher = RequestBatcher(lambda requests: [], 0.0, lambda _: None)
    with pytest.raises(RuntimeError, match="answered 0 of 1"):
        batcher.submit("a")


def test_negative_window_is_refused():
    with pytest.raises(ValueError, match="window"):
        RequestBatcher(Recorder(), -1.0, lambda _: None)


def test_the_window_closes_as_soon_as_nobody_else_is_expected():
    plan = Recorder()
    slept = []
    batcher = RequestBatcher(plan, 5.0, slept.append,
                             complete=lambda requests: set(requests) >= {"r1"})
    assert batcher.submit("r1") == "answer r1"
    assert slept == []                        # the one robot expected asked: no wait at all
    batcher = RequestBatcher(plan, 0.1, slept.append, complete=lambda requests: False)
    batcher.submit("r2")
    assert sum(slept) == pytest.approx(0.1)   # somebody else expected: the whole window
