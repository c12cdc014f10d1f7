"""Telling a latched topic's replay from a new message, so a late subscriber acts on it once.

Upstream's dispatchers latch action_dispatch (its PlanDispatchTests read the last dispatch after
the plan ended), and the dispatchers run as upstream's node types latch it too
(~latch_action_dispatch). A latched publisher sends its last message to every new subscriber:
an action interface started (or restarted) after a dispatch would execute that action again,
possibly one its previous run completed. rospy gives every message of a connection the same
header dict (_connection_header) with latching "1" when the publisher latches; the replay is
the first message of such a connection, and it arrives as the connection is made, right after
subscribing. So the first message of each latched connection that arrives within `window`
seconds of subscribing is taken for the replay. A fresh dispatch that is the first message of a
connection made in that second is dropped too; without the latch it would have been missed
altogether, as any message published before a connection exists is.
"""
import threading
import time
from typing import Any, Callable, Dict

MAX_CONNECTIONS = 256      # connections remembered (a topic has one per publisher)


class LatchedReplayFilter:
    def __init__(self, window: float = 1.0, clock: Callable[[], float] = time.monotonic) -> None:
        self.window = window
        self.clock = clock
        self.subscribed_at = clock()
        self._lock = threading.Lock()
        # id -> the header itself: holding it keeps the id from being reused by another dict
        self._seen: Dict[int, Any] = {}

    def is_replay(self, message: Any) -> bool:
        header = getattr(message, "_connection_header", None)
        if not isinstance(header, dict) or header.get("latching") != "1":
            return False
        with self._lock:
            if id(header) in self._seen:
                return False
            if len(self._seen) >= MAX_CONNECTIONS:
                self._seen.pop(next(iter(self._seen)))
            self._seen[id(header)] = header
        return self.clock() - self.subscribed_at < self.window
