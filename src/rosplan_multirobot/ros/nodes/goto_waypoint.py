"""goto_waypoint: ask nav_multirobot for a space-time path to the waypoint's cell and follow it
with the odometry-only path follower (rosplan_multirobot.execution), in plan order with every
other robot.

Every robot's interface publishes the path it got on /robot_paths (RobotPath) and listens to
everyone's (and to nav's yield moves); with /sub_goal_achieved (each robot's progress) this is the
board the follower consults before entering a cell. Odometry starts at zero at the robot's
initial pose, so the world pose is the initial pose composed with /<robot>/odom.

A dispatch is checked first: its `to` must be a waypoint (a dispatch without one is answered
with a failure), and the robot must be at its `from` (within ~at_waypoint_tolerance of one of the
waypoint's slots). A refused path or a failed drive is repaired locally (execution/repair.py):
the robot stands where it stopped (nav's ~park: never unreserved) and asks again from there,
within the action's time budget (~action_timeout_factor x the dispatched duration, as the
dispatcher counts it). When it gives up, recovery records robot_at only for a waypoint the robot
is at, else drives it to the nearest waypoint it can reach first. Between actions the interface
drives the yield moves nav gives its robot (it stands in somebody's way); robot_at stays the
waypoint it left (the task plan may send it on from there: the next goto from that waypoint
starts where the robot stands).

Parameters (private, besides ActionInterface's): ~world, ~initial_waypoint or ~initial_x/_y,
~initial_yaw, ~to_param_key, ~from_param_key, ~location_predicate, ~plan_path_service,
~park_service, ~reservations_service, ~yields_topic, ~control_rate, ~block_timeout,
~parked_timeout, ~max_linear_speed, ~max_angular_speed, ~path_settle_wall_time,
~path_timeout (s, fixed; 0 = from the plan), ~path_timeout_factor / ~path_timeout_margin (the
time a drive may take: planned duration x factor + margin), ~action_timeout_factor (0: no
budget, only ~max_attempts), ~max_attempts, ~max_queue_wait (s a robot waits in a busy
waypoint's queue at most, default 120; nav/queues.py), ~at_waypoint_tolerance (m, default half
a cell),
~fail_drives ("robot3:2 robot9:1": the robot named stops half-way on its N-th drive, a failure
injected for tests),
~heartbeat_period, ~path_mode (cells or timed_poses; default nav's ~path_kind), ~sync_distance,
~max_pose_age (s of sim time: older odometry is not driven on; the robot is held).
"""
import math
import threading
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry

from rosplan_multirobot.actions.recovery import (
    moved_location_facts,
    recovered_waypoint,
    waypoints_by_distance,
)
from rosplan_multirobot.angles import heading_of_yaw, wrap_angle
from rosplan_multirobot.execution.controller import (
    RUNNING,
    SUCCEEDED,
    ControllerGains,
    FollowerBase,
    PathFollower,
)
from rosplan_multirobot.execution.repair import (
    DriveFailure,
    RepairPolicy,
    fail_drive_for,
    path_timeout,
)
from rosplan_multirobot.execution.sync import PlanBoard, Step
from rosplan_multirobot.execution.timed import TimedPathFollower
from rosplan_multirobot.msg import RobotPath, SubGoalAchieved
from rosplan_multirobot.nav.navigator import Cell, Outcome, PathKind, Pose
from rosplan_multirobot.nav.slots import at_waypoint
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.ros.adapters.node_context import NodeContext
from rosplan_multirobot.ros.convert.path_msgs import OUTCOMES, steps_from_msg
from rosplan_multirobot.ros.nodes.action_interface import ActionGoal, ActionInterface, run_interface
from rosplan_multirobot.srv import GetReservations, ParkRobot, PlanPath, PlanPathRequest, PlanPathResponse
from rosplan_multirobot.world import load_world


def yaw_of(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class GotoWaypoint(ActionInterface):
    def __init__(self, node: Optional[NodeContext] = None) -> None:
        super().__init__(DEFAULT_VOCABULARY.drive, node=node)   # ~pddl_action_name overrides it
        self.rollback_on_failure = False     # recovery puts robot_at where the robot really is
        self.world = load_world(self.node.get_param("world"))
        self.to_key = self.node.get_param("to_param_key", DEFAULT_VOCABULARY.to_key)
        self.from_key = self.node.get_param("from_param_key", DEFAULT_VOCABULARY.from_key)
        wp = self.node.get_param("initial_waypoint", "")
        if wp:
            ix, iy = self.world.waypoint_position(wp)
        else:
            ix = float(self.node.get_param("initial_x"))
            iy = float(self.node.get_param("initial_y"))
        self.initial = (ix, iy, float(self.node.get_param("initial_yaw", 0.0)))
        self.tolerance = float(self.node.get_param("at_waypoint_tolerance",
                                               self.world.resolution / 2))
        # the waypoint the knowledge base has this robot at (what recovery moves), and the one
        # it left for a yield move (its robot_at is kept: the next goto from it is fine)
        self.location = wp or recovered_waypoint(self.world, ix, iy, self.tolerance)
        self.displaced_from: Optional[str] = None
        node = self.node
        self.plan_path_service = node.resolve(node.get_param("plan_path_service",
                                                             "/nav_multirobot/plan_path"))
        nav_ns = rospy.names.namespace(self.plan_path_service)
        self.park_service = node.resolve(node.get_param("park_service",
                                                        rospy.names.ns_join(nav_ns, "park")))
        self.reservations_service = node.resolve(node.get_param(
            "reservations_service", rospy.names.ns_join(nav_ns, "reservations")))
        self.yields_topic = node.resolve(node.get_param("yields_topic",
                                                        rospy.names.ns_join(nav_ns, "yields")))
        self.rate = float(self.node.get_param("control_rate", 20.0))
        self.block_timeout = float(self.node.get_param("block_timeout", 30.0))
        self.parked_timeout = float(self.node.get_param("parked_timeout", 5.0))
        self.gains = ControllerGains(
            max_linear=float(self.node.get_param("max_linear_speed", 0.5)),
            max_angular=float(self.node.get_param("max_angular_speed", 2.5)))
        self.settle = float(self.node.get_param("path_settle_wall_time", 0.2))
        self.path_timeout = float(self.node.get_param("path_timeout", 0.0))
        self.path_timeout_factor = float(self.node.get_param("path_timeout_factor", 3.0))
        self.path_timeout_margin = float(self.node.get_param("path_timeout_margin", 20.0))
        self.action_timeout_factor = float(self.node.get_param("action_timeout_factor", 0.0))
        self.policy = RepairPolicy(max_attempts=int(self.node.get_param("max_attempts", 12)),
                                   max_queue_wait=float(self.node.get_param("max_queue_wait",
                                                                            120.0)))
        self.fail_drive = fail_drive_for(str(self.node.get_param("fail_drives", "")),
                                         self.robot_name)
        self.drives = 0
        self.location_predicate = self.node.get_param("location_predicate", DEFAULT_VOCABULARY.at)
        # Progress reports are not latched and a subscriber may connect late (many robots start
        # at once on 2 cores) or a message may be dropped: the latest report is repeated every
        # ~heartbeat_period wall seconds, driving or idle, so nobody waits on a lost message.
        self.heartbeat_period = float(self.node.get_param("heartbeat_period", 0.5))
        self.latest_report: Optional[Any] = None   # SubGoalAchieved of the current path, or None
        self.board = PlanBoard()
        self.board_lock = threading.Lock()
        self.pose: Optional[Pose] = None
        self.pose_time: Optional[float] = None   # sim time the pose was measured (odom stamp)
        self.pose_lock = threading.Lock()
        # s: the follower holds the robot rather than drive on a pose this old
        self.max_pose_age = float(self.node.get_param("max_pose_age", FollowerBase.max_pose_age))
        if self.max_pose_age <= 0.0:
            raise ValueError("~max_pose_age must be > 0 s, got %r" % self.max_pose_age)
        self.busy = threading.Lock()    # one robot drives one path at a time
        self.pending_yield: Optional[Any] = None   # the latest yield move (RobotPath) nav gave this robot
        self.driving_yield: Optional[Any] = None   # the yield move being driven now
        # sim time this robot's latest path or parking was answered: nav replaced any yield move
        # it gave the robot before (a yield stamped earlier is not driven)
        self.reserved_at = rospy.Time(0)
        self.yield_lock = threading.Lock()
        # how paths are followed: ~path_mode, else nav's ~path_kind (read at the first drive:
        # nav sets it when it has started)
        self.path_kind_param = rospy.names.ns_join(nav_ns, "path_kind")
        mode = self.node.get_param("path_mode", "")
        self.path_mode = PathKind("cells" if mode == "grid" else mode) if mode else None
        # closer than this (m, centre to centre) at different plan times: keep the plan's order
        self.sync_distance = float(self.node.get_param("sync_distance", 0.44))

    def setup(self) -> None:
        self.cmd_pub = rospy.Publisher(
            self.node.resolve(self.node.get_param("cmd_vel_topic", "cmd_vel")), Twist, queue_size=1)
        self.path_pub = rospy.Publisher("/robot_paths", RobotPath, queue_size=20, latch=True)
        self.subgoal_pub = rospy.Publisher("/sub_goal_achieved", SubGoalAchieved, queue_size=50)
        rospy.Subscriber(self.node.resolve(self.node.get_param("odom_topic", "odom")), Odometry,
                         self._on_odom, queue_size=1)
        rospy.Subscriber("/robot_paths", RobotPath, self._on_path, queue_size=50)
        rospy.Subscriber(self.yields_topic, RobotPath, self._on_yield, queue_size=50)
        rospy.Subscriber("/sub_goal_achieved", SubGoalAchieved, self._on_subgoal, queue_size=200)
        threading.Thread(target=self._heartbeat, daemon=True).start()
        threading.Thread(target=self._yield_worker, daemon=True).start()

    def _heartbeat(self) -> None:
        while not rospy.is_shutdown():
            time.sleep(self.heartbeat_period)
            msg = self.latest_report
            if msg is not None:
                try:
                    self.subgoal_pub.publish(msg)
                except rospy.ROSException:
                    return

    def _report(self, step: Step) -> None:
        msg = SubGoalAchieved(robot_name=self.robot_name, x=step.x, y=step.y, step=step.step)
        self.latest_report = msg
        self.subgoal_pub.publish(msg)

    # ------------------------------------------------------------ inputs
    def _on_odom(self, msg: Odometry) -> None:
        ox, oy = msg.pose.pose.position.x, msg.pose.pose.position.y
        oyaw = yaw_of(msg.pose.pose.orientation)
        ix, iy, iyaw = self.initial
        c, s = math.cos(iyaw), math.sin(iyaw)
        pose = (ix + c * ox - s * oy, iy + s * ox + c * oy,
                wrap_angle(iyaw + oyaw))
        stamp = msg.header.stamp.to_sec()
        with self.pose_lock:
            self.pose = pose
            # an unstamped odometry is taken as measured when it arrives
            self.pose_time = stamp if stamp > 0.0 else rospy.get_time()

    def _on_path(self, msg: RobotPath) -> None:
        if msg.robot_name != self.robot_name:
            with self.board_lock:
                self.board.set_path(msg.robot_name, steps_from_msg(msg.steps))

    def _on_yield(self, msg: RobotPath) -> None:
        """nav gave a robot a yield move: every board learns it at once (the yielder's own
        RobotPath follows when it starts); ours is driven between actions."""
        if msg.robot_name != self.robot_name:
            with self.board_lock:
                self.board.set_path(msg.robot_name, steps_from_msg(msg.steps))
            return
        with self.yield_lock:
            if self.driving_yield is not None and self._same_steps(msg, self.driving_yield):
                return          # the move it is driving, told again: not to be driven twice
            self.pending_yield = msg

    @staticmethod
    def _same_steps(a: RobotPath, b: RobotPath) -> bool:
        return [(s.step, s.x, s.y) for s in a.steps] == [(s.step, s.x, s.y) for s in b.steps]

    def _on_subgoal(self, msg: SubGoalAchieved) -> None:
        with self.board_lock:
            self.board.report(msg.robot_name, msg.step, (msg.x, msg.y))

    def _merge_reservations(self) -> None:
        """Fill the board with nav_multirobot's reservation table for robots whose RobotPath has
        not arrived (robots driven by other tools, or a message still in flight)."""
        try:
            res = rospy.ServiceProxy(self.reservations_service, GetReservations)()
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logdebug("%s: no reservations from %s: %s", self.log_prefix,
                           self.reservations_service, e)
            return
        cells: Dict[str, List[Step]] = {}
        for i, x, y, step in zip(res.robot_index, res.x, res.y, res.step, strict=True):
            # the table gives cells only: their centres stand in for a timed path's poses
            cells.setdefault(res.robots[i], []).append(
                Step(step, x, y, 0, pose=self.world.cell_center((x, y)) + (0.0,)))
        with self.board_lock:
            for robot, steps in cells.items():
                if robot != self.robot_name and robot not in self.board.paths:
                    self.board.set_path(robot, steps)

    def current_pose(self, timeout: float = 5.0) -> Optional[Pose]:
        end = rospy.get_time() + timeout
        while not rospy.is_shutdown():
            with self.pose_lock:
                if self.pose is not None:
                    return self.pose
            if rospy.get_time() > end:
                return None
            rospy.sleep(0.05)
        return None

    def pose_at_rest(self, timeout: float = 3.0) -> Optional[Pose]:
        """The pose once the robot has come to rest after the stop command (it decelerates for
        a while: parked on the cell it was in at the stop command, it may coast into the next
        one, where nobody expects it), or the latest pose after `timeout` sim seconds."""
        pose = self.current_pose(timeout=1.0)
        with self.pose_lock:
            stamp = self.pose_time
        end = rospy.get_time() + timeout
        while pose is not None and not rospy.is_shutdown() and rospy.get_time() < end:
            rospy.sleep(0.1)
            with self.pose_lock:
                now, now_stamp = self.pose, self.pose_time
            assert now is not None, "a pose once received is never cleared"
            if now_stamp == stamp:
                # the same odometry message again (it comes slower than this loop): that says
                # nothing about rest; a robot parked on it stood 5 cm from its parking
                continue
            if math.hypot(now[0] - pose[0], now[1] - pose[1]) < 1e-3 and \
                    abs(math.remainder(now[2] - pose[2], 2 * math.pi)) < 1e-3:
                return now
            pose, stamp = now, now_stamp
        return pose

    # ------------------------------------------------------------ behaviour
    def execute(self, goal: ActionGoal) -> Tuple[bool, str]:
        target = goal.bindings.get(self.to_key)
        if target not in self.world.waypoints:
            return False, "unknown waypoint %r in world '%s' (parameter %s)" % (
                target, self.world.name, self.to_key)
        accepted = rospy.get_time()
        if not self.busy.acquire(timeout=1.0):
            # a yield move may be under way: it ends soon, the action then plans from there
            if not self._acquire_busy(goal, 60.0):
                return False, "robot %s is still driving another path" % self.robot_name
        try:
            # a yield move nav gave this robot comes first: nav has it as the robot's path
            self._drive_pending_yield()
            source = goal.bindings.get(self.from_key)
            if source is not None:
                pose = self.current_pose()
                if pose is None:
                    return False, "no odometry on %s" % self.node.resolve("odom")
                displaced = source == self.displaced_from == self.location
                if displaced:
                    rospy.loginfo("%s: action %d from %s: the robot left %s for a yield move and "
                                  "drives from where it stands", self.log_prefix, goal.action_id,
                                  source, source)
                elif not at_waypoint(self.world, source, pose[0], pose[1], self.tolerance):
                    where = recovered_waypoint(self.world, pose[0], pose[1], self.tolerance)
                    reason = ("robot %s is not at %s (the dispatch's %s): it is at %s"
                              % (self.robot_name, source, self.from_key,
                                 where or "(%.2f, %.2f), no waypoint" % pose[:2]))
                    self._recover(goal, reason, None)
                    return False, reason
            deadline = None
            if self.action_timeout_factor > 0 and goal.duration > 0:
                deadline = accepted + goal.duration * self.action_timeout_factor
            ok, reason = self._drive_with_repair(goal, target, deadline)
            if ok:
                self.location, self.displaced_from = target, None
                return True, ""
            self._recover(goal, reason, target)
            return False, reason
        finally:
            self.cmd_pub.publish(Twist())
            self.busy.release()

    def _acquire_busy(self, goal: ActionGoal, seconds: float) -> bool:
        end = time.monotonic() + seconds
        while time.monotonic() < end and not rospy.is_shutdown() and not goal.cancelled.is_set():
            if self.busy.acquire(timeout=0.2):
                return True
        return False

    def _drive_with_repair(self, goal: ActionGoal, target: str,
                           deadline: Optional[float]) -> Tuple[bool, str]:
        """Drive to `target`; after a refused path or a failed drive, stand where the robot is
        and ask again (local repair) until the policy gives up."""
        attempt = 0
        queued_since: Optional[float] = None
        while True:
            attempt += 1
            ok, failure, outcome, reason = self._drive(self.world.waypoints[target], goal,
                                                       goal.action_id)
            if outcome is Outcome.QUEUED:
                attempt -= 1           # a turn to wait for is no failed attempt
                queued_since = rospy.get_time() if queued_since is None else queued_since
            if ok:
                if attempt > 1:
                    rospy.loginfo("%s: action %d reached %s after %d local repairs",
                                  self.log_prefix, goal.action_id, target, attempt - 1)
                return True, ""
            self.cmd_pub.publish(Twist())
            assert failure is not None, "a failed drive says why"
            # after a refused path the robot has not moved: nav holds it where it asked from,
            # or has just given it a yield move (a head-on meeting), which a parking would undo
            drove = failure not in (DriveFailure.NO_PATH, DriveFailure.NAV_UNAVAILABLE)
            parked = self._park_here() if drove else None
            decision = self.policy.decide(
                failure, outcome, attempt, rospy.get_time(), deadline,
                rospy.get_time() - queued_since if queued_since is not None else 0.0)
            if not decision.retry:
                return False, "%s (%s)" % (reason, decision.reason)
            rospy.logwarn("%s: action %d: %s; local repair, %s in %.1f s", self.log_prefix,
                          goal.action_id, reason, decision.reason, decision.delay)
            if parked is not None and self._settle_on_standing(*parked):
                self._park_here()           # nav lets go of the cell it no longer reaches into
            self._drive_pending_yield()     # the others' paths wait for it to get out of the way
            if not goal.wait(decision.delay):
                return False, "cancelled"
            self._drive_pending_yield()

    def _plan(self, goal_cell: Cell) -> Tuple[Any, Optional[DriveFailure], str]:
        """One PlanPath request from where the robot stands: (response or None, failure, why)."""
        pose = self.current_pose()
        if pose is None:
            return None, DriveFailure.NO_ODOMETRY, "no odometry on %s" % self.node.resolve("odom")
        cell = self.world.cell_of(pose[0], pose[1])
        heading = heading_of_yaw(pose[2])
        req = PlanPathRequest(robot_name=self.robot_name, start_x=cell[0], start_y=cell[1],
                              start_heading=heading, goal_x=goal_cell[0], goal_y=goal_cell[1],
                              earliest_start_step=-1)
        try:
            rospy.wait_for_service(self.plan_path_service, timeout=10.0)
            res = rospy.ServiceProxy(self.plan_path_service, PlanPath)(req)
            if res.success or (res.outcome == PlanPathResponse.QUEUED and res.steps):
                # a refused request leaves nav's reservation of the robot as it was: its
                # standing, or a yield move nav gave it in the same batch (to be driven)
                self.reserved_at = rospy.Time.now()
        except (rospy.ROSException, rospy.ServiceException) as e:
            return None, DriveFailure.NAV_UNAVAILABLE, "path service %s unavailable: %s" % (
                self.plan_path_service, e)
        if not res.success or not res.steps:
            return res, DriveFailure.NO_PATH, "no path from %s to %s: %s" % (
                cell, goal_cell, res.message)
        return res, None, ""

    def _drive(self, goal_cell: Cell, goal: Optional[ActionGoal], action_id: int) -> Tuple[
            bool, Optional[DriveFailure], Optional[Outcome], str]:
        """Plan and follow one path (`goal`: the action whose cancel stops it, or None):
        (ok, failure, nav outcome, reason)."""
        res, failure, why = self._plan(goal_cell)
        if failure is not None:
            outcome = OUTCOMES.get(res.outcome) if res is not None else None
            if outcome is Outcome.QUEUED and res.steps:
                # nav queued the robot at a busy goal: drive to the waiting place it reserved,
                # then ask again from there (a failed drive there is repaired as any other)
                rospy.loginfo("%s: %s", self.log_prefix, res.message)
                drove = self._follow(steps_from_msg(res.steps), res.steps, goal, action_id)
                if not drove[0]:
                    return drove
            return False, failure, outcome, why
        return self._follow(steps_from_msg(res.steps), res.steps, goal, action_id)

    def _follow(self, steps: List[Step], step_msgs: Sequence[Any], goal: Optional[ActionGoal],
                action_id: int, settle: bool = False
                ) -> Tuple[bool, Optional[DriveFailure], Optional[Outcome], str]:
        """Publish and follow one path. `settle`: the robot's standing, driven onto its centre
        (no drive ~fail_drives counts, and nothing to report: nav has it standing there)."""
        self.latest_report = None
        self.path_pub.publish(RobotPath(stamp=rospy.Time.now(), robot_name=self.robot_name,
                                        action_id=action_id, steps=step_msgs))
        rospy.loginfo("%s: path of %d steps from %s to %s (steps %d..%d)", self.log_prefix,
                      len(steps), steps[0].cell, steps[-1].cell, steps[0].step, steps[-1].step)
        # Paths planned just before ours travel on another connection; give them a moment to
        # arrive (in wall time: sim time may run many times faster) so the board is complete.
        time.sleep(self.settle)
        self._merge_reservations()
        follower: FollowerBase
        with self.board_lock:
            if self._path_kind() is PathKind.TIMED_POSES:
                follower = TimedPathFollower(self.robot_name, steps, self.board, self.gains,
                                             self.block_timeout, self.sync_distance,
                                             parked_timeout=self.parked_timeout)
            else:
                follower = PathFollower(self.robot_name, steps, self.world.cell_center,
                                        self.board, self.gains, self.block_timeout,
                                        self.parked_timeout)
            follower.max_pose_age = self.max_pose_age
        stop_at = None
        if not settle:
            self.drives += 1
            stop_at = len(steps) // 2 if self.drives == self.fail_drive else None
        limit = self.path_timeout or path_timeout(steps[-1].time, self.path_timeout_factor,
                                                  self.path_timeout_margin)
        rate = rospy.Rate(self.rate)
        last_blocked = None
        started = rospy.get_time()
        while not rospy.is_shutdown():
            if goal is not None and goal.cancelled.is_set():
                follower.cancel("cancelled")
            if limit > 0 and rospy.get_time() - started > limit:
                follower.cancel("path not done after %.1f s (planned %.1f s)"
                                % (limit, steps[-1].time), DriveFailure.PATH_TIMEOUT)
            if stop_at is not None and follower.index >= stop_at:
                follower.cancel("stopped on its way at step %d of %d (~fail_drives: drive %d)"
                                % (follower.index, len(steps), self.fail_drive),
                                DriveFailure.STOPPED)
            with self.pose_lock:
                pose, pose_time = self.pose, self.pose_time
            assert pose is not None, "a path is followed once odometry has arrived"
            now = rospy.get_time()
            if pose_time is not None and now - pose_time > self.max_pose_age:
                # the follower holds the robot; say why (a clock skew between the odometry's
                # stamps and this node's clock holds it for good)
                rospy.logwarn_throttle(5.0, "%s: odometry is %.2f s old (~max_pose_age %.2f s): "
                                       "holding the robot" % (self.log_prefix, now - pose_time,
                                                              self.max_pose_age))
            with self.board_lock:
                tick = follower.tick(pose, now, pose_time)
            for s in tick.reached:
                if not settle:
                    self._report(s)
            if tick.blocked_by != last_blocked and tick.blocked_by:
                rospy.loginfo("%s: waiting for %s", self.log_prefix, tick.blocked_by)
            last_blocked = tick.blocked_by
            if tick.status is not RUNNING:
                break
            cmd = Twist()
            cmd.linear.x, cmd.angular.z = tick.linear, tick.angular
            self.cmd_pub.publish(cmd)
            rate.sleep()
        if follower.status is SUCCEEDED:
            return True, None, None, ""
        return False, follower.failure or DriveFailure.CANCELLED, None, (
            follower.reason or "path following stopped")

    def _park_here(self) -> Optional[Tuple[Any, Tuple[float, float, float]]]:
        """Stand where the robot came to rest: nav replaces its path by a standing there in one
        step, and every board learns it. (standing, pose parked at), or None."""
        pose = self.pose_at_rest()
        if pose is None:
            rospy.logerr("%s: no odometry: cannot tell nav where the robot stands", self.log_prefix)
            return None
        try:
            rospy.wait_for_service(self.park_service, timeout=10.0)
            res = rospy.ServiceProxy(self.park_service, ParkRobot)(
                robot_name=self.robot_name, x=pose[0], y=pose[1], yaw=pose[2])
            self.reserved_at = rospy.Time.now()
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logerr("%s: cannot park at (%.2f, %.2f): %s", self.log_prefix, pose[0],
                         pose[1], e)
            return None
        if not res.success:
            rospy.logwarn("%s: %s", self.log_prefix, res.message)
        if res.outcome == PlanPathResponse.BAD_REQUEST:
            return None
        # the standing is this robot's path now: others' boards learn it (parked at once)
        self.latest_report = None
        self.path_pub.publish(RobotPath(stamp=rospy.Time.now(), robot_name=self.robot_name,
                                        action_id=-1, steps=[res.standing]))
        return res.standing, pose

    def _path_kind(self) -> PathKind:
        """How paths are followed: ~path_mode, else nav's ~path_kind (read once)."""
        if self.path_mode is None:
            self.path_mode = PathKind(self.node.params.get(self.path_kind_param, PathKind.CELLS.value))
        return self.path_mode

    def _settle_on_standing(self, standing: Any, pose: Tuple[float, float, float]) -> bool:
        """A robot that stopped between two cells stands on the cell its centre is in, but its
        disc reaches into the next: nav holds both, the others' boards only the standing's
        cell, so a robot planned into the other one earlier drives in beside it (3.6 cm off
        in a warehouse run). Drive it onto its cell's centre at once (grid paths: a roadmap
        standing is where the robot stands), when the robot is to drive on anyway (a local
        repair; a cancelled robot stays where it stopped). True when it drove."""
        if self._path_kind() is PathKind.TIMED_POSES:
            return False
        cx, cy = self.world.cell_center((standing.x, standing.y))
        if math.hypot(cx - pose[0], cy - pose[1]) <= self.gains.position_tolerance:
            return False
        ok, _, _, reason = self._follow(steps_from_msg([standing]), [standing], None, -1,
                                        settle=True)
        if not ok:
            rospy.logwarn("%s: could not settle on cell %s: %s", self.log_prefix,
                          (standing.x, standing.y), reason)
        self.cmd_pub.publish(Twist())
        return True

    # ------------------------------------------------------------ yields
    def _yield_worker(self) -> None:
        while not rospy.is_shutdown():
            time.sleep(0.1)
            with self.yield_lock:
                pending = self.pending_yield is not None
            if pending and self.busy.acquire(blocking=False):
                try:
                    self._drive_pending_yield()
                finally:
                    self.cmd_pub.publish(Twist())
                    self.busy.release()

    def _drive_pending_yield(self) -> None:
        """Drive the yield move nav gave this robot (the caller holds `busy`)."""
        with self.yield_lock:
            msg, self.pending_yield = self.pending_yield, None
        if msg is None or not msg.steps:
            return
        try:
            with self.yield_lock:
                self.driving_yield = msg
            self._drive_yield(msg)
        finally:
            with self.yield_lock:
                self.driving_yield = None

    def _drive_yield(self, msg: RobotPath) -> None:
        if msg.stamp <= self.reserved_at:
            # given before nav answered this robot's own path or parking, which replaced it
            # (nav serves one request at a time and publishes a batch's yields before its
            # answers): driven now, it would start where the robot no longer is
            rospy.loginfo("%s: yield move of %d steps from %.2f s dropped: nav has given this "
                          "robot a path or parking since", self.log_prefix, len(msg.steps),
                          msg.stamp.to_sec())
            return
        rospy.loginfo("%s: yield move of %d steps to %s", self.log_prefix, len(msg.steps),
                      (msg.steps[-1].x, msg.steps[-1].y))
        ok, _, _, reason = self._follow(steps_from_msg(msg.steps), msg.steps, None, -1)
        if not ok:
            rospy.logwarn("%s: yield move failed: %s", self.log_prefix, reason)
            self.cmd_pub.publish(Twist())
            self._park_here()
        pose = self.pose_at_rest()
        if pose is None or self.location is None:
            return
        if not at_waypoint(self.world, self.location, pose[0], pose[1], self.tolerance):
            # robot_at stays its waypoint (the plan may still send it on from there): the next
            # goto from it starts where the robot stands
            self.displaced_from = self.location
            rospy.loginfo("%s: moved away from %s to let others pass; %s kept",
                          self.log_prefix, self.location, self.location_predicate)
        else:
            self.displaced_from = None

    def _move_location(self, where: str, why: str, goal: ActionGoal) -> None:
        """robot_at(robot, where) after a failed goto (whose at-start deleted its from)."""
        op = self.operator
        if op is not None and self.apply_effects:
            facts = moved_location_facts(op.start_del, dict(goal.bindings), self.from_key, None,
                                         where, self.predicate_keys, self.location_predicate)
            if self.apply_facts(facts, goal, why):
                rospy.logwarn("%s: %s: %s(%s, %s)", self.log_prefix, why,
                              self.location_predicate, self.robot_name, where)
        self.location, self.displaced_from = where, None

    # ------------------------------------------------------------ recovery
    def _recover(self, goal: ActionGoal, reason: str, target: Optional[str]) -> None:
        """After the action gave up: robot_at for the waypoint the robot is at, or, when it is
        at none, for the nearest one it can drive to first; it stands where it ends up."""
        pose = self.pose_at_rest()
        if pose is None:
            rospy.logerr("%s: action %d failed (%s) and there is no odometry: %s not "
                         "restored", self.log_prefix, goal.action_id, reason, self.location_predicate)
            return
        prefer = [goal.bindings.get(self.from_key), target]
        where = recovered_waypoint(self.world, pose[0], pose[1], self.tolerance,
                                   [p for p in prefer if p])
        if where is None:
            # even after a cancel: a robot recorded nowhere cannot be replanned
            for name in waypoints_by_distance(self.world, pose[0], pose[1])[:3]:
                rospy.logwarn("%s: action %d failed at (%.2f, %.2f), at no waypoint: driving to "
                              "%s", self.log_prefix, goal.action_id, pose[0], pose[1], name)
                ok, _, _, why = self._drive(self.world.waypoints[name], None, goal.action_id)
                if ok:
                    where = name
                    break
                self.cmd_pub.publish(Twist())
                self._park_here()
                rospy.logwarn("%s: cannot reach %s: %s", self.log_prefix, name, why)
        if where is None:
            rospy.logerr("%s: action %d failed (%s); the robot is at no waypoint: %s not "
                         "restored", self.log_prefix, goal.action_id, reason, self.location_predicate)
            self.location = None
            return
        self._move_location(where, "recovery of action %d (%s)" % (goal.action_id, reason), goal)


def main() -> None:
    run_interface(GotoWaypoint, "goto_waypoint_interface")
