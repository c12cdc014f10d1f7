"""Drive timed trajectories in the Bullet simulator core and count contacts: the collision metric
of the roadmap benchmark (bench/roadmap.py) and its tests, for any backend whose answer is timed
poses. It sits above the planner (it drives the simulator and the executor's tracking law), not
inside nav/.

Each robot tracks its reference pose with the tracking law of execution/tracking.py (the one
the robots' path executor uses): feedforward from the trajectory's derivative plus feedback.
Acceleration limits are raised for this ("kinematic" driving): the planners assume a robot
starts and stops at full speed, and the metric is about the plans, not about a velocity profile.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Optional

from rosplan_multirobot.execution.tracking import TrackingGains, reference_velocity, tracking_command
from rosplan_multirobot.nav.roadmap.trajectory import Trajectory
from rosplan_multirobot.world import World


@dataclass
class DriveReport:
    contacts: int
    robot_robot: int
    robot_wall: int
    min_robot_gap: Optional[float]     # m between discs (centre distance minus both radii)
    max_tracking_error: float          # m, worst distance from the reference position
    sim_time: float


def drive_in_simulator(world: World, trajectories: Dict[str, Trajectory], robot_radius: float = 0.18,
                       physics_step: float = 0.01, tail: float = 1.0, gain_x: float = 2.0,
                       gain_y: float = 8.0, gain_yaw: float = 3.0) -> DriveReport:
    from rosplan_multirobot.sim import DriveLimits, RobotSpec, SimConfig, Simulator  # pybullet only when used

    names = sorted(trajectories)
    specs = []
    for n in names:
        x, y, yaw = trajectories[n].pose(trajectories[n].start_time)
        specs.append(RobotSpec(n, x, y, yaw))
    limits = DriveLimits(max_linear_speed=1.0, max_angular_speed=6.0,
                         max_linear_accel=1000.0, max_angular_accel=1000.0)
    config = SimConfig(physics_step=physics_step, limits=limits, robot_radius=robot_radius)
    start = min(t.start_time for t in trajectories.values())
    end = max(t.end_time for t in trajectories.values()) + tail
    worst = 0.0
    h = physics_step
    gains = TrackingGains(gain_x, gain_y, gain_yaw)
    with Simulator(world, specs, config) as sim:
        steps = int(math.ceil((end - start) / h))
        for k in range(steps):
            t = start + k * h
            for n in names:
                traj = trajectories[n]
                x, y, yaw = sim.pose(n)
                if t < traj.start_time:
                    sim.set_command(n, 0.0, 0.0)
                    continue
                ref = traj.pose(t + h)
                v_ref, w_ref = reference_velocity(ref, traj.pose(t + 2 * h), h)
                worst = max(worst, math.hypot(ref[0] - x, ref[1] - y))
                v, w = tracking_command((x, y, yaw), ref, v_ref, w_ref, gains)
                sim.set_command(n, v, w)
            sim.step()
        s = sim.contacts.summary()
        return DriveReport(s["contacts"], s["robot_robot"], s["robot_wall"],
                           s["min_robot_distance"], worst, sim.time)
