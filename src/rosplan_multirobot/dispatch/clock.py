"""Clocks the core reads time from (injected; the core never calls time.time())."""
from typing import Protocol


class Clock(Protocol):
    """What the core needs of a clock: the current time in seconds."""

    def now(self) -> float: ...


class ManualClock:
    """Simulated time, moved by whoever drives the simulation."""

    def __init__(self, t: float = 0.0) -> None:
        self.t = float(t)

    def now(self) -> float:
        return self.t
