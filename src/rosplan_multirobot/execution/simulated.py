"""Run path followers against the Bullet simulator core, without ROS: the benchmarks' way of
measuring what the robots' executor does with a plan (robots slower or faster than planned, a
control loop with a period, progress reports that arrive late), the contacts counted by the
simulator.

Each follower (controller.PathFollower for grid paths, timed.TimedPathFollower for timed poses)
ticks every `control_period` seconds of simulated time on its robot's true pose and commands
the simulated drive; what it reaches is reported on the shared PlanBoard `report_delay` seconds
later, as /sub_goal_achieved would be.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple

from ..angles import yaw_of_heading
from ..world import World
from .controller import RUNNING, SUCCEEDED, FollowerBase, FollowerStatus
from .sync import Cell, PlanBoard


@dataclass
class ExecutionReport:
    statuses: Dict[str, FollowerStatus]
    reasons: Dict[str, str]
    arrivals: Dict[str, float]          # s of simulated time at which a robot succeeded
    robot_robot: int
    robot_wall: int
    min_robot_gap: Optional[float]      # m between discs
    sim_time: float

    @property
    def all_arrived(self) -> bool:
        return all(s == SUCCEEDED for s in self.statuses.values())

    @property
    def makespan(self) -> float:
        return max(self.arrivals.values(), default=math.nan)


def run_followers(world: World, followers: Dict[str, FollowerBase], board: PlanBoard,
                  starts: Dict[str, Tuple[float, float, float]], robot_radius: float = 0.18,
                  control_period: float = 0.05, report_delay: float = 0.1,
                  physics_step: float = 0.01, until: float = 300.0) -> ExecutionReport:
    from ..sim import DriveLimits, RobotSpec, SimConfig, Simulator  # pybullet only when used

    names = sorted(followers)
    specs = [RobotSpec(n, *starts[n]) for n in names]
    # the followers' own gains carry each robot's speed; the drive only limits acceleration
    config = SimConfig(physics_step=physics_step, robot_radius=robot_radius,
                       limits=DriveLimits(max_linear_speed=2.0, max_angular_speed=6.0))
    pending: List[Tuple[float, str, float, Cell]] = []     # (time due, robot, step, cell)
    arrivals: Dict[str, float] = {}
    every = max(1, int(round(control_period / physics_step)))
    with Simulator(world, specs, config) as sim:
        k = 0
        while sim.time < until:
            now = sim.time
            if pending:
                due = [p for p in pending if p[0] <= now]
                pending = [p for p in pending if p[0] > now]
                for _, robot, step, cell in due:
                    board.report(robot, step, cell)
            if k % every == 0:
                for n in names:
                    f = followers[n]
                    if f.status != RUNNING:
                        sim.set_command(n, 0.0, 0.0)
                        continue
                    tick = f.tick(sim.pose(n), now)
                    for s in tick.reached:
                        pending.append((now + report_delay, n, s.step, s.cell))
                    if tick.status == SUCCEEDED:
                        arrivals[n] = now
                    sim.set_command(n, tick.linear, tick.angular)
                if all(followers[n].status != RUNNING for n in names):
                    break
            sim.step()
            k += 1
        contacts = sim.contacts.summary()
        return ExecutionReport({n: followers[n].status for n in names},
                               {n: followers[n].reason for n in names}, arrivals,
                               contacts["robot_robot"], contacts["robot_wall"],
                               contacts["min_robot_distance"], sim.time)


def run_fleet(world: Any, navigator: Any, mission: Any, options: Optional[Any] = None,
              clock: Optional[Callable[[], float]] = None, feed: Optional[Any] = None) -> Any:
    """Execute `mission` (execution/fleet.Mission: start cells and goal cells per robot) with
    `navigator` in the simulator core; an execution/fleet.FleetReport. `feed` (an
    execution/fleet.GoalFeed) hands robots goals while it runs."""
    import time as _time

    from ..sim import DriveLimits, RobotSpec, SimConfig, Simulator  # pybullet only when used
    from .fleet import FleetOptions, FleetRun
    options = options or FleetOptions()
    specs = []
    for robot in sorted(mission.starts):
        cell, heading = mission.starts[robot]
        x, y = world.cell_center(cell)
        specs.append(RobotSpec(robot, x, y, yaw_of_heading(heading)))
    config = SimConfig(physics_step=options.physics_step, robot_radius=options.robot_radius,
                       limits=DriveLimits(max_linear_speed=2.0, max_angular_speed=6.0))
    with Simulator(world, specs, config) as sim:
        for door in world.doors:          # the doors stand as the navigator has them
            sim.set_door(door, door in navigator.open_doors)
        navigator.clock = lambda: sim.time
        return FleetRun(sim, world, navigator, mission.goals, options,
                        clock or _time.perf_counter, feed).run()
