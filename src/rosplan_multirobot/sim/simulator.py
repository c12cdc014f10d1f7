"""The Bullet simulator core: a world's walls and doors as static boxes, TurtleBot-sized
differential-drive robots, a fixed physics step, odometry, and contact monitoring.

Robots are free rigid bodies without gravity (TurtleBot-sized: a 0.18 m radius disc in the
plane) whose velocity is set every step from the differential-drive model (velocity control). Bullet's solver then stops them at walls and closed
doors and lets them push each other; a robot is re-levelled if a contact ever tilts it, so motion
stays planar. Time is the step count times the physics step: the core never reads a clock, the
caller decides how fast to call step(). Same inputs, same results (deterministic broadphase, one
seeded generator for the odometry noise).
"""
from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from ..pddl.errors import clip
from ..world import World
from .contacts import ContactMonitor
from .drive import DiffDrive, DriveLimits
from .geometry import Point, circle_overlaps_rect, merge_cells, rect_extent
from .odometry import Odometry
from .spawn import RobotSpec

log = logging.getLogger(__name__)

HIDDEN_Z = -50.0        # where an open door's body waits, far below the robots
CONTACT_TOLERANCE = 1e-3   # m; Bullet also reports pairs that are merely within its margin
# Wall contacts tilt a robot by ~1e-4 rad a step; re-level only once the tilt reaches ~0.2 degrees
# (quaternion x/y components), since a reset also throws away Bullet's cached contacts.
LEVEL_TOLERANCE = 2e-3
# physics steps between two checks of every robot pair's distance (sim/simulator.py _check_gap)
GAP_HORIZON = 25


@dataclass(frozen=True)
class SimConfig:
    physics_step: float = 0.01
    limits: DriveLimits = field(default_factory=DriveLimits)
    robot_radius: float = 0.18        # TurtleBot 2
    robot_height: float = 0.4
    robot_mass: float = 6.3
    wall_height: float = 0.5
    odom_noise: float = 0.0
    odom_drift: float = 0.0
    seed: int = 0
    command_timeout: float = 0.0      # s of sim time without cmd_vel before a robot stops; 0 = off
    solver_iterations: int = 10
    contact_release: float = 0.2      # s apart before the same pair counts as a new contact


@dataclass(frozen=True)
class RobotStates:
    """Every robot's pose and body twist at one step, as arrays in the order of Simulator.names
    (copies: the simulator goes on stepping while a publisher packs them)."""
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    v: np.ndarray       # forward speed, m/s
    w: np.ndarray       # turn rate, rad/s


@dataclass(frozen=True)
class OdomState:
    x: float
    y: float
    yaw: float
    v: float
    w: float


class Simulator:
    def __init__(self, world: World, robots: Sequence[RobotSpec], config: SimConfig = SimConfig(),
                 gui: bool = False):
        if config.physics_step <= 0:
            raise ValueError("physics_step must be positive, got %r" % config.physics_step)
        self.world = world
        self.config = config
        self.specs = list(robots)
        self.names = [r.name for r in self.specs]
        self._index = {n: i for i, n in enumerate(self.names)}
        self.step_count = 0
        self.gui = bool(gui and os.environ.get("DISPLAY"))
        if gui and not self.gui:
            log.warning("gui requested but no DISPLAY; running headless (DIRECT)")
        self._bullet = bullet_client.BulletClient(
            connection_mode=pybullet.GUI if self.gui else pybullet.DIRECT)
        b = self._bullet
        # The per-step calls go to pybullet directly with this id: the client wrapper's
        # per-call attribute lookup costs more than some of the calls themselves.
        self._cid = b._client
        b.setGravity(0, 0, 0)
        b.setPhysicsEngineParameter(fixedTimeStep=config.physics_step,
                                    numSolverIterations=config.solver_iterations,
                                    deterministicOverlappingPairs=1,
                                    # Velocities are reset every step, so the default (0.2) lets
                                    # two robots pushing head-on sink ~7 cm into each other.
                                    erp=0.8, contactERP=0.8)
        self._body_names: Dict[int, str] = {}
        self._build_walls()
        self._build_doors()
        self._build_robots()
        n = len(self.specs)
        self.drive = DiffDrive(n, config.limits, config.command_timeout)
        self.odometry = Odometry(n, config.odom_noise, config.odom_drift, config.seed)
        self.contacts = ContactMonitor(config.contact_release)
        # Ground truth in plain lists (see Odometry for why not numpy).
        self._x = [r.x for r in self.specs]
        self._y = [r.y for r in self.specs]
        self._yaw = [r.yaw for r in self.specs]
        self._pair_i, self._pair_j = np.triu_indices(n, 1)
        top = max(self._body_names) + 1 if self._body_names else 0
        self._names_by_body = [self._body_names.get(i, "?") for i in range(top)]
        order = {name: k for k, name in enumerate(sorted(self.names))}
        self._robot_rank_by_body = [order.get(self._body_names[i], -1) if i in self._body_names else -1
                                    for i in range(top)]
        self._next_gap_check = 0
        # pairs that may beat the minimum distance record before step _near_until
        self._near_i, self._near_j = self._pair_i, self._pair_j
        self._near_until = 0
        self.history: Optional[List[Tuple[float, np.ndarray]]] = None
        self._record_every = 0

    # ---- construction -------------------------------------------------------------------
    def _box(self, centre: Sequence[float], half: Sequence[float], z_half: float, name: str) -> int:
        b = self._bullet
        shape = b.createCollisionShape(b.GEOM_BOX, halfExtents=[half[0], half[1], z_half])
        visual = b.createVisualShape(b.GEOM_BOX, halfExtents=[half[0], half[1], z_half],
                                     rgbaColor=[0.3, 0.3, 0.3, 1]) if self.gui else -1
        body = b.createMultiBody(0, shape, visual, [centre[0], centre[1], z_half])
        self._body_names[body] = name
        return int(body)

    def _build_walls(self) -> None:
        w = self.world
        self.wall_rects = merge_cells(w.walls) if w.walls else []
        for rect in self.wall_rects:
            centre, half = rect_extent(rect, w.resolution, w.origin)
            self._box(centre, half, self.config.wall_height / 2, "wall")

    def _build_doors(self) -> None:
        w = self.world
        self.door_open: Dict[str, bool] = {}
        # per door: (body, centre, half sizes) of each box
        self._door_boxes: Dict[str, List[Tuple[int, Point, Point]]] = {}
        for name, door in w.doors.items():
            boxes = []
            for rect in merge_cells(door.cells):
                centre, half = rect_extent(rect, w.resolution, w.origin)
                boxes.append((self._box(centre, half, self.config.wall_height / 2,
                                        "door_" + name), centre, half))
            self._door_boxes[name] = boxes
            self.door_open[name] = False
            self._place_door(name, door.initially_open)

    def _place_door(self, name: str, open_: bool) -> None:
        z = HIDDEN_Z if open_ else self.config.wall_height / 2
        for body, centre, _ in self._door_boxes[name]:
            self._bullet.resetBasePositionAndOrientation(body, [centre[0], centre[1], z],
                                                         [0, 0, 0, 1])
        self.door_open[name] = open_

    def _build_robots(self) -> None:
        b, c = self._bullet, self.config
        # A sphere of the robot's radius at mid height collides exactly like the cylinder in the
        # plane (every wall face, corner and other robot is met at the centre's height), and
        # Bullet's sphere contacts are analytic: ~30% faster steps and no tilting torques.
        shape = b.createCollisionShape(b.GEOM_SPHERE, radius=c.robot_radius)
        visual = b.createVisualShape(b.GEOM_CYLINDER, radius=c.robot_radius, length=c.robot_height,
                                     rgbaColor=[0.1, 0.4, 0.9, 1]) if self.gui else -1
        self._robot_z = c.robot_height / 2
        self.bodies: List[int] = []
        for spec in self.specs:
            body = b.createMultiBody(c.robot_mass, shape, visual, [spec.x, spec.y, self._robot_z],
                                     b.getQuaternionFromEuler([0, 0, spec.yaw]),
                                     useMaximalCoordinates=True)
            # No friction: wheels are modelled by the velocity we set, not by ground contact, and
            # friction against walls would only add spurious torques.
            b.changeDynamics(body, -1, linearDamping=0, angularDamping=0, lateralFriction=0,
                             restitution=0)
            self._body_names[body] = spec.name
            self.bodies.append(body)

    # ---- inputs -------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.step_count * self.config.physics_step

    def index(self, name: str) -> int:
        if name not in self._index:
            raise KeyError("unknown robot '%s' (known: %s)" % (name, ", ".join(self.names)))
        return self._index[name]

    def set_command(self, name: str, linear: float, angular: float) -> None:
        self.drive.command(self.index(name), float(linear), float(angular), self.time)

    def set_door(self, name: str, open_: bool) -> Tuple[bool, str]:
        """Open or close a door. Closing onto a robot is refused (never pushes a robot out of the
        doorway), so the caller gets success=False naming the robot and can retry once clear."""
        if name not in self.door_open:
            # the name is clipped: the answer and every log of it stay one short line
            return False, "unknown door '%s' (known: %s)" % (
                clip(name, 100), ", ".join(sorted(self.door_open)) or "none")
        if self.door_open[name] == open_:
            return True, "door %s already %s" % (name, "open" if open_ else "closed")
        if not open_:
            for i, robot in enumerate(self.names):
                for _, centre, half in self._door_boxes[name]:
                    if circle_overlaps_rect(self._x[i], self._y[i], self.config.robot_radius,
                                            centre, half):
                        return False, "%s is in door %s" % (robot, name)
        self._place_door(name, open_)
        return True, "door %s %s" % (name, "opened" if open_ else "closed")

    def door_states_text(self) -> str:
        return ",".join("%s=%s" % (n, "open" if o else "closed")
                        for n, o in sorted(self.door_open.items()))

    def record(self, every_steps: int = 10) -> None:
        """Keep the ground-truth poses every every_steps steps (for frames of a run)."""
        self._record_every = max(1, int(every_steps))
        self.history = [(self.time, self.poses())]

    # ---- stepping -----------------------------------------------------------------------
    def step(self, steps: int = 1) -> None:
        for _ in range(steps):
            self._step()

    def _step(self) -> None:
        dt, cid = self.config.physics_step, self._cid
        drive = self.drive
        drive.update(dt, self.time)
        v, w = drive.speeds()
        bodies, xs, ys, yaws = self.bodies, self._x, self._y, self._yaw
        reset_velocity, cos, sin = pybullet.resetBaseVelocity, math.cos, math.sin
        half_dt = 0.5 * dt
        # pybullet's calls take physicsClientId positionally too; a keyword costs a dict per call,
        # and at 50 robots these per-robot calls are most of a step's time
        for body, yaw, vi, wi in zip(bodies, yaws, v, w, strict=True):
            # Along the mid-step heading: second-order accurate on arcs, what odometry assumes.
            heading = yaw + half_dt * wi
            reset_velocity(body, (vi * cos(heading), vi * sin(heading), 0.0), (0.0, 0.0, wi), cid)
        pybullet.stepSimulation(cid)
        self.step_count += 1

        get_pose, atan2, pi, two_pi = (pybullet.getBasePositionAndOrientation, math.atan2,
                                       math.pi, 2 * math.pi)
        z_low, z_high = self._robot_z - 1e-3, self._robot_z + 1e-3
        tilt2 = LEVEL_TOLERANCE * LEVEL_TOLERANCE
        forward: List[float] = []
        turn: List[float] = []
        add_forward, add_turn = forward.append, turn.append
        for i, body in enumerate(bodies):
            (px, py, pz), (qx, qy, qz, qw) = get_pose(body, cid)
            yaw = atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
            if qx * qx + qy * qy > tilt2 or not z_low < pz < z_high:
                pybullet.resetBasePositionAndOrientation(
                    body, (px, py, self._robot_z), (0.0, 0.0, sin(yaw / 2), cos(yaw / 2)), cid)
            last_yaw = yaws[i]
            dth = yaw - last_yaw
            if dth > pi:
                dth -= two_pi
            elif dth < -pi:
                dth += two_pi
            mid = last_yaw + 0.5 * dth
            # Wheel odometry sees only motion along the heading, not a sideways push.
            add_forward((px - xs[i]) * cos(mid) + (py - ys[i]) * sin(mid))
            add_turn(dth)
            xs[i], ys[i], yaws[i] = px, py, yaw
        self.odometry.update(forward, turn, dt)

        self._observe_contacts()
        if self.history is not None and self.step_count % self._record_every == 0:
            self.history.append((self.time, self.poses()))

    def _observe_contacts(self) -> None:
        now = self.time
        # Per body id: its name, and for robots the rank of the name (so a robot-robot pair is
        # always reported in name order), -1 for walls and doors. Lists, as this runs every step.
        names, rank = self._names_by_body, self._robot_rank_by_body
        deepest: Dict[Tuple[int, int], Tuple[Any, ...]] = {}
        for point in pybullet.getContactPoints(physicsClientId=self._cid):
            distance = point[8]
            if distance > CONTACT_TOLERANCE:
                continue
            a, b = point[1], point[2]
            if rank[a] < 0 or (rank[b] >= 0 and rank[b] < rank[a]):
                a, b, position = b, a, point[6]
            else:
                position = point[5]
            key = (a, b)
            if key not in deepest or distance < deepest[key][0]:
                deepest[key] = (distance, position)
        if deepest:
            touching = sorted((names[a], names[b], p, -d) for (a, b), (d, p) in deepest.items())
            self.contacts.observe(now, touching)
        if len(self._pair_i) and self.step_count >= self._next_gap_check:
            self._check_gap(now)

    def _check_gap(self, now: float) -> None:
        """Lower the minimum robot distance record if a pair is closer now. The record can only
        fall once the closest pair has closed the distance to it; two robots close in at most
        2 x max speed, doubled for solver pushes. Until then the check is skipped, and between
        full checks of all n(n-1)/2 pairs (every GAP_HORIZON steps) only the pairs that could
        beat the record within the horizon are looked at: in a crowd the record is near and
        the check runs nearly every step (43 % of them, 50 robots driving)."""
        closing = 4.0 * self.config.limits.max_linear_speed * self.config.physics_step
        full = self.step_count >= self._near_until
        pair_i, pair_j = (self._pair_i, self._pair_j) if full else (self._near_i, self._near_j)
        contacts, diameter = self.contacts, 2 * self.config.robot_radius
        if len(pair_i):
            x, y = np.array(self._x), np.array(self._y)
            dx = x[pair_i] - x[pair_j]
            dy = y[pair_i] - y[pair_j]
            d2 = dx * dx + dy * dy
            k = int(np.argmin(d2))
            gap = math.sqrt(d2[k]) - diameter
            if gap < contacts.min_robot_gap:
                contacts.observe_gap(now, gap, (self.names[pair_i[k]], self.names[pair_j[k]]))
            margin = gap - contacts.min_robot_gap
        else:       # no pair near enough to matter before the next full check
            margin = math.inf
        if full:
            # a pair further than this from the record cannot beat it within the horizon
            reach = contacts.min_robot_gap + GAP_HORIZON * closing
            near = np.flatnonzero(np.sqrt(d2) - diameter < reach)
            self._near_i, self._near_j = pair_i[near], pair_j[near]
            self._near_until = self.step_count + GAP_HORIZON
        skip = int(margin / closing) if math.isfinite(margin) else GAP_HORIZON
        self._next_gap_check = min(self.step_count + max(1, skip), self._near_until)

    # ---- outputs ------------------------------------------------------------------------
    def pose(self, name: str) -> Tuple[float, float, float]:
        i = self.index(name)
        return self._x[i], self._y[i], self._yaw[i]

    def poses(self) -> np.ndarray:
        """(n, 3) array of ground-truth x, y, yaw."""
        return np.array([self._x, self._y, self._yaw], dtype=float).T.reshape(-1, 3)

    def velocity(self, name: str) -> Tuple[float, float]:
        """The drive's actual (acceleration-limited) forward and turn speeds."""
        i = self.index(name)
        return float(self.drive.v[i]), float(self.drive.w[i])

    def odom(self, name: str) -> OdomState:
        i, o = self.index(name), self.odometry
        return OdomState(float(o.x[i]), float(o.y[i]), float(o.yaw[i]), float(o.v[i]),
                         float(o.w[i]))

    def odometry_states(self) -> RobotStates:
        """Every robot's odometry estimate (pose in its odom frame, estimated twist)."""
        o = self.odometry
        return RobotStates(np.array(o.x), np.array(o.y), np.array(o.yaw), np.array(o.v),
                           np.array(o.w))

    def truth_states(self) -> RobotStates:
        """Every robot's true pose (map frame) and the drive's actual speeds."""
        return RobotStates(np.array(self._x), np.array(self._y), np.array(self._yaw),
                           self.drive.v.copy(), self.drive.w.copy())

    @property
    def time_ns(self) -> int:
        """Sim time in integer nanoseconds (exact: no float accumulates over a long run)."""
        return self.step_count * int(round(self.config.physics_step * 1e9))

    def current_min_robot_gap(self) -> Optional[float]:
        if not len(self._pair_i):
            return None
        x, y = np.array(self._x), np.array(self._y)
        dx = x[self._pair_i] - x[self._pair_j]
        dy = y[self._pair_i] - y[self._pair_j]
        return float(np.sqrt((dx * dx + dy * dy).min()) - 2 * self.config.robot_radius)

    def close(self) -> None:
        if self._bullet is not None:
            self._bullet.disconnect()
            self._bullet = None

    def __enter__(self) -> "Simulator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
