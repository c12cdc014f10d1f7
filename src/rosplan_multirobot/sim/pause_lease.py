"""The simulator's pause as leases: a node that pauses physics must keep renewing its pause.

A pause that only ends when its holder says so is lost with the holder: a mission killed while
its planner runs left the simulator paused for good (no /clock, every node waiting on sim time).
Here every pause_physics is a lease of `lease` wall seconds taken (or renewed) by its caller;
the simulator stands still while at least one lease is live. unpause_physics ends the caller's
lease; from a caller that holds none it ends them all (an operator's "run now", as Gazebo's
unpause does). A lease not renewed in time expires: the simulator resumes by itself once no
live lease is left, and the node logs which holder let its lease lapse.

Wall time, given by the caller (`now`): a paused simulator's clock stands still.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List


@dataclass
class PauseLeases:
    lease: float                                   # wall s a pause holds without a renewal
    _expiry: Dict[str, float] = field(default_factory=dict)   # holder -> wall time it lapses

    def __post_init__(self) -> None:
        if not (isinstance(self.lease, (int, float)) and math.isfinite(self.lease)
                and self.lease > 0):
            raise ValueError("the pause lease must be a finite number of seconds > 0, got %r"
                             % (self.lease,))

    @property
    def paused(self) -> bool:
        return bool(self._expiry)

    @property
    def holders(self) -> List[str]:
        return sorted(self._expiry)

    def hold(self, holder: str, now: float) -> bool:
        """Take or renew holder's lease until now + lease; True when this starts the pause."""
        starts = not self._expiry
        self._expiry[holder] = now + self.lease
        return starts

    def release(self, holder: str) -> List[str]:
        """End holder's lease (every lease when it holds none); the holders released."""
        if holder in self._expiry:
            del self._expiry[holder]
            return [holder]
        released = sorted(self._expiry)
        self._expiry.clear()
        return released

    def expire(self, now: float) -> List[str]:
        """Drop the leases that lapsed by `now`; the holders dropped."""
        lapsed = sorted(h for h, end in self._expiry.items() if end <= now)
        for holder in lapsed:
            del self._expiry[holder]
        return lapsed
