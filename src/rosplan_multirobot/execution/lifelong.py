"""Orders handed to a running fleet, each as two goals for one robot (issue 30).

An execution/fleet.GoalFeed: as orders (scenario/orders.Order) arrive in sim time, it gives each
to a robot as its pickup and then its drop waypoint, by one of two policies:

- SPLICE (what rosplan_mission does with ~splice_goals true): an order goes at once to the
  nearest idle robot; with none idle it waits, oldest first, for the first robot to become idle.
- WAIT_FOR_PLAN (the baseline, ~splice_goals false): orders arriving while a batch runs wait;
  once every robot of the batch has finished, the waiting orders are given out together, the
  oldest first, one per robot, the nearest robot-order pairs first (the rest wait for the
  next batch). Robots outside the batch stand idle meanwhile, as a mission without splicing
  leaves them until its plan ends.

"Nearest" is the grid distance (World.move_distances, every door open) from the robot's cell to
the pickup. A robot is idle when it has no order and stands with no goal; a robot that failed
(its goto gave up with no replan left) takes no order, and the order it had is failed.
Per order the feed records when it was given out and completed (the robot reached its drop), and
per control tick which robots were busy (with an order, or driving a yield move) for the
utilisation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Set, Tuple

from ..scenario.orders import Order
from ..world import World
from .fleet import AgentState, FleetRun

SPLICE = "splice"
WAIT_FOR_PLAN = "wait_for_plan"
POLICIES = (SPLICE, WAIT_FOR_PLAN)

Cell = Tuple[int, int]


@dataclass
class OrderRecord:
    order: Order
    robot: Optional[str] = None
    assigned: Optional[float] = None     # s of sim time it was given to its robot
    completed: Optional[float] = None    # s of sim time its robot reached the drop
    failed: str = ""                     # why its robot gave up


@dataclass
class FeedSummary:
    orders: int                          # arrived before the run ended
    completed: int
    failed: int
    waiting: int                         # arrived, never given out
    in_progress: int                     # given out, not completed when the run ended
    order_to_completion: List[float] = field(default_factory=list)   # s, per completed order
    busy_robot_seconds: float = 0.0
    robot_seconds: float = 0.0

    @property
    def utilisation(self) -> float:
        return self.busy_robot_seconds / self.robot_seconds if self.robot_seconds else math.nan


class OrderFeed:
    """The GoalFeed of an order stream under `policy` (SPLICE or WAIT_FOR_PLAN)."""

    def __init__(self, world: World, orders: Sequence[Order], policy: str,
                 control_period: float):
        if policy not in POLICIES:
            raise ValueError("policy: expected one of %s, got %r" % (", ".join(POLICIES), policy))
        for o in orders:
            for w in (o.pickup, o.drop):
                if w not in world.waypoints:
                    raise ValueError("%s: unknown waypoint %r in world %s" % (o.name, w, world.name))
        self.world, self.policy, self.period = world, policy, control_period
        self.records = [OrderRecord(o) for o in sorted(orders, key=lambda o: o.arrival)]
        self._next = 0                           # index of the next order to arrive
        self._waiting: List[OrderRecord] = []    # arrived, not given out, oldest first
        self._holding: Dict[str, OrderRecord] = {}     # robot -> the order it works on
        self._batch: Set[str] = set()            # WAIT_FOR_PLAN: robots of the running batch
        self._distances: Dict[Cell, Dict[Cell, int]] = {}
        self.busy_ticks = 0
        self.robot_ticks = 0
        self.batches = 0
        self.idle_while_waiting = 0              # ticks an idle robot saw an order waiting
        self.failed_robots: List[str] = []       # robots that gave up with an order

    # --- GoalFeed ------------------------------------------------------------------------
    def tick(self, run: FleetRun, now: float) -> None:
        while self._next < len(self.records) and self.records[self._next].order.arrival <= now:
            self._waiting.append(self.records[self._next])
            self._next += 1
        self._finish(run, now)
        idle = self._idle(run)
        # the baseline gives nothing out while a robot of its running batch works
        may_give = self.policy == SPLICE or not self._batch
        chosen = self._waiting[:len(idle)] if may_give else []
        if chosen:
            self._give(run, now, chosen, idle)
        idle = self._idle(run)
        if idle and self._waiting and self.policy == SPLICE:
            self.idle_while_waiting += 1
        robots = run.robots()
        self.robot_ticks += len(robots)
        self.busy_ticks += sum(1 for r in robots if r in self._holding
                               or run.state_of(r) not in (AgentState.IDLE, AgentState.FAILED))

    def done(self, now: float) -> bool:
        return self._next >= len(self.records) and not self._waiting and not self._holding

    # --- allocation ----------------------------------------------------------------------
    def _finish(self, run: FleetRun, now: float) -> None:
        for robot, rec in list(self._holding.items()):
            state = run.state_of(robot)
            if state is AgentState.FAILED:
                rec.failed = run.failures.get(robot, "failed")
                self.failed_robots.append(robot)
            elif state is AgentState.IDLE and run.goals_left(robot) == 0:
                rec.completed = run.arrivals.get(robot, now)
            else:
                continue
            del self._holding[robot]
            self._batch.discard(robot)

    def _idle(self, run: FleetRun) -> List[str]:
        return [r for r in run.robots() if r not in self._holding
                and run.state_of(r) is AgentState.IDLE and run.goals_left(r) == 0]

    def _distance(self, run: FleetRun, robot: str, waypoint: str) -> float:
        target = self.world.waypoints[waypoint]
        if target not in self._distances:
            self._distances[target] = self.world.move_distances(target)
        x, y, _ = run.sim.pose(robot)
        return self._distances[target].get(self.world.cell_of(x, y), math.inf)

    def _give(self, run: FleetRun, now: float, chosen: List[OrderRecord], idle: List[str]) -> None:
        """Each chosen order to one idle robot: the nearest robot-order pairs first (ties: the
        older order, then the robot's name)."""
        pairs = sorted((self._distance(run, r, rec.order.pickup), k, r)
                       for k, rec in enumerate(chosen) for r in idle)
        given: Set[int] = set()
        taken: Set[str] = set()
        for _, k, robot in pairs:
            if k in given or robot in taken:
                continue
            rec = chosen[k]
            w = self.world.waypoints
            run.add_goals(robot, [w[rec.order.pickup], w[rec.order.drop]], now)
            rec.robot, rec.assigned = robot, now
            self._holding[robot] = rec
            given.add(k)
            taken.add(robot)
        self._waiting = [rec for rec in self._waiting if rec.assigned is None]
        if self.policy == WAIT_FOR_PLAN:
            self._batch = set(taken)
            self.batches += 1

    # --- results -------------------------------------------------------------------------
    def summary(self, until: float, robots: int) -> FeedSummary:
        """The orders that arrived before `until` s; robot time is `robots` x `until` (a run
        that ended early, every order done, had its robots idle for the rest)."""
        arrived = [r for r in self.records if r.order.arrival < until]
        done = [r for r in arrived if r.completed is not None]
        return FeedSummary(
            orders=len(arrived), completed=len(done),
            failed=sum(1 for r in arrived if r.failed),
            waiting=sum(1 for r in arrived if r.assigned is None),
            in_progress=sum(1 for r in arrived if r.assigned is not None
                            and r.completed is None and not r.failed),
            order_to_completion=[r.completed - r.order.arrival for r in done
                                 if r.completed is not None],
            busy_robot_seconds=self.busy_ticks * self.period,
            robot_seconds=max(self.robot_ticks * self.period, robots * until))
