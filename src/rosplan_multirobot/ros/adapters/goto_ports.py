"""The goto core's ports (execution/goto.py GotoPorts) on ROS: the robot's odometry as a world pose
(odometry starts at zero at the robot's initial pose, so the world pose is the initial pose
composed with /<robot>/odom), nav_multirobot's plan_path, park and reservations services, the
velocity command, the robot's path on /robot_paths and its progress on /sub_goal_achieved.

Progress reports are not latched and a subscriber may connect late (many robots start at once
on 2 cores) or a message may be dropped: the latest report is repeated every ~heartbeat_period
wall seconds, driving or idle, so nobody waits on a lost message."""
import math
import threading
import time
import warnings
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import rospy
from geometry_msgs.msg import Twist

from rosplan_multirobot.angles import wrap_angle
from rosplan_multirobot.execution.goto import PlanAnswer, Standing
from rosplan_multirobot.execution.repair import DriveFailure
from rosplan_multirobot.execution.sync import PlanBoard, Step
from rosplan_multirobot.msg import RobotPath, SubGoalAchieved
from rosplan_multirobot.nav.navigator import Cell, PathKind, Pose
from rosplan_multirobot.ros.convert.path_msgs import OUTCOMES, steps_from_msg
from rosplan_multirobot.srv import GetReservations, ParkRobot, PlanPath, PlanPathRequest, PlanPathResponse

LEVELS: Dict[str, Callable[..., None]] = {"info": rospy.loginfo, "warn": rospy.logwarn, "error": rospy.logerr}


def yaw_of(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class RosGotoPorts:
    def __init__(self, robot: str, world: Any, initial: Pose, services: Tuple[str, str, str],
                 rate: float, settle: float, path_kind: Callable[[], PathKind], log_prefix: str) -> None:
        self.robot, self.world, self.initial = robot, world, initial
        self.plan_path_service, self.park_service, self.reservations_service = services
        self.rate, self.settle_time, self.log_prefix = rate, settle, log_prefix
        self.path_kind = path_kind
        self.pose_lock = threading.Lock()
        self._pose: Optional[Pose] = None
        self._pose_time: Optional[float] = None   # sim time the pose was measured (odom stamp)
        self.latest_report: Optional[Any] = None   # SubGoalAchieved of the current path, or None

    def connect(self, cmd_topic: str, heartbeat_period: float) -> None:
        # written in the control loop's own thread: a queued publisher hands every command to
        # a writer thread of its own (a wake-up and an interpreter-lock hand-over per command,
        # 2,000 a second for 100 robots in a fleet host); a Twist to the simulator or the base
        # driver on the same machine does not block
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SyntaxWarning)
            self.cmd_pub = rospy.Publisher(cmd_topic, Twist, queue_size=None)
        self.path_pub = rospy.Publisher("/robot_paths", RobotPath, queue_size=20, latch=True)
        self.subgoal_pub = rospy.Publisher("/sub_goal_achieved", SubGoalAchieved, queue_size=50)
        threading.Thread(target=self._heartbeat, args=(heartbeat_period,), daemon=True).start()

    # ------------------------------------------------------------ time
    def now(self) -> float:
        return float(rospy.get_time())

    def wall(self) -> float:
        return time.monotonic()

    def shutdown(self) -> bool:
        return bool(rospy.is_shutdown())

    def settle(self) -> None:
        time.sleep(self.settle_time)

    def ticker(self) -> Callable[[], None]:
        sleep: Callable[[], None] = rospy.Rate(self.rate).sleep
        return sleep

    def log(self, level: str, text: str) -> None:
        if level == "throttled":
            rospy.logwarn_throttle(5.0, "%s: %s" % (self.log_prefix, text))
        else:
            LEVELS[level]("%s: %s", self.log_prefix, text)

    # ------------------------------------------------------------ odometry
    def on_odom(self, msg: Any) -> None:
        ox, oy = msg.pose.pose.position.x, msg.pose.pose.position.y
        oyaw = yaw_of(msg.pose.pose.orientation)
        ix, iy, iyaw = self.initial
        c, s = math.cos(iyaw), math.sin(iyaw)
        pose = (ix + c * ox - s * oy, iy + s * ox + c * oy, wrap_angle(iyaw + oyaw))
        stamp = msg.header.stamp.to_sec()
        with self.pose_lock:
            self._pose = pose
            # an unstamped odometry is taken as measured when it arrives
            self._pose_time = stamp if stamp > 0.0 else rospy.get_time()

    def pose(self) -> Tuple[Optional[Pose], Optional[float]]:
        with self.pose_lock:
            return self._pose, self._pose_time

    def current_pose(self, timeout: float = 5.0) -> Optional[Pose]:
        end = rospy.get_time() + timeout
        while not rospy.is_shutdown():
            with self.pose_lock:
                if self._pose is not None:
                    return self._pose
            if rospy.get_time() > end:
                return None
            rospy.sleep(0.05)
        return None

    def pose_at_rest(self, timeout: float = 3.0) -> Optional[Pose]:
        """The pose once the robot has come to rest after the stop command (it decelerates for
        a while: parked on the cell it was in at the stop command, it may coast into the next
        one, where nobody expects it), or the latest pose after `timeout` sim seconds."""
        pose = self.current_pose(timeout=1.0)
        stamp = self.pose()[1]
        end = rospy.get_time() + timeout
        while pose is not None and not rospy.is_shutdown() and rospy.get_time() < end:
            rospy.sleep(0.1)
            now, now_stamp = self.pose()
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

    # ------------------------------------------------------------ nav
    def plan(self, start: Cell, heading: int, goal: Cell) -> PlanAnswer:
        req = PlanPathRequest(robot_name=self.robot, start_x=start[0], start_y=start[1],
                              start_heading=heading, goal_x=goal[0], goal_y=goal[1], earliest_start_step=-1)
        try:
            rospy.wait_for_service(self.plan_path_service, timeout=10.0)
            res = rospy.ServiceProxy(self.plan_path_service, PlanPath)(req)
        except (rospy.ROSException, rospy.ServiceException) as e:
            return PlanAnswer(failure=DriveFailure.NAV_UNAVAILABLE,
                              why="path service %s unavailable: %s" % (self.plan_path_service, e))
        answer = PlanAnswer(steps=steps_from_msg(res.steps), wire=res.steps, message=res.message,
                            reserved=bool(res.success or (res.outcome == PlanPathResponse.QUEUED and res.steps)))
        if not res.success or not res.steps:
            answer.failure, answer.outcome = DriveFailure.NO_PATH, OUTCOMES.get(res.outcome)
            answer.why = "no path from %s to %s: %s" % (start, goal, res.message)
        return answer

    def park(self, pose: Pose) -> Tuple[bool, Optional[Standing]]:
        try:
            rospy.wait_for_service(self.park_service, timeout=10.0)
            res = rospy.ServiceProxy(self.park_service, ParkRobot)(robot_name=self.robot, x=pose[0],
                                                                   y=pose[1], yaw=pose[2])
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logerr("%s: cannot park at (%.2f, %.2f): %s", self.log_prefix, pose[0], pose[1], e)
            return False, None
        if not res.success:
            rospy.logwarn("%s: %s", self.log_prefix, res.message)
        if res.outcome == PlanPathResponse.BAD_REQUEST:
            return True, None
        return True, Standing(steps_from_msg([res.standing])[0], res.standing)

    def merge_reservations(self, board: PlanBoard, lock: threading.Lock) -> None:
        """Fill the board with nav_multirobot's reservation table for robots whose RobotPath has
        not arrived (robots driven by other tools, or a message still in flight)."""
        try:
            res = rospy.ServiceProxy(self.reservations_service, GetReservations)()
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logdebug("%s: no reservations from %s: %s", self.log_prefix, self.reservations_service, e)
            return
        cells: Dict[str, List[Step]] = {}
        for i, x, y, step in zip(res.robot_index, res.x, res.y, res.step, strict=True):
            # the table gives cells only: their centres stand in for a timed path's poses
            cells.setdefault(res.robots[i], []).append(
                Step(step, x, y, 0, pose=self.world.cell_center((x, y)) + (0.0,)))
        with lock:
            for robot, steps in cells.items():
                if robot != self.robot and robot not in board.paths:
                    board.set_path(robot, steps)

    # ------------------------------------------------------------ outputs
    def command(self, linear: float, angular: float) -> None:
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = linear, angular
        self.cmd_pub.publish(cmd)

    def publish_path(self, action_id: int, wire: Sequence[Any]) -> None:
        self.path_pub.publish(RobotPath(stamp=rospy.Time.now(), robot_name=self.robot,
                                        action_id=action_id, steps=list(wire)))

    def report(self, step: Optional[Step]) -> None:
        if step is None:
            self.latest_report = None
            return
        msg = SubGoalAchieved(robot_name=self.robot, x=step.x, y=step.y, step=step.step)
        self.latest_report = msg
        self.subgoal_pub.publish(msg)

    def _heartbeat(self, period: float) -> None:
        while not rospy.is_shutdown():
            time.sleep(period)
            msg = self.latest_report
            if msg is not None:
                try:
                    self.subgoal_pub.publish(msg)
                except rospy.ROSException:
                    return
