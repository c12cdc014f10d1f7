"""Clocks the core reads time from (injected; the core never calls time.time())."""


class ManualClock:
    """Simulated time, moved by whoever drives the simulation."""

    def __init__(self, t=0.0):
        self.t = float(t)

    def now(self):
        return self.t
