"""A fleet of goto tasks executed against a Navigator in the Bullet simulator core, without ROS:
what the robots' goto_waypoint interfaces and nav_multirobot do in a mission, in one loop, for
tests and benchmarks (execution/simulated.run_fleet drives it).

Each robot works through its list of goals. For a goal it asks the navigator for a path (robots
asking at the same tick are planned as one batch, as nav_multirobot's batch window does), follows
it with its path follower (cells or timed poses, as the navigator's path kind says) on the shared
PlanBoard, and reports each step reached `report_delay` seconds later to the board and the
navigator (as /sub_goal_achieved does). A failed drive or a refused path is repaired locally by
the goto's policy (execution/repair.py): the robot comes to rest, stands there (Navigator.park),
and asks again from there. When the policy gives up, the goal is handed out again after a pause
(what the mission does when it replans), up to `replans` times for the whole fleet. Robots given
a yield move drive it when they stand (idle, or waiting to ask again). `fail_drives` stops a
robot half-way on its N-th drive (the goto's injected failure).

A GoalFeed (execution/lifelong.py's order allocator) makes the mission one that runs on: at every
control tick it may hand robots more goals (FleetRun.add_goals), and the run does not end while
the feed has goals to come.
"""
from __future__ import annotations

import math
import random
import time
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Callable, Dict, List, Optional, Protocol, Sequence, Tuple

from ..angles import heading_of_yaw
from ..nav.navigator import Cell, NavAnswer, Navigator, Outcome, PathKind, PlanRequest
from .controller import RUNNING, SUCCEEDED, ControllerGains, FollowerBase, PathFollower
from .repair import DriveFailure, RepairPolicy, path_timeout
from .sync import PlanBoard, Step
from .timed import TimedPathFollower


class AgentState(Enum):
    ASKING = "asking"            # wants a path for its current goal
    DRIVING = "driving"          # follows a path to its goal
    YIELDING = "yielding"        # follows a yield move
    QUEUEING = "queueing"        # drives to its waiting place at a busy goal (nav/queues.py)
    STOPPING = "stopping"        # a drive failed: coming to rest before it parks
    WAITING = "waiting"          # a repair pause before asking again
    IDLE = "idle"                # no goal left
    FAILED = "failed"            # gave up, no replan left


@dataclass
class FleetOptions:
    control_period: float = 0.05         # s of sim time between follower ticks (20 Hz)
    report_delay: float = 0.1            # s before a reached step is known to the others
    physics_step: float = 0.01
    until: float = 600.0                 # s of sim time at most
    speed: float = 0.5                   # m/s, the robots' nominal maximum speed
    speed_factors: Dict[str, float] = field(default_factory=dict)
    block_timeout: float = 30.0
    parked_timeout: float = 5.0
    policy: RepairPolicy = field(default_factory=RepairPolicy)
    budget: Optional[float] = 300.0      # s an action may take, repairs included
    path_timeout_factor: float = 3.0
    path_timeout_margin: float = 20.0
    replans: int = 3                     # goals handed out again for the whole fleet
    replan_pause: float = 2.0            # s before a goal is handed out again
    rest_time: float = 0.5               # s a stopped robot is given to come to rest
    fail_drives: Dict[str, int] = field(default_factory=dict)
    sync_distance: float = 0.44
    robot_radius: float = 0.18


@dataclass
class FleetReport:
    arrived: Dict[str, bool]
    arrivals: Dict[str, float]           # s of sim time the robot reached its last goal
    failures: Dict[str, str]
    robot_robot: int
    robot_wall: int
    min_robot_gap: Optional[float]
    repairs: int                         # local repairs (asking again after a failure)
    replans: int                         # goals handed out again after a goto gave up
    yields: int                          # yield moves driven
    requests: int                        # plan requests (batched ones counted one by one)
    planning_seconds: List[float]        # wall s per request (a batch's time shared out)
    sim_time: float
    contacts: List[Tuple[float, str, str]] = field(default_factory=list)   # robot-robot ones
    queued: int = 0                      # answers that queued a robot at a busy goal

    @property
    def all_arrived(self) -> bool:
        return all(self.arrived.values())

    @property
    def makespan(self) -> float:
        return max(self.arrivals.values(), default=math.nan) if self.all_arrived else math.nan


class GoalFeed(Protocol):
    """Goals that arrive while the fleet runs."""

    def tick(self, run: "FleetRun", now: float) -> None:
        """Called at every control tick before the robots are; may call run.add_goals."""

    def done(self, now: float) -> bool:
        """No goal is to come any more: the run may end once every robot is idle."""


class _Agent:
    def __init__(self, name: str, goals: Sequence[Cell]):
        self.name = name
        self.goals = list(goals)
        self.state = AgentState.ASKING if self.goals else AgentState.IDLE
        self.follower: Optional[FollowerBase] = None
        self.after_yield = AgentState.IDLE
        self.attempt = 0
        self.since = 0.0                 # when the current goal was handed out
        self.wake = 0.0                  # WAITING until / STOPPING until
        self.drives = 0
        self.stop_at: Optional[int] = None
        self.limit = 0.0
        self.started = 0.0
        self.last_failure: Optional[DriveFailure] = None
        self.last_reason = ""
        self.pending_yield: Optional[List[Step]] = None
        self.stopping_yield = False
        self.queued_since: Optional[float] = None   # when nav first queued it for this goal


def to_steps(answer_steps: Sequence[Any]) -> List[Step]:
    return [Step(s.step, s.x, s.y, s.heading, s.move, s.time, s.pose) for s in answer_steps]


class FleetRun:
    """The loop's state; run_fleet creates one and runs it to the end."""

    def __init__(self, sim: Any, world: Any, navigator: Navigator, goals: Dict[str, Sequence[Cell]],
                 options: FleetOptions, clock: Callable[[], float] = time.perf_counter,
                 feed: Optional[GoalFeed] = None):
        self.sim, self.world, self.nav, self.options, self.clock = (sim, world, navigator,
                                                                    options, clock)
        self.feed = feed
        self.board = PlanBoard()
        self.agents = {name: _Agent(name, g) for name, g in goals.items()}
        self.pending: List[Tuple[float, str, float, Cell]] = []    # (due, robot, step, cell)
        self.repairs = self.replans = self.yields = self.requests = self.queued = 0
        self.replans_left = options.replans
        self.planning: List[float] = []
        self.arrivals: Dict[str, float] = {}
        self.failures: Dict[str, str] = {}
        for name in self.agents:
            x, y, yaw = sim.pose(name)
            answer = navigator.park(name, (x, y, yaw))
            self._publish_standing(name, answer)

    # --- the loop ------------------------------------------------------------------------
    def run(self) -> FleetReport:
        opt, sim = self.options, self.sim
        every = max(1, int(round(opt.control_period / opt.physics_step)))
        k = 0
        while sim.time < opt.until:
            now = sim.time
            self._deliver(now)
            if k % every == 0:
                if self.feed is not None:
                    self.feed.tick(self, now)
                self._tick(now)
                if all(a.state in (AgentState.IDLE, AgentState.FAILED)
                       for a in self.agents.values()) \
                        and (self.feed is None or self.feed.done(now)):
                    break
            sim.step()
            k += 1
        for a in self.agents.values():
            if a.state not in (AgentState.IDLE, AgentState.FAILED):
                self.failures.setdefault(a.name, "still %s after %.0f s" % (a.state.value,
                                                                             opt.until))
        s = sim.contacts.summary()
        return FleetReport({n: a.state is AgentState.IDLE and n not in self.failures
                            for n, a in self.agents.items()},
                           self.arrivals, self.failures, s["robot_robot"], s["robot_wall"],
                           s["min_robot_distance"], self.repairs, self.replans, self.yields,
                           self.requests, self.planning, sim.time,
                           [(c.stamp, c.body_a, c.body_b) for c in sim.contacts.events
                            if c.robot_robot], self.queued)

    # --- goals that arrive while it runs (a GoalFeed) --------------------------------------
    def robots(self) -> List[str]:
        return sorted(self.agents)

    def state_of(self, robot: str) -> AgentState:
        return self.agents[robot].state

    def goals_left(self, robot: str) -> int:
        return len(self.agents[robot].goals)

    def add_goals(self, robot: str, cells: Sequence[Cell], now: float) -> None:
        """Append goals to `robot`'s list; an idle robot asks for a path at this tick, one idle
        but driving a yield move when that ends. ValueError (nothing changed) for an unknown or
        failed robot, no goal or a goal off the map or on a wall."""
        a = self.agents.get(robot)
        if a is None:
            raise ValueError("add_goals: unknown robot '%s' (fleet: %s)"
                             % (robot, ", ".join(sorted(self.agents))))
        if a.state is AgentState.FAILED:
            raise ValueError("add_goals: %s has failed (%s) and takes no goal"
                             % (robot, self.failures.get(robot, a.last_reason)))
        if not cells:
            raise ValueError("add_goals: no goal given for %s" % robot)
        walls = [c for c in cells if self.world.is_wall(c)]
        if walls:
            raise ValueError("add_goals: goal cell(s) %s of %s are off the map or on a wall of %s"
                             % (", ".join(map(str, walls)), robot, self.world.name))
        a.goals.extend(cells)
        yielding_idle = a.after_yield is AgentState.IDLE and (
            a.state is AgentState.YIELDING or (a.state is AgentState.STOPPING and a.stopping_yield))
        if a.state is AgentState.IDLE:
            a.state, a.attempt = AgentState.ASKING, 0
        elif yielding_idle:
            a.after_yield, a.attempt = AgentState.ASKING, 0
        else:
            return                       # busy: the goals wait their turn in its list
        a.since = now

    def _deliver(self, now: float) -> None:
        if not self.pending:
            return
        due = [p for p in self.pending if p[0] <= now]
        if not due:
            return
        self.pending = [p for p in self.pending if p[0] > now]
        for _, robot, step, cell in due:
            self.board.report(robot, step, cell)
            self.nav.progress(robot, cell, int(step))   # a reached step: a whole tick

    def _tick(self, now: float) -> None:
        for a in self.agents.values():
            if a.state in (AgentState.WAITING, AgentState.IDLE, AgentState.ASKING) \
                    and a.pending_yield:
                self._start_yield(a, now)
            if a.state is AgentState.WAITING and now >= a.wake:
                a.state = AgentState.ASKING
        asking = [a for a in self.agents.values() if a.state is AgentState.ASKING]
        if asking:
            self._plan(asking, now)
        for a in self.agents.values():
            if a.state in (AgentState.DRIVING, AgentState.YIELDING, AgentState.QUEUEING):
                self._drive(a, now)
            elif a.state is AgentState.STOPPING and now >= a.wake:
                self._stopped(a, now)
            else:
                self.sim.set_command(a.name, 0.0, 0.0)

    # --- planning ------------------------------------------------------------------------
    def _request(self, a: _Agent) -> PlanRequest:
        x, y, yaw = self.sim.pose(a.name)
        heading = heading_of_yaw(yaw)
        return PlanRequest(a.name, self.world.cell_of(x, y), heading, a.goals[0])

    def _plan(self, asking: List[_Agent], now: float) -> None:
        requests = [self._request(a) for a in asking]
        began = self.clock()
        answers = (self.nav.plan_batch(requests) if len(requests) > 1
                   else [self.nav.plan(requests[0])])
        spent = (self.clock() - began) / len(requests)
        self.planning.extend([spent] * len(requests))
        self.requests += len(requests)
        for a, answer in zip(asking, answers, strict=True):
            if answer.success or (answer.outcome is Outcome.QUEUED and answer.steps):
                a.pending_yield = None        # its own path replaced a yield move at nav
        for a, answer in zip(asking, answers, strict=True):
            self._yields(answer)
            self.queued += answer.outcome is Outcome.QUEUED
            if answer.success:
                a.queued_since = None
                self._start(a, to_steps(answer.steps), AgentState.DRIVING, now)
            elif answer.outcome is Outcome.QUEUED and answer.steps:
                a.queued_since = now if a.queued_since is None else a.queued_since
                a.last_failure, a.last_reason = DriveFailure.NO_PATH, answer.message
                self._start(a, to_steps(answer.steps), AgentState.QUEUEING, now)
            else:
                a.last_failure, a.last_reason = DriveFailure.NO_PATH, answer.message
                self._repair(a, now, answer)

    def _yields(self, answer: NavAnswer) -> None:
        for robot, steps in answer.yields.items():
            other = self.agents.get(robot)
            if other is None:
                continue
            path = to_steps(steps)
            self.board.set_path(robot, path)       # every board learns it from nav at once
            other.pending_yield = path

    def _start_yield(self, a: _Agent, now: float) -> None:
        path, a.pending_yield = a.pending_yield, None
        assert path is not None, "a yield starts only when one is pending"
        a.after_yield = a.state
        self.yields += 1
        self._start(a, path, AgentState.YIELDING, now)

    def _follower(self, a: _Agent, steps: List[Step]) -> FollowerBase:
        opt = self.options
        gains = ControllerGains(max_linear=opt.speed * opt.speed_factors.get(a.name, 1.0))
        if self.nav.path_kind is PathKind.TIMED_POSES:
            return TimedPathFollower(a.name, steps, self.board, gains, opt.block_timeout,
                                     opt.sync_distance, parked_timeout=opt.parked_timeout)
        return PathFollower(a.name, steps, self.world.cell_center, self.board, gains,
                            opt.block_timeout, opt.parked_timeout)

    def _start(self, a: _Agent, steps: List[Step], state: AgentState, now: float) -> None:
        self.board.set_path(a.name, steps)
        a.follower = self._follower(a, steps)
        a.state = state
        a.drives += 1
        a.stop_at = len(steps) // 2 if self.options.fail_drives.get(a.name) == a.drives else None
        a.limit = path_timeout(steps[-1].time, self.options.path_timeout_factor,
                               self.options.path_timeout_margin)
        a.started = now

    # --- driving -------------------------------------------------------------------------
    def _drive(self, a: _Agent, now: float) -> None:
        f = a.follower
        assert f is not None, "a driving agent has a follower"
        if a.limit > 0 and now - a.started > a.limit:
            f.cancel("path not done after %.1f s" % a.limit, DriveFailure.PATH_TIMEOUT)
        if a.stop_at is not None and f.index >= a.stop_at:
            f.cancel("stopped on its way (injected failure)", DriveFailure.STOPPED)
        tick = f.tick(self.sim.pose(a.name), now)
        for s in tick.reached:
            self.pending.append((now + self.options.report_delay, a.name, s.step, s.cell))
        if tick.status is RUNNING:
            self.sim.set_command(a.name, tick.linear, tick.angular)
            return
        self.sim.set_command(a.name, 0.0, 0.0)
        if tick.status is SUCCEEDED:
            if a.state is AgentState.YIELDING:
                a.state = a.after_yield
                return
            if a.state is AgentState.QUEUEING:     # at its waiting place: ask again later
                a.state, a.wake = AgentState.WAITING, now + self.options.policy.queued_delay
                return
            a.goals.pop(0)
            a.attempt = 0
            if a.goals:
                a.state, a.since = AgentState.ASKING, now
            else:
                a.state = AgentState.IDLE
                self.arrivals[a.name] = now
            return
        a.last_failure, a.last_reason = f.failure or DriveFailure.CANCELLED, f.reason
        a.stopping_yield = a.state is AgentState.YIELDING
        a.state, a.wake = AgentState.STOPPING, now + self.options.rest_time

    def _stopped(self, a: _Agent, now: float) -> None:
        """A failed drive has come to rest: stand there, then repair."""
        x, y, yaw = self.sim.pose(a.name)
        self._publish_standing(a.name, self.nav.park(a.name, (x, y, yaw)))
        if a.stopping_yield:                # a failed yield move: the robot just stands
            a.state = a.after_yield
            return
        self._repair(a, now, None)

    def _publish_standing(self, robot: str, answer: NavAnswer) -> None:
        if answer.steps:
            self.board.set_path(robot, to_steps(answer.steps[:1]))

    def _repair(self, a: _Agent, now: float, answer: Optional[NavAnswer]) -> None:
        queued = answer is not None and answer.outcome is Outcome.QUEUED
        if queued:
            a.queued_since = now if a.queued_since is None else a.queued_since
        else:
            a.attempt += 1                 # a turn to wait for is no failed attempt
        assert a.last_failure is not None, "repair follows a failure"
        deadline = None if self.options.budget is None else a.since + self.options.budget
        decision = self.options.policy.decide(
            a.last_failure, answer.outcome if answer is not None else None, a.attempt, now,
            deadline, now - a.queued_since if a.queued_since is not None else 0.0)
        if decision.retry:
            self.repairs += 1
            a.state, a.wake = AgentState.WAITING, now + decision.delay
            return
        if self.replans_left > 0:
            self.replans_left -= 1
            self.replans += 1
            a.attempt, a.queued_since = 0, None
            a.since = now + self.options.replan_pause
            a.state, a.wake = AgentState.WAITING, now + self.options.replan_pause
            return
        a.state = AgentState.FAILED
        self.failures[a.name] = "%s (%s)" % (a.last_reason, decision.reason)


@dataclass(frozen=True)
class Mission:
    starts: Dict[str, Tuple[Cell, int]]      # robot -> (cell, grid heading)
    goals: Dict[str, List[Cell]]             # robot -> the cells of its goals, in order


def random_mission(world: Any, robots: int, rng: random.Random, goals_per_robot: int = 1,
                   swap_share: float = 0.3) -> Mission:
    """`robots` robots on distinct cells of waypoint slots, each sent to `goals_per_robot`
    waypoints: about `swap_share` of them to where another robot starts (swaps, rotations), the
    others to random waypoints, several robots to one waypoint allowed (as many as it has
    slots)."""
    from ..nav.slots import waypoint_slots
    slots = {name: waypoint_slots(world, name) for name in sorted(world.waypoints)}
    cells = sorted({c for cs in slots.values() for c in cs})
    if robots > len(cells):
        raise ValueError("%d robots do not fit on the %d slot cells of %s"
                         % (robots, len(cells), world.name))
    names = ["robot%d" % (i + 1) for i in range(robots)]
    start_cells = rng.sample(cells, robots)
    starts = {n: (c, rng.randrange(4)) for n, c in zip(names, start_cells, strict=True)}
    of_cell = {c: n for n, cs in slots.items() for c in cs if c == world.waypoints[n]}
    start_waypoints = [of_cell[c] for c in start_cells if c in of_cell]
    load = {n: 0 for n in slots}
    goals: Dict[str, List[Cell]] = {}
    for n in names:
        chosen = []
        for _ in range(goals_per_robot):
            pool = start_waypoints if start_waypoints and rng.random() < swap_share else list(slots)
            free = [w for w in pool if load[w] < len(slots[w])] or \
                [w for w in slots if load[w] < len(slots[w])]
            w = rng.choice(free)
            load[w] += 1
            chosen.append(world.waypoints[w])
        goals[n] = chosen
    return Mission(starts, goals)
