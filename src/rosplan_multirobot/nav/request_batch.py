"""RequestBatcher: path requests that arrive together are planned together.

The dispatcher starts the actions of several robots at the same moment, so their plan_path calls
reach nav_multirobot within a fraction of a second, each in its own service thread. Answered one
by one, the first robots are already driving when a later one finds no way past them. Collected
for a short window and handed to a batch planner (RoadmapNavigator.plan_batch; nav/batch.py is
the offline MAPF batch), nobody has moved yet and the planner may change the priorities.

The first request of a batch waits the window (or until `complete` says nobody else is
expected), plans everyone who came in the meantime and wakes them; requests during the planning
start the next batch. Pure: the sleep is injected (wall or ROS time), no rospy.
"""
from __future__ import annotations

import threading
from typing import Callable, Generic, List, Optional, Sequence, TypeVar

Request = TypeVar("Request")
Answer = TypeVar("Answer")


class _Batch(Generic[Request, Answer]):
    def __init__(self) -> None:
        self.requests: List[Request] = []
        self.answers: Optional[List[Answer]] = None
        self.error: Optional[BaseException] = None
        self.done = threading.Event()


class RequestBatcher(Generic[Request, Answer]):
    POLL = 0.02     # s between looks at whether everybody expected has asked

    def __init__(self, plan_batch: Callable[[List[Request]], Sequence[Answer]], window: float,
                 sleep: Callable[[float], None],
                 complete: Optional[Callable[[List[Request]], bool]] = None):
        """complete(requests): whether nobody else is expected (the window closes early)."""
        if window < 0:
            raise ValueError("batch window must be >= 0 s, got %r" % (window,))
        self.plan_batch = plan_batch
        self.window = window
        self.sleep = sleep
        self.complete = complete
        self._lock = threading.Lock()
        self._open: Optional[_Batch[Request, Answer]] = None

    def submit(self, request: Request) -> Answer:
        """Plan `request` with whatever else arrives within the window; blocks until planned.
        An exception of the batch planner is raised in every request of that batch."""
        with self._lock:
            leader = self._open is None
            if leader:
                self._open = _Batch()
            batch = self._open
            assert batch is not None
            index = len(batch.requests)
            batch.requests.append(request)
        if not leader:
            batch.done.wait()
        else:
            try:
                waited = 0.0
                while waited < self.window and not self._complete(batch):
                    step = min(self.POLL, self.window - waited)
                    self.sleep(step)
                    waited += step
            finally:
                with self._lock:
                    self._open = None         # later requests start the next batch
            try:
                answers = list(self.plan_batch(list(batch.requests)))
                if len(answers) != len(batch.requests):
                    raise RuntimeError("batch planner answered %d of %d requests"
                                       % (len(answers), len(batch.requests)))
                batch.answers = answers
            except BaseException as e:        # every waiting request must wake up
                batch.error = e
            finally:
                batch.done.set()
        if batch.error is not None:
            raise batch.error
        assert batch.answers is not None     # set when there is no error
        return batch.answers[index]

    def _complete(self, batch: _Batch[Request, Answer]) -> bool:
        if self.complete is None:
            return False
        with self._lock:
            requests = list(batch.requests)
        return self.complete(requests)
