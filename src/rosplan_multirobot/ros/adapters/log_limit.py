"""Warnings a node logs about bad requests, limited so that a flood of bad requests cannot flood
the log: at most `burst` warnings per `period` seconds, then one line per period saying how many
were held back. Every argument is clipped, so a 1 MB name costs one short line."""
import logging
import threading
import time
from typing import Callable, Dict, Hashable

import rospy

from rosplan_multirobot.pddl.errors import clip, escape_controls

# Arguments (a name from a request, an error message) and whole lines are clipped to these.
ARG_LENGTH = 300
LINE_LENGTH = 600


class WarningLimiter:
    def __init__(self, burst: int = 10, period: float = 5.0,
                 clock: Callable[[], float] = time.monotonic,
                 log: Callable[..., None] = rospy.logwarn) -> None:
        self.burst, self.period, self.clock, self.log = burst, period, clock, log
        self.lock = threading.Lock()
        self.window_start = -float("inf")
        self.logged = 0
        self.held_back = 0

    def warn(self, fmt: str, *args: object) -> bool:
        """Log fmt % args (each argument clipped) unless the burst of this period is spent;
        True when it was logged."""
        text = fmt % tuple(clip(a, ARG_LENGTH) if isinstance(a, str) else a for a in args)
        with self.lock:
            now = self.clock()
            if now - self.window_start >= self.period:
                if self.held_back:
                    self.log("%d more warning(s) like the above held back in the last %.0f s",
                             self.held_back, self.period)
                self.window_start, self.logged, self.held_back = now, 0, 0
            if self.logged >= self.burst:
                self.held_back += 1
                return False
            self.logged += 1
        self.log(clip(text, LINE_LENGTH))
        return True


class KeyedThrottle:
    """At most one warning per key per `period` seconds. A robot's heartbeat repeats a refused
    report with a new step number each time, so throttling identical lines lets every one
    through (1,376 of one run's 1,400 warnings were one robot's "cannot have reached step N");
    keyed by robot and kind of refusal, one line per period remains, and the next says how
    many like it were held back. Keys beyond max_keys share one (a flood of names cannot grow
    the table)."""

    OVERFLOW = ("(other keys)",)

    def __init__(self, period: float = 5.0, clock: Callable[[], float] = time.monotonic,
                 log: Callable[..., None] = rospy.logwarn, max_keys: int = 10_000) -> None:
        self.period, self.clock, self.log, self.max_keys = period, clock, log, max_keys
        self.lock = threading.Lock()
        self.last: Dict[Hashable, float] = {}
        self.held: Dict[Hashable, int] = {}

    def warn(self, key: Hashable, fmt: str, *args: object) -> bool:
        """Log fmt % args (arguments clipped) unless `key` was logged less than a period ago;
        True when it was logged."""
        with self.lock:
            if key not in self.last and len(self.last) >= self.max_keys:
                key = self.OVERFLOW
            now = self.clock()
            if now - self.last.get(key, -float("inf")) < self.period:
                self.held[key] = self.held.get(key, 0) + 1
                return False
            self.last[key] = now
            held = self.held.pop(key, 0)
        text = fmt % tuple(clip(a, ARG_LENGTH) if isinstance(a, str) else a for a in args)
        if held:
            text += " (and %d more like it in the last %.0f s)" % (held, self.period)
        self.log(clip(text, LINE_LENGTH))
        return True


class EscapeControls(logging.Filter):
    r"""Every record of a logger with its control characters escaped and its later lines
    indented (pddl.errors.escape_controls): a name holding ANSI escapes or '\r\n' that a node
    logs cannot forge a line of rosout.log or repaint a terminal."""

    def filter(self, record: logging.LogRecord) -> bool:
        try:
            message = record.getMessage()
        except (TypeError, ValueError):   # a bad format: log what there is, escaped
            message = "%s %r" % (record.msg, record.args)
        record.msg, record.args = escape_controls(message), None
        return True


def escape_node_logs() -> None:
    """Install EscapeControls on the logger every rospy.log* call goes through (idempotent)."""
    logger = logging.getLogger("rosout")
    if not any(isinstance(f, EscapeControls) for f in logger.filters):
        logger.addFilter(EscapeControls())
