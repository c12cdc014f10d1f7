"""The scenario tool's mission monitor, used by `python -m rosplan_multirobot.scenario run`
(ros/nodes/scenario_run.py) and by the GUI's live view (ros/nodes/scenario_gui.py): it only
translates messages into calls on the pure MissionProgress and keeps the latest robot poses and
planned paths."""
import threading
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import rospy
from roslib.message import get_message_class
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, CompletePlan
from std_msgs.msg import String

from rosplan_multirobot.msg import MissionStatus, RobotPath
from rosplan_multirobot.scenario.progress import MissionProgress

DISPATCH_TOPIC = "/kcl_rosplan/action_dispatch"
FEEDBACK_TOPIC = "/kcl_rosplan/action_feedback"
PLAN_TOPIC = "/rosplan_parsing_interface/complete_plan"
STATUS_TOPIC = "/rosplan_mission/status"
PATHS_TOPIC = "/robot_paths"
DOORS_TOPIC = "/door_states"
ROBOT_KEY_TOPIC = "/rosplan_plan_dispatcher/robot_param_key"


def _params(msg: Any) -> Dict[str, str]:
    return {kv.key: kv.value for kv in msg.parameters}


def _pose_of(msg: Any) -> Tuple[float, float]:
    """(x, y) of an Odometry, PoseWithCovarianceStamped, PoseStamped, Pose or Pose2D message."""
    while not hasattr(msg, "x"):
        if hasattr(msg, "position"):
            msg = msg.position
        elif hasattr(msg, "pose"):
            msg = msg.pose
        else:
            raise ValueError("no pose in a %s message" % type(msg).__name__)
    return float(msg.x), float(msg.y)


class MissionMonitor:
    """Subscribes the plan, dispatch, feedback and mission-status topics and each robot's pose."""

    def __init__(self, robots: Sequence[str], goal_ends: Mapping[str, str], pose_topic: str = "ground_truth",
                 vocabulary: Optional[Any] = None) -> None:
        self.lock = threading.Lock()
        self.progress = MissionProgress(dict(goal_ends))
        if vocabulary is not None:     # the scenario's names (its robot key also comes recorded)
            self.progress.robot_key = vocabulary.robot_key
            self.progress.drive, self.progress.to_key = vocabulary.drive, vocabulary.to_key
        self.poses: Dict[str, List[float]] = {}
        self.paths: Dict[str, List[List[int]]] = {}
        self.subscribers = [
            rospy.Subscriber(PLAN_TOPIC, CompletePlan, self._on_plan, queue_size=5),
            rospy.Subscriber(DISPATCH_TOPIC, ActionDispatch, self._on_dispatch, queue_size=100),
            rospy.Subscriber(FEEDBACK_TOPIC, ActionFeedback, self._on_feedback, queue_size=100),
            rospy.Subscriber(STATUS_TOPIC, MissionStatus, self._on_status, queue_size=10),
            rospy.Subscriber(PATHS_TOPIC, RobotPath, self._on_path, queue_size=50),
            rospy.Subscriber(DOORS_TOPIC, String, self._on_doors, queue_size=5),
            rospy.Subscriber(ROBOT_KEY_TOPIC, String, self._on_robot_key, queue_size=1),
        ]
        for robot in robots:
            # AnyMsg: the simulator's pose type is decoded from the connection header, so
            # Odometry, PoseStamped or Pose2D all work.
            self.subscribers.append(rospy.Subscriber(
                "/%s/%s" % (robot, pose_topic), rospy.AnyMsg,
                lambda msg, r=robot: self._on_pose(r, msg), queue_size=1))

    def close(self) -> None:
        for s in self.subscribers:
            s.unregister()

    @staticmethod
    def _now() -> float:
        return float(rospy.get_time())

    def _on_plan(self, msg: Any) -> None:
        plan_id = msg.plan[0].plan_id if msg.plan else -1
        with self.lock:
            self.progress.on_plan(plan_id, [
                {"action_id": a.action_id, "name": a.name, "params": _params(a),
                 "dispatch_time": a.dispatch_time, "duration": a.duration} for a in msg.plan])

    def _on_dispatch(self, msg: Any) -> None:
        with self.lock:
            self.progress.on_dispatch(msg.plan_id, msg.action_id, msg.name, _params(msg), self._now(),
                                      float(msg.dispatch_time), float(msg.duration))

    def _on_feedback(self, msg: Any) -> None:
        reason = next((kv.value for kv in msg.information if kv.key == "reason"), "")
        with self.lock:
            self.progress.on_feedback(msg.plan_id, msg.action_id, msg.status, self._now(), reason)

    def _on_status(self, msg: Any) -> None:
        goals = [{"id": g.id, "goals": list(g.goals), "state": g.state, "reason": g.reason,
                  "plan": g.plan, "received": g.received, "finished": g.finished} for g in msg.goals]
        with self.lock:
            if msg.stage == "goals":       # a goal order changed: the mission goes on
                self.progress.on_goals(goals)
                return
            self.progress.on_status(msg.stage, msg.ok, msg.goal_achieved, msg.final, msg.detail)
            if goals:
                self.progress.on_goals(goals)

    def _on_doors(self, msg: Any) -> None:
        with self.lock:
            self.progress.on_doors(msg.data)

    def _on_robot_key(self, msg: Any) -> None:
        with self.lock:
            self.progress.robot_key = msg.data

    def _on_path(self, msg: Any) -> None:
        with self.lock:
            self.paths[msg.robot_name] = [[s.x, s.y] for s in msg.steps]

    def _on_pose(self, robot: str, raw: Any) -> None:
        try:
            cls = get_message_class(raw._connection_header["type"])
            x, y = _pose_of(cls().deserialize(raw._buff))
        except Exception as e:  # an unexpected pose type must not kill the monitor
            rospy.logwarn_throttle(10, "scenario monitor: cannot read the pose of %s: %s" % (robot, e))
            return
        with self.lock:
            self.poses[robot] = [round(x, 3), round(y, 3)]

    def snapshot(self) -> Dict[str, Any]:
        with self.lock:
            snap = self.progress.snapshot()
            snap["poses"] = dict(self.poses)
            snap["paths"] = dict(self.paths)
            snap["time"] = self._now()
        return snap

    def line(self) -> str:
        with self.lock:
            return self.progress.line()

    @property
    def finished(self) -> bool:
        with self.lock:
            return self.progress.finished


class RosLiveSource:
    """The GUI server's live-data source on this node's master: a monitor per launched scenario."""

    def __init__(self) -> None:
        self.monitor: Optional[MissionMonitor] = None

    def start(self, scenario: Any) -> None:
        if self.monitor:
            self.monitor.close()
        self.monitor = MissionMonitor(list(scenario.robots), scenario.goals.robots,
                                      vocabulary=scenario.vocabulary)

    def snapshot(self) -> Optional[Dict[str, Any]]:
        return self.monitor.snapshot() if self.monitor else None


