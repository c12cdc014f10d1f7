"""ROS glue of the scenario tool: the mission monitor (used by `python -m rosplan_multirobot.scenario
run` and by the GUI's live view) and node `scenario_gui`, which serves the web page of
rosplan_multirobot.gui with live data from this ROS master.

The monitor only translates messages into calls on the pure MissionProgress and keeps the latest
robot poses and planned paths.
"""
import threading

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


def _params(msg):
    return {kv.key: kv.value for kv in msg.parameters}


def _pose_of(msg):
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

    def __init__(self, robots, goal_ends, pose_topic="ground_truth", vocabulary=None):
        self.lock = threading.Lock()
        self.progress = MissionProgress(dict(goal_ends))
        if vocabulary is not None:     # the scenario's names (its robot key also comes recorded)
            self.progress.robot_key = vocabulary.robot_key
            self.progress.drive, self.progress.to_key = vocabulary.drive, vocabulary.to_key
        self.poses = {}
        self.paths = {}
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

    def close(self):
        for s in self.subscribers:
            s.unregister()

    @staticmethod
    def _now():
        return rospy.get_time()

    def _on_plan(self, msg):
        plan_id = msg.plan[0].plan_id if msg.plan else -1
        with self.lock:
            self.progress.on_plan(plan_id, [
                {"action_id": a.action_id, "name": a.name, "params": _params(a),
                 "dispatch_time": a.dispatch_time, "duration": a.duration} for a in msg.plan])

    def _on_dispatch(self, msg):
        with self.lock:
            self.progress.on_dispatch(msg.plan_id, msg.action_id, msg.name, _params(msg), self._now())

    def _on_feedback(self, msg):
        reason = next((kv.value for kv in msg.information if kv.key == "reason"), "")
        with self.lock:
            self.progress.on_feedback(msg.plan_id, msg.action_id, msg.status, self._now(), reason)

    def _on_status(self, msg):
        with self.lock:
            self.progress.on_status(msg.stage, msg.ok, msg.goal_achieved, msg.final, msg.detail)

    def _on_doors(self, msg):
        with self.lock:
            self.progress.on_doors(msg.data)

    def _on_robot_key(self, msg):
        with self.lock:
            self.progress.robot_key = msg.data

    def _on_path(self, msg):
        with self.lock:
            self.paths[msg.robot_name] = [[s.x, s.y] for s in msg.steps]

    def _on_pose(self, robot, raw):
        try:
            cls = get_message_class(raw._connection_header["type"])
            x, y = _pose_of(cls().deserialize(raw._buff))
        except Exception as e:  # an unexpected pose type must not kill the monitor
            rospy.logwarn_throttle(10, "scenario monitor: cannot read the pose of %s: %s" % (robot, e))
            return
        with self.lock:
            self.poses[robot] = [round(x, 3), round(y, 3)]

    def snapshot(self):
        with self.lock:
            snap = self.progress.snapshot()
            snap["poses"] = dict(self.poses)
            snap["paths"] = dict(self.paths)
            snap["time"] = self._now()
        return snap

    def line(self):
        with self.lock:
            return self.progress.line()

    @property
    def finished(self):
        with self.lock:
            return self.progress.finished


class RosLiveSource:
    """The GUI server's live-data source on this node's master: a monitor per launched scenario."""

    def __init__(self):
        self.monitor = None

    def start(self, scenario):
        if self.monitor:
            self.monitor.close()
        self.monitor = MissionMonitor(list(scenario.robots), scenario.goals.robots,
                                      vocabulary=scenario.vocabulary)

    def snapshot(self):
        return self.monitor.snapshot() if self.monitor else None


def main() -> None:
    """Node scenario_gui. Params: ~host, ~port (0: any free port; the URL is set as ~url),
    ~out_dir, ~allowed_roots (a list, or directories separated by ':'), ~allowed_hosts,
    ~max_body, ~read_timeout. The page is served from a thread; the main thread spins, so
    rospy's SIGINT/SIGTERM handling ends the node and the server stops after spin returns."""
    import os

    from rosplan_multirobot.gui.security import parse_roots
    from rosplan_multirobot.gui.server import MAX_BODY, READ_TIMEOUT, GuiServer
    rospy.init_node("scenario_gui")
    host = rospy.get_param("~host", "127.0.0.1")
    port = int(rospy.get_param("~port", 8085))
    out_root = rospy.get_param("~out_dir", os.path.join(os.environ.get("ROS_HOME", "/tmp"), "scenarios"))
    roots = parse_roots(rospy.get_param("~allowed_roots", ""))
    missing = [r for r in roots if not os.path.isdir(os.path.expanduser(r))]
    if missing:
        rospy.logfatal("scenario_gui: ~allowed_roots: no such directory: %s", ", ".join(missing))
        raise SystemExit(1)
    try:
        server = GuiServer(host, port, out_root, live=RosLiveSource(), launch_env=dict(os.environ),
                           allowed_roots=roots,
                           allowed_hosts=parse_roots(rospy.get_param("~allowed_hosts", "")),
                           max_body=int(rospy.get_param("~max_body", MAX_BODY)),
                           read_timeout=float(rospy.get_param("~read_timeout", READ_TIMEOUT)))
    except OSError as e:
        rospy.logfatal("scenario_gui: cannot serve on %s:%d: %s", host, port, e.strerror)
        raise SystemExit(1) from e
    server.start_background()
    rospy.set_param("~url", server.url)
    rospy.loginfo("scenario GUI at %s (allowed roots: %s)", server.url, ", ".join(server.roots.roots))
    rospy.spin()
    server.shutdown()
