"""The simulator's stepping loop, without ROS: requests from other threads, pauses held as leases,
stepping from one due publication to the next, and pacing against wall time.

Only the loop's thread touches the Simulator. Other threads (a node's callbacks) leave their
requests in an Inbox; a lock around the stepping instead would starve them at real-time factor 0
(Python locks are not fair and the loop re-takes one at once). The loop looks at the inbox without
the lock first: it is empty on nearly every cycle.

The caller publishes what cycle() says is due, then calls pace(); the loop reports what a node
would log (door answers, lapsed pauses, falling behind) to a LoopEvents.
"""
from __future__ import annotations

import collections
import threading
import time
from typing import Callable, Deque, Dict, FrozenSet, List, Optional, Tuple

from .pacing import Pacer
from .pause_lease import PauseLeases
from .schedule import PublishSchedule, Stream
from .simulator import Simulator

# wall s between looks at the inbox and the leases while paused
PAUSED_POLL = 0.01
NOTHING_DUE: FrozenSet[Stream] = frozenset()


class _DoorRequest:
    __slots__ = ("door", "open", "answered", "result")

    def __init__(self, door: str, open_: bool) -> None:
        self.door, self.open = door, open_
        self.answered = threading.Event()
        self.result: Tuple[bool, str] = (False, "")


class Inbox:
    """Commands and door requests for the loop's thread."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._commands: Dict[str, Tuple[float, float]] = {}    # robot -> (linear, angular)
        self._doors: Deque[_DoorRequest] = collections.deque()

    def command(self, robot: str, linear: float, angular: float) -> None:
        """The robot's latest cmd_vel (an earlier one not yet taken in is replaced)."""
        with self._lock:
            self._commands[robot] = (linear, angular)

    def set_door(self, door: str, open_: bool, timeout: float = 10.0) -> Tuple[bool, str]:
        """Ask the loop to open or close a door; waits for its answer up to timeout wall s."""
        request = _DoorRequest(door, open_)
        self._doors.append(request)
        if not request.answered.wait(timeout):
            return False, "simulator did not answer within %g s" % timeout
        return request.result

    def apply(self, sim: Simulator) -> List[Tuple[str, bool, bool, str]]:
        """Hand the waiting requests to sim; (door, open, ok, message) of each door answered."""
        if self._commands:          # unlocked look: a dict's truth is read atomically
            with self._lock:
                commands, self._commands = self._commands, {}
            for robot, (linear, angular) in commands.items():
                sim.set_command(robot, linear, angular)
        answers = []
        while self._doors:
            request = self._doors.popleft()
            request.result = sim.set_door(request.door, request.open)
            answers.append((request.door, request.open) + request.result)
            request.answered.set()
        return answers


class PauseGate:
    """Pauses as leases (sim/pause_lease.py), safe to call from service threads; hold() returns
    once the loop has stopped stepping, so a caller's pause is in force when it returns."""

    def __init__(self, lease: float, clock: Callable[[], float] = time.monotonic) -> None:
        self.leases = PauseLeases(lease)
        self.clock = clock
        self._lock = threading.Lock()
        self._paused = threading.Event()
        self._stopped = threading.Event()       # the loop has seen the pause

    @property
    def paused(self) -> bool:
        return self._paused.is_set()

    def hold(self, holder: str, wait: float = 1.0) -> bool:
        """Take or renew holder's lease; True when this started the pause and stepping stopped
        within wait wall s."""
        with self._lock:
            starts = self.leases.hold(holder, self.clock())
            self._paused.set()
        return self._stopped.wait(wait) and starts

    def release(self, holder: str) -> Tuple[bool, List[str]]:
        """End holder's lease: (whether stepping resumes, the holders still pausing)."""
        with self._lock:
            was_paused = self.leases.paused
            self.leases.release(holder)
            resumes = was_paused and not self.leases.paused
            if resumes:
                self._stopped.clear()
                self._paused.clear()
            return resumes, self.leases.holders

    def expire(self) -> Tuple[List[str], bool]:
        """Drop lapsed leases: (their holders, whether stepping resumes)."""
        with self._lock:
            lapsed = self.leases.expire(self.clock())
            resumes = bool(lapsed) and not self.leases.paused
            if resumes:
                self._paused.clear()
            return lapsed, resumes

    def loop_stopped(self, stopped: bool) -> None:
        if stopped != self._stopped.is_set():
            (self._stopped.set if stopped else self._stopped.clear)()


class LoopEvents:
    """What the loop reports; a node logs these (the defaults ignore them)."""

    def door_answered(self, door: str, open_: bool, ok: bool, message: str) -> None:
        pass

    def pause_lapsed(self, holders: List[str], resumes: bool) -> None:
        pass

    def fell_behind(self, lag: float) -> None:
        """Once per run: the first time wall time ran ahead by more than the loop makes up."""


class SteppingLoop:
    def __init__(self, sim: Simulator, schedule: PublishSchedule, pacer: Pacer, inbox: Inbox,
                 gate: PauseGate, events: Optional[LoopEvents] = None,
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.sim, self.schedule, self.pacer = sim, schedule, pacer
        self.inbox, self.gate = inbox, gate
        self.events = events if events is not None else LoopEvents()
        self.clock, self.sleep = clock, sleep
        self._behind_reported = False
        # sim s of lost time made up at most, flat out: one cycle. A late cycle is not followed
        # by a burst of cycles without sleep (the nodes starved with this process would see
        # the robots carry out their old commands for that long): sim time slows down instead
        self.max_burst = schedule.max_gap_steps * schedule.physics_step
        self.start()

    def start(self) -> None:
        """Pace from now (the wall time the node starts stepping)."""
        self.started = self.clock()
        self.pacer.restart(self.sim.time, self.started)

    def cycle(self) -> FrozenSet[Stream]:
        """Take in the requests, then step to the next step at which a stream is due: the streams
        due there. While paused: nothing steps, and after a short sleep nothing is due."""
        sim, gate = self.sim, self.gate
        for answer in self.inbox.apply(sim):
            self.events.door_answered(*answer)
        if gate.paused:
            lapsed, resumes = gate.expire()
            if lapsed:
                self.events.pause_lapsed(lapsed, resumes)
            gate.loop_stopped(True)
            self.sleep(PAUSED_POLL)
            self.pacer.restart(sim.time, self.clock())
            return NOTHING_DUE
        gate.loop_stopped(False)
        step = sim.step_count
        sim.step(self.schedule.next_step(step) - step)
        return self.schedule.due(sim.step_count)

    def pace(self) -> None:
        """Sleep while ahead of the real-time factor; behind by more than max_burst sim s (or
        the pacer's max_catch_up), pace from here: lost time is not made up. Flat out (or
        behind), no sleep: other threads still get the GIL within Python's switch interval,
        and a sleep(0) per cycle would give the core away to other processes."""
        wait = self.pacer.after_step(self.sim.time, self.clock(), self.max_burst)
        if wait > 0:
            self.sleep(wait)
        elif wait < 0 and not self._behind_reported:
            self._behind_reported = True
            self.events.fell_behind(-wait)
