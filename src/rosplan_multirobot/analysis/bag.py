"""Read a run's rosbag into plain records with the rosbags library (no ROS installation needed).

Message types come from the bag itself (every ROS 1 connection carries its definition), so the
project's own types need no registration. Times are the bag's record times: the simulator's
clock when the run used use_sim_time.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

from rosbags.highlevel import AnyReader

DISPATCH = "/kcl_rosplan/action_dispatch"
FEEDBACK = "/kcl_rosplan/action_feedback"
# latched by the plan dispatcher: the operator parameter that names the robot of an action
ROBOT_KEY_TOPIC = "/rosplan_plan_dispatcher/robot_param_key"


@dataclass
class Run:
    # messages of the bag's own types (rosbags classes): Any
    dispatches: List[Tuple[float, Any]] = field(default_factory=list)
    feedback: List[Tuple[float, Any]] = field(default_factory=list)
    # robot -> [(t, x, y)]
    ground_truth: Dict[str, List[Tuple[float, float, float]]] = field(default_factory=dict)
    odometry: Dict[str, List[Tuple[float, float, float]]] = field(default_factory=dict)
    paths: List[Tuple[float, Any]] = field(default_factory=list)       # RobotPath
    contacts: List[Tuple[float, Any]] = field(default_factory=list)    # ContactEvent
    min_distance: List[Tuple[float, float]] = field(default_factory=list)
    mission: List[Tuple[float, Any]] = field(default_factory=list)     # MissionStatus
    doors: List[Tuple[float, str]] = field(default_factory=list)          # "a=closed,b=open"
    robot_key: Optional[str] = None  # the dispatcher's robot parameter key, if it was recorded
    start: float = 0.0
    end: float = 0.0


def _xy(msg: Any) -> Tuple[float, float]:
    """Position of an Odometry, PoseStamped, Pose or Pose2D message."""
    p = msg
    for attr in ("pose", "pose"):
        if hasattr(p, attr) and not hasattr(p, "x"):
            p = getattr(p, attr)
    if hasattr(p, "position"):
        p = p.position
    return float(p.x), float(p.y)


def read_bag(path: str) -> Run:
    run = Run()
    times = []
    with AnyReader([Path(path)]) as reader:
        for conn, stamp, raw in reader.messages():
            t = stamp * 1e-9
            times.append(t)
            topic = conn.topic
            msgtype = conn.msgtype
            try:
                msg: Any = reader.deserialize(raw, msgtype)   # a message of any recorded type
            except Exception:       # a type we cannot decode: skip it, keep the rest
                continue
            if topic.endswith("action_dispatch"):
                run.dispatches.append((t, msg))
            elif topic.endswith("action_feedback"):
                run.feedback.append((t, msg))
            elif topic.endswith("/ground_truth") or topic.endswith("/odom"):
                robot = topic.strip("/").split("/")[0]
                x, y = _xy(msg)
                target = run.ground_truth if topic.endswith("/ground_truth") else run.odometry
                target.setdefault(robot, []).append((t, x, y))
            elif msgtype.endswith("/RobotPath"):
                run.paths.append((t, msg))
            elif msgtype.endswith("/ContactEvent"):
                run.contacts.append((t, msg))
            elif topic.endswith("min_robot_distance"):
                run.min_distance.append((t, float(msg.data)))
            elif msgtype.endswith("/MissionStatus"):
                run.mission.append((t, msg))
            elif topic == ROBOT_KEY_TOPIC:
                run.robot_key = str(msg.data)
            elif topic.endswith("/door_states"):
                run.doors.append((t, str(msg.data)))
    if times:
        run.start, run.end = min(times), max(times)
    return run
