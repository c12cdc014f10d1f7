"""Goals that arrive while a mission runs (issue 30): each order is a set of goal facts with a
priority and an optional deadline, answered with an id and followed through its lifecycle.

    QUEUED --planned--> PLANNED --running--> RUNNING --(all facts hold)--> ACHIEVED
       ^                   |                    |
       +------ requeue ----+--------------------+      any open state --> FAILED (reason)

An order is achieved when all its facts hold, whatever state it is in (a fact may hold already,
or another order's plan may make it hold); it fails when its deadline passes first, when the
planner finds no plan for it alone (`fail`), or when it was requeued `max_attempts` times. A plan
that failed gives its orders back to the queue (`requeue`) with the reason, their ids kept.

Pure bookkeeping: the clock is injected, facts are checked by an injected callable (the domain
and the objects are the caller's), and a request is checked whole before anything is stored.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from enum import Enum
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Set, Tuple


class GoalState(Enum):
    QUEUED = "queued"
    PLANNED = "planned"
    RUNNING = "running"
    ACHIEVED = "achieved"
    FAILED = "failed"


OPEN = (GoalState.QUEUED, GoalState.PLANNED, GoalState.RUNNING)


class GoalRequestError(ValueError):
    """A request the stream refuses, saying which part and why; nothing was stored."""


@dataclass
class GoalOrder:
    id: int
    facts: Tuple[str, ...]          # canonical PDDL atoms, "(at robot1 wp3)"
    priority: int
    received: float
    deadline: Optional[float]       # absolute time of the stream's clock, or None
    state: GoalState = GoalState.QUEUED
    reason: str = ""                # why it failed, or why it was last requeued
    plan: Optional[int] = None      # the plan it was last planned in
    attempts: int = 0               # plans it was part of
    finished: Optional[float] = None
    reached: Set[str] = field(default_factory=set)   # its facts seen holding since it came

    def as_dict(self) -> Dict[str, object]:
        return {"id": self.id, "facts": list(self.facts), "priority": self.priority,
                "received": self.received, "deadline": self.deadline, "state": self.state.value,
                "reason": self.reason, "plan": self.plan, "attempts": self.attempts,
                "finished": self.finished}


@dataclass
class GoalStream:
    clock: Callable[[], float]
    # fact text -> its canonical form; raises ValueError saying why the fact is not one
    check: Callable[[str], str]
    max_open: int = 10_000            # open orders at most: a flood is refused, not queued
    max_facts: int = 1_000            # facts per order
    max_attempts: int = 3             # plans an order may be part of before it fails
    max_priority: int = 1_000_000
    _orders: Dict[int, GoalOrder] = field(default_factory=dict)
    _next_id: int = 1
    _lock: threading.Lock = field(default_factory=threading.Lock)

    # --- requests ------------------------------------------------------------------------
    def add(self, facts: Sequence[str], priority: int = 0,
            deadline: Optional[float] = None) -> GoalOrder:
        """Queue an order for `facts` (each checked; `deadline`: seconds from now, None for
        none) and return it with its id; GoalRequestError naming what is wrong otherwise."""
        now = self.clock()
        canonical = self._checked(facts, priority, deadline)
        with self._lock:
            open_orders = sum(1 for o in self._orders.values() if o.state in OPEN)
            if open_orders >= self.max_open:
                raise GoalRequestError("%d orders are open already (at most %d): order refused"
                                       % (open_orders, self.max_open))
            order = GoalOrder(self._next_id, canonical, int(priority), now,
                              None if deadline is None else now + float(deadline))
            self._orders[order.id] = order
            self._next_id += 1
            return order

    def _checked(self, facts: Sequence[str], priority: int,
                 deadline: Optional[float]) -> Tuple[str, ...]:
        if isinstance(facts, str) or not isinstance(facts, (list, tuple)):
            raise GoalRequestError("facts: a list of PDDL atoms, got %s" % type(facts).__name__)
        if not facts:
            raise GoalRequestError("facts: empty (an order needs at least one goal fact)")
        if len(facts) > self.max_facts:
            raise GoalRequestError("facts: %d of them (at most %d per order)"
                                   % (len(facts), self.max_facts))
        if isinstance(priority, bool) or not isinstance(priority, int) \
                or abs(priority) > self.max_priority:
            raise GoalRequestError("priority: an integer within +-%d, got %r"
                                   % (self.max_priority, priority))
        if deadline is not None and (isinstance(deadline, bool) or
                                     not isinstance(deadline, (int, float)) or
                                     not math.isfinite(deadline) or deadline <= 0):
            raise GoalRequestError("deadline: seconds from now, finite and above 0, got %r"
                                   % (deadline,))
        out: List[str] = []
        for i, text in enumerate(facts):
            if not isinstance(text, str):
                raise GoalRequestError("facts[%d]: a PDDL atom as text, got %s"
                                       % (i, type(text).__name__))
            try:
                fact = self.check(text)
            except ValueError as e:
                raise GoalRequestError("facts[%d] %s: %s" % (i, text.strip()[:80], e)) from None
            if fact in out:
                raise GoalRequestError("facts[%d]: %s twice" % (i, fact))
            out.append(fact)
        return tuple(out)

    # --- the mission's side ---------------------------------------------------------------
    def queued(self) -> List[GoalOrder]:
        """The orders waiting for a plan, highest priority first, then first come."""
        with self._lock:
            waiting = [o for o in self._orders.values() if o.state is GoalState.QUEUED]
        return sorted(waiting, key=lambda o: (-o.priority, o.id))

    def planned(self, ids: Sequence[int], plan: int) -> None:
        """The queued orders `ids` are in plan `plan` (checked whole first)."""
        with self._lock:
            orders = self._in_state(ids, (GoalState.QUEUED,))
            for o in orders:
                o.state, o.plan, o.attempts = GoalState.PLANNED, plan, o.attempts + 1

    def running(self, plan: int) -> List[GoalOrder]:
        """Plan `plan` is dispatched: its planned orders run."""
        with self._lock:
            orders = [o for o in self._orders.values()
                      if o.state is GoalState.PLANNED and o.plan == plan]
            for o in orders:
                o.state = GoalState.RUNNING
            return orders

    def requeue(self, plan: int, reason: str) -> List[GoalOrder]:
        """Plan `plan` failed: its open orders wait for another plan (ids kept); an order that
        was in max_attempts plans fails instead. Returns the orders changed."""
        with self._lock:
            orders = [o for o in self._orders.values()
                      if o.state in (GoalState.PLANNED, GoalState.RUNNING) and o.plan == plan]
            for o in orders:
                if o.attempts >= self.max_attempts:
                    self._finish(o, GoalState.FAILED, "%s (in %d plans, none achieved it)"
                                 % (reason, o.attempts))
                else:
                    o.state, o.reason = GoalState.QUEUED, reason
            return orders

    def note(self, ids: Sequence[int], reason: str) -> None:
        """Why the queued orders `ids` still wait (checked whole first); their state is kept."""
        with self._lock:
            for o in self._in_state(ids, (GoalState.QUEUED,)):
                o.reason = reason

    def fail(self, ids: Sequence[int], reason: str) -> None:
        """The open orders `ids` cannot be achieved (checked whole first), for `reason`."""
        with self._lock:
            for o in self._in_state(ids, OPEN):
                self._finish(o, GoalState.FAILED, reason)

    def reach(self, facts: Iterable[str]) -> None:
        """`facts` (canonical atoms) hold at this instant, if only briefly: an action's effects
        just made them true. An open order counts each of its facts among them as achieved,
        whatever later actions do (a robot sent to a waypoint may leave it for its next order
        before anyone looks)."""
        now = set(facts)
        with self._lock:
            for o in self._orders.values():
                if o.state in OPEN:
                    o.reached.update(f for f in o.facts if f in now)

    def refresh(self, holds: Callable[[str], bool]) -> List[GoalOrder]:
        """Close the open orders whose facts all hold now or were reached (achieved) or whose
        deadline has passed (failed); returns them."""
        now = self.clock()
        closed = []
        with self._lock:
            for o in self._orders.values():
                if o.state not in OPEN:
                    continue
                if all(f in o.reached or holds(f) for f in o.facts):
                    self._finish(o, GoalState.ACHIEVED, "")
                elif o.deadline is not None and now > o.deadline:
                    self._finish(o, GoalState.FAILED, "deadline passed (%.1f s after it came)"
                                 % (o.deadline - o.received))
                else:
                    continue
                closed.append(o)
        return closed

    def status(self) -> List[Dict[str, object]]:
        with self._lock:
            return [self._orders[i].as_dict() for i in sorted(self._orders)]

    def get(self, order_id: int) -> GoalOrder:
        with self._lock:
            if order_id not in self._orders:
                raise KeyError("no goal order %r" % (order_id,))
            return self._orders[order_id]

    # --- helpers --------------------------------------------------------------------------
    def _in_state(self, ids: Sequence[int], states: Sequence[GoalState]) -> List[GoalOrder]:
        orders = []
        for i in ids:
            o = self._orders.get(i)
            if o is None:
                raise GoalRequestError("no goal order %r" % (i,))
            if o.state not in states:
                raise GoalRequestError("goal order %d is %s, not %s" % (
                    i, o.state.value, " or ".join(s.value for s in states)))
            orders.append(o)
        return orders

    def _finish(self, order: GoalOrder, state: GoalState, reason: str) -> None:
        order.state, order.reason, order.finished = state, reason, self.clock()
