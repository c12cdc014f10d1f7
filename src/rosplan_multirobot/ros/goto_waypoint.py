"""goto_waypoint: ask nav_multirobot for a space-time path to the waypoint's cell and follow it
with the odometry-only path follower (rosplan_multirobot.execution), in plan order with every
other robot.

Every robot's interface publishes the path it got on /robot_paths (RobotPath) and listens to
everyone's; with /sub_goal_achieved (each robot's progress) this is the board the follower
consults before entering a cell. Odometry starts at zero at the robot's initial pose, so the
world pose is the initial pose composed with /<robot>/odom.
"""
import math
import threading
import time

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry

from rosplan_multirobot.actions.recovery import location_facts, nearest_waypoint
from rosplan_multirobot.execution.controller import RUNNING, SUCCEEDED, ControllerGains, PathFollower
from rosplan_multirobot.execution.parking import earliest_start_step
from rosplan_multirobot.execution.sync import PlanBoard, Step
from rosplan_multirobot.execution.timed import TimedPathFollower
from rosplan_multirobot.msg import RobotPath, SubGoalAchieved
from rosplan_multirobot.ros.action_interface import ActionInterface, run_interface
from rosplan_multirobot.srv import CancelPath, GetReservations, PlanPath, PlanPathRequest
from rosplan_multirobot.world import load_world


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def steps_from_msg(steps):
    return [Step(s.step, s.x, s.y, s.heading, s.move, s.time, (s.pose.x, s.pose.y, s.pose.theta))
            for s in steps]


GRID, TIMED_POSES = "grid", "timed_poses"


class GotoWaypoint(ActionInterface):
    def __init__(self):
        super().__init__("goto_waypoint")
        self.rollback_on_failure = False     # _recover puts robot_at where the robot really is
        world_path = rospy.get_param("~world")
        self.world = load_world(world_path)
        self.to_key = rospy.get_param("~to_param_key", "to")
        wp = rospy.get_param("~initial_waypoint", "")
        if wp:
            ix, iy = self.world.waypoint_position(wp)
        else:
            ix, iy = float(rospy.get_param("~initial_x")), float(rospy.get_param("~initial_y"))
        self.initial = (ix, iy, float(rospy.get_param("~initial_yaw", 0.0)))
        self.plan_path_service = rospy.get_param("~plan_path_service", "/nav_multirobot/plan_path")
        self.reservations_service = rospy.get_param("~reservations_service",
                                                    "/nav_multirobot/reservations")
        self.rate = float(rospy.get_param("~control_rate", 20.0))
        self.block_timeout = float(rospy.get_param("~block_timeout", 30.0))
        self.gains = ControllerGains(max_linear=float(rospy.get_param("~max_linear_speed", 0.5)),
                                     max_angular=float(rospy.get_param("~max_angular_speed", 2.5)))
        self.settle = float(rospy.get_param("~path_settle_wall_time", 0.2))
        # A drive that takes longer than this (sim seconds, 0 = no limit) fails by itself, so
        # the robot puts its robot_at back before the dispatcher's action timeout gives up.
        self.path_timeout = float(rospy.get_param("~path_timeout", 0.0))
        self.from_key = rospy.get_param("~from_param_key", "from")
        self.location_predicate = rospy.get_param("~location_predicate", "robot_at")
        self.cancel_service = rospy.get_param("~cancel_service", "/nav_multirobot/cancel")
        # Progress reports are not latched and a subscriber may connect late (8 robots start
        # at once on 2 cores) or a message may be dropped: the latest report is repeated every
        # ~heartbeat_period wall seconds, driving or idle, so nobody waits on a lost message.
        self.heartbeat_period = float(rospy.get_param("~heartbeat_period", 0.5))
        self.latest_report = None           # SubGoalAchieved of the current path, or None
        self.board = PlanBoard()
        self.board_lock = threading.Lock()
        self.pose = None
        self.pose_lock = threading.Lock()
        self.busy = threading.Lock()    # one robot drives one path at a time
        # ~path_mode: grid (cell by cell, turn then drive) or timed_poses (track the poses on
        # their planned times: nav_multirobot's roadmap backend). Default: from the path
        # service's node, timed_poses when its ~backend is roadmap.
        nav_ns = rospy.names.namespace(self.plan_path_service)
        backend = rospy.get_param(rospy.names.ns_join(nav_ns, "backend"), "grid")
        self.path_mode = rospy.get_param("~path_mode",
                                         TIMED_POSES if backend == "roadmap" else GRID)
        if self.path_mode not in (GRID, TIMED_POSES):
            raise ValueError("~path_mode %r: expected %s or %s" % (self.path_mode, GRID,
                                                                   TIMED_POSES))
        # closer than this (m, centre to centre) at different plan times: keep the plan's order
        self.sync_distance = float(rospy.get_param("~sync_distance", 0.44))

    def setup(self):
        self.cmd_pub = rospy.Publisher(rospy.get_param("~cmd_vel_topic", "cmd_vel"), Twist,
                                       queue_size=1)
        self.path_pub = rospy.Publisher("/robot_paths", RobotPath, queue_size=20, latch=True)
        self.subgoal_pub = rospy.Publisher("/sub_goal_achieved", SubGoalAchieved, queue_size=50)
        rospy.Subscriber(rospy.get_param("~odom_topic", "odom"), Odometry, self._on_odom,
                         queue_size=1)
        rospy.Subscriber("/robot_paths", RobotPath, self._on_path, queue_size=50)
        rospy.Subscriber("/sub_goal_achieved", SubGoalAchieved, self._on_subgoal, queue_size=200)
        threading.Thread(target=self._heartbeat, daemon=True).start()

    def _heartbeat(self):
        while not rospy.is_shutdown():
            time.sleep(self.heartbeat_period)
            msg = self.latest_report
            if msg is not None:
                try:
                    self.subgoal_pub.publish(msg)
                except rospy.ROSException:
                    return

    def _report(self, step):
        msg = SubGoalAchieved(robot_name=self.robot_name, x=step.x, y=step.y, step=step.step)
        self.latest_report = msg
        self.subgoal_pub.publish(msg)

    # ------------------------------------------------------------ inputs
    def _on_odom(self, msg):
        ox, oy = msg.pose.pose.position.x, msg.pose.pose.position.y
        oyaw = yaw_of(msg.pose.pose.orientation)
        ix, iy, iyaw = self.initial
        c, s = math.cos(iyaw), math.sin(iyaw)
        pose = (ix + c * ox - s * oy, iy + s * ox + c * oy,
                math.atan2(math.sin(iyaw + oyaw), math.cos(iyaw + oyaw)))
        with self.pose_lock:
            self.pose = pose

    def _on_path(self, msg):
        if msg.robot_name != self.robot_name:
            with self.board_lock:
                self.board.set_path(msg.robot_name, steps_from_msg(msg.steps))

    def _on_subgoal(self, msg):
        with self.board_lock:
            self.board.report(msg.robot_name, msg.step, (msg.x, msg.y))

    def _merge_reservations(self):
        """Fill the board with nav_multirobot's reservation table for robots whose RobotPath has
        not arrived (robots driven by other tools, or a message still in flight)."""
        try:
            res = rospy.ServiceProxy(self.reservations_service, GetReservations)()
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logdebug("%s: no reservations from %s: %s", self.log_prefix,
                           self.reservations_service, e)
            return
        cells = {}
        for i, x, y, step in zip(res.robot_index, res.x, res.y, res.step, strict=True):
            # the table gives cells only: their centres stand in for a timed path's poses
            cells.setdefault(res.robots[i], []).append(
                Step(step, x, y, 0, pose=self.world.cell_center((x, y)) + (0.0,)))
        with self.board_lock:
            for robot, steps in cells.items():
                if robot != self.robot_name and robot not in self.board.paths:
                    self.board.set_path(robot, steps)

    def current_pose(self, timeout=5.0):
        end = rospy.get_time() + timeout
        while not rospy.is_shutdown():
            with self.pose_lock:
                if self.pose is not None:
                    return self.pose
            if rospy.get_time() > end:
                return None
            rospy.sleep(0.05)
        return None

    def pose_at_rest(self, timeout=3.0):
        """The pose once the robot has come to rest after the stop command (it decelerates for
        a while: parked on the cell it was in at the stop command, it may coast into the next
        one, where nobody expects it), or the latest pose after `timeout` sim seconds."""
        pose = self.current_pose(timeout=1.0)
        end = rospy.get_time() + timeout
        while pose is not None and not rospy.is_shutdown() and rospy.get_time() < end:
            rospy.sleep(0.1)
            with self.pose_lock:
                now = self.pose
            if math.hypot(now[0] - pose[0], now[1] - pose[1]) < 1e-3 and \
                    abs(math.remainder(now[2] - pose[2], 2 * math.pi)) < 1e-3:
                return now
            pose = now
        return pose

    # ------------------------------------------------------------ behaviour
    def execute(self, goal):
        target = goal.bindings.get(self.to_key)
        if target not in self.world.waypoints:
            return False, "unknown waypoint '%s' in world '%s'" % (target, self.world.name)
        if not self.busy.acquire(timeout=1.0):
            return False, "robot %s is already driving a path" % self.robot_name
        try:
            ok, reason = self._drive(goal, self.world.waypoints[target])
            if not ok:
                self.cmd_pub.publish(Twist())
                self._recover(goal, reason)
            return ok, reason
        finally:
            self.cmd_pub.publish(Twist())
            self.busy.release()

    def _drive(self, goal, goal_cell):
        pose = self.current_pose()
        if pose is None:
            return False, "no odometry on %s" % rospy.resolve_name("odom")
        cell = self.world.cell_of(pose[0], pose[1])
        heading = int(round(pose[2] / (math.pi / 2))) % 4
        with self.board_lock:
            start_step = earliest_start_step(self.board, self.robot_name)
        req = PlanPathRequest(robot_name=self.robot_name, start_x=cell[0], start_y=cell[1],
                              start_heading=heading, goal_x=goal_cell[0], goal_y=goal_cell[1],
                              earliest_start_step=-1 if start_step is None else start_step)
        try:
            rospy.wait_for_service(self.plan_path_service, timeout=10.0)
            res = rospy.ServiceProxy(self.plan_path_service, PlanPath)(req)
        except (rospy.ROSException, rospy.ServiceException) as e:
            return False, "path service %s unavailable: %s" % (self.plan_path_service, e)
        if not res.success or not res.steps:
            return False, "no path from %s to %s: %s" % (cell, goal_cell, res.message)
        steps = steps_from_msg(res.steps)
        self.latest_report = None
        self.path_pub.publish(RobotPath(stamp=rospy.Time.now(), robot_name=self.robot_name,
                                        action_id=goal.action_id, steps=res.steps))
        rospy.loginfo("%s: path of %d steps from %s to %s (steps %d..%d)", self.log_prefix,
                      len(steps), cell, goal_cell, steps[0].step, steps[-1].step)
        # Paths planned just before ours travel on another connection; give them a moment to
        # arrive (in wall time: sim time may run many times faster) so the board is complete.
        time.sleep(self.settle)
        self._merge_reservations()
        with self.board_lock:
            if self.path_mode == TIMED_POSES:
                follower = TimedPathFollower(self.robot_name, steps, self.board, self.gains,
                                             self.block_timeout, self.sync_distance)
            else:
                follower = PathFollower(self.robot_name, steps, self.world.cell_center,
                                        self.board, self.gains, self.block_timeout)
        rate = rospy.Rate(self.rate)
        last_blocked = None
        started = rospy.get_time()
        while not rospy.is_shutdown():
            if goal.cancelled.is_set():
                follower.cancel("cancelled")
            if self.path_timeout > 0 and rospy.get_time() - started > self.path_timeout:
                follower.cancel("path not done after %.1f s (~path_timeout)" % self.path_timeout)
            with self.pose_lock:
                pose = self.pose
            with self.board_lock:
                tick = follower.tick(pose, rospy.get_time())
            for s in tick.reached:
                self._report(s)
            if tick.blocked_by != last_blocked and tick.blocked_by:
                rospy.loginfo("%s: waiting for %s", self.log_prefix, tick.blocked_by)
            last_blocked = tick.blocked_by
            if tick.status != RUNNING:
                break
            cmd = Twist()
            cmd.linear.x, cmd.angular.z = tick.linear, tick.angular
            self.cmd_pub.publish(cmd)
            rate.sleep()
        if follower.status == SUCCEEDED:
            return True, ""
        return False, follower.reason or "path following stopped"


    def _recover(self, goal, reason):
        """After a failed drive: robot_at back for the waypoint the robot is at (or nearest),
        and its reservations replaced by a parking on its real cell, so the replan finds a
        plan and nobody is planned through a robot that stopped."""
        pose = self.pose_at_rest()
        if pose is None:
            rospy.logerr("%s: action %d failed (%s) and there is no odometry: robot_at not "
                         "restored", self.log_prefix, goal.action_id, reason)
            return
        wp = nearest_waypoint(self.world.waypoints, self.world.cell_center, pose[0], pose[1])
        op = self.operator
        if wp is not None and op is not None and self.apply_effects:
            facts = location_facts(op.start_del, goal.bindings, self.from_key, wp,
                                   self.predicate_keys, self.location_predicate)
            if self.apply_facts(facts, goal, "recovery"):
                rospy.logwarn("%s: action %d failed (%s): %s(%s, %s) restored", self.log_prefix,
                              goal.action_id, reason, self.location_predicate, self.robot_name,
                              wp)
        try:
            rospy.ServiceProxy(self.cancel_service, CancelPath)(robot_name=self.robot_name)
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logwarn("%s: cannot cancel reservations at %s: %s", self.log_prefix,
                          self.cancel_service, e)
        # the old path is gone at nav_multirobot: repeating its last report would be logged
        # there as outside its reserved path every heartbeat
        self.latest_report = None
        cell = self.world.cell_of(pose[0], pose[1])
        heading = int(round(pose[2] / (math.pi / 2))) % 4
        req = PlanPathRequest(robot_name=self.robot_name, start_x=cell[0], start_y=cell[1],
                              start_heading=heading, goal_x=cell[0], goal_y=cell[1],
                              earliest_start_step=-1)
        try:
            res = rospy.ServiceProxy(self.plan_path_service, PlanPath)(req)
        except (rospy.ROSException, rospy.ServiceException) as e:
            res = None
            rospy.logwarn("%s: cannot park at %s: %s", self.log_prefix, cell, e)
        if res is not None and res.success and res.steps:
            # the parking is this robot's path now: others' boards and nav both learn it
            self.path_pub.publish(RobotPath(stamp=rospy.Time.now(), robot_name=self.robot_name,
                                            action_id=goal.action_id, steps=res.steps[:1]))
            self._report(steps_from_msg(res.steps[:1])[0])
        else:
            self.latest_report = None
            if res is not None:
                rospy.logwarn("%s: no parking reservation at %s: %s", self.log_prefix, cell,
                              res.message)


def main():
    run_interface(GotoWaypoint, "goto_waypoint_interface")
