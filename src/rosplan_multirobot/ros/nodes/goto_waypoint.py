"""goto_waypoint: ask nav_multirobot for a space-time path to the waypoint's cell and follow it
with the odometry-only path follower (rosplan_multirobot.execution), in plan order with every
other robot.

Every robot's interface publishes the path it got on /robot_paths (RobotPath) and listens to
everyone's (and to nav's yield moves); with /sub_goal_achieved (each robot's progress) this is the
board the follower consults before entering a cell (one board for the robots of a process:
ros/adapters/board_feed.py). What a goto does (the check of its `from`,
local repair within the action's time budget, ~action_timeout_factor x the dispatched duration as
the dispatcher counts it, recovery, yield moves between actions) is execution/goto.py's; the
odometry, nav's services and the topics it drives through are ros/adapters/goto_ports.py's.
A dispatch whose `to` is not a waypoint is answered with a failure.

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
import threading
from typing import Any, Optional, Tuple

import rospy
from nav_msgs.msg import Odometry

from rosplan_multirobot.actions.recovery import moved_location_facts, recovered_waypoint
from rosplan_multirobot.execution.controller import ControllerGains, FollowerBase
from rosplan_multirobot.execution.goto import GotoCore, GotoSettings
from rosplan_multirobot.execution.repair import RepairPolicy, fail_drive_for
from rosplan_multirobot.nav.navigator import PathKind
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.ros.adapters.action_interface import ActionGoal, ActionInterface, serve
from rosplan_multirobot.ros.adapters.board_feed import BoardFeed
from rosplan_multirobot.ros.adapters.goto_ports import RosGotoPorts
from rosplan_multirobot.ros.adapters.node_context import NodeContext
from rosplan_multirobot.world import load_world


class GotoWaypoint(ActionInterface):
    def __init__(self, node: Optional[NodeContext] = None) -> None:
        super().__init__(DEFAULT_VOCABULARY.drive, node=node)   # ~pddl_action_name overrides it
        self.rollback_on_failure = False     # recovery puts robot_at where the robot really is
        get = self.node.get_param
        self.world = load_world(get("world"))
        self.to_key = get("to_param_key", DEFAULT_VOCABULARY.to_key)
        self.from_key = get("from_param_key", DEFAULT_VOCABULARY.from_key)
        wp = get("initial_waypoint", "")
        ix, iy = self.world.waypoint_position(wp) if wp else (float(get("initial_x")), float(get("initial_y")))
        tolerance = float(get("at_waypoint_tolerance", self.world.resolution / 2))
        resolve = self.node.resolve
        self.plan_path_service = resolve(get("plan_path_service", "/nav_multirobot/plan_path"))
        nav_ns = rospy.names.namespace(self.plan_path_service)
        self.park_service = resolve(get("park_service", rospy.names.ns_join(nav_ns, "park")))
        reservations_service = resolve(get("reservations_service", rospy.names.ns_join(nav_ns, "reservations")))
        self.yields_topic = resolve(get("yields_topic", rospy.names.ns_join(nav_ns, "yields")))
        self.gains = ControllerGains(max_linear=float(get("max_linear_speed", 0.5)),
                                     max_angular=float(get("max_angular_speed", 2.5)))
        self.location_predicate = get("location_predicate", DEFAULT_VOCABULARY.at)
        # s: the follower holds the robot rather than drive on a pose this old
        max_pose_age = float(get("max_pose_age", FollowerBase.max_pose_age))
        if max_pose_age <= 0.0:
            raise ValueError("~max_pose_age must be > 0 s, got %r" % max_pose_age)
        settings = GotoSettings(
            self.gains, block_timeout=float(get("block_timeout", 30.0)),
            parked_timeout=float(get("parked_timeout", 5.0)),
            # closer than this (m, centre to centre) at different plan times: keep the plan's order
            sync_distance=float(get("sync_distance", 0.44)),
            path_timeout=float(get("path_timeout", 0.0)),
            path_timeout_factor=float(get("path_timeout_factor", 3.0)),
            path_timeout_margin=float(get("path_timeout_margin", 20.0)),
            action_timeout_factor=float(get("action_timeout_factor", 0.0)),
            max_pose_age=max_pose_age, tolerance=tolerance,
            fail_drive=fail_drive_for(str(get("fail_drives", "")), self.robot_name),
            from_key=self.from_key, location_predicate=self.location_predicate,
            odom_topic=resolve("odom"),
            policy=RepairPolicy(max_attempts=int(get("max_attempts", 12)),
                                max_queue_wait=float(get("max_queue_wait", 120.0))))
        # how paths are followed: ~path_mode, else nav's ~path_kind (read at the first drive:
        # nav sets it when it has started)
        self.path_kind_param = rospy.names.ns_join(nav_ns, "path_kind")
        mode = get("path_mode", "")
        self.path_mode = PathKind("cells" if mode == "grid" else mode) if mode else None
        self.heartbeat_period = float(get("heartbeat_period", 0.5))
        self.ports = RosGotoPorts(self.robot_name, self.world, (ix, iy, float(get("initial_yaw", 0.0))),
                                  (self.plan_path_service, self.park_service, reservations_service),
                                  float(get("control_rate", 20.0)), float(get("path_settle_wall_time", 0.2)),
                                  self._path_kind, self.log_prefix)
        # the waypoint the knowledge base has this robot at (what recovery moves)
        self.feed = BoardFeed.of_process(self.yields_topic)
        self.core = GotoCore(self.robot_name, self.world, settings, self.ports,
                             wp or recovered_waypoint(self.world, ix, iy, tolerance),
                             board=self.feed.board, board_lock=self.feed.lock)

    @property
    def location(self) -> Optional[str]:
        return self.core.location

    def setup(self) -> None:
        self.ports.connect(self.node.resolve(self.node.get_param("cmd_vel_topic", "cmd_vel")),
                           self.heartbeat_period)
        rospy.Subscriber(self.node.resolve(self.node.get_param("odom_topic", "odom")), Odometry,
                         self.ports.on_odom, queue_size=1)
        self.feed.join(self.core)      # /robot_paths, nav's yields, /sub_goal_achieved
        threading.Thread(target=self._yield_worker, daemon=True).start()

    def _path_kind(self) -> PathKind:
        """How paths are followed: ~path_mode, else nav's ~path_kind (read once)."""
        if self.path_mode is None:
            self.path_mode = PathKind(self.node.params.get(self.path_kind_param, PathKind.CELLS.value))
        return self.path_mode

    # ------------------------------------------------------------ behaviour
    def execute(self, goal: ActionGoal) -> Tuple[bool, str]:
        target = goal.bindings.get(self.to_key)
        if target not in self.world.waypoints:
            return False, "unknown waypoint %r in world '%s' (parameter %s)" % (
                target, self.world.name, self.to_key)
        return self.core.goto(goal, goal.bindings.get(self.from_key), target, rospy.get_time(),
                              goal.duration, lambda where, why: self._move_location(where, why, goal))

    def _yield_worker(self) -> None:
        """Yield moves nav gives the robot between actions, driven when it is not busy."""
        while not rospy.is_shutdown():
            self.core.yield_ready.wait(1.0)
            self.core.yield_ready.clear()
            if self.core.yield_pending() and self.core.busy.acquire(blocking=False):
                try:
                    self.core.drive_pending_yield()
                finally:
                    self.ports.command(0.0, 0.0)
                    self.core.busy.release()

    def _move_location(self, where: str, why: str, goal: Any) -> None:
        """robot_at(robot, where) after a failed goto (whose at-start deleted its from)."""
        op = self.operator
        if op is not None and self.apply_effects:
            facts = moved_location_facts(op.start_del, dict(goal.bindings), self.from_key, None,
                                         where, self.predicate_keys, self.location_predicate)
            if self.apply_facts(facts, goal, why):
                rospy.logwarn("%s: %s: %s(%s, %s)", self.log_prefix, why, self.location_predicate,
                              self.robot_name, where)


def main() -> None:
    rospy.init_node("goto_waypoint_interface")
    serve(GotoWaypoint, "goto_waypoint_interface")
