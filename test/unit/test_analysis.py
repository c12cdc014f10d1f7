"""The analysis CLI on a synthetic bag written with rosbags (the format rosbag record writes)."""
import json
from pathlib import Path

import numpy as np
import pytest

rosbags = pytest.importorskip("rosbags")
from rosbags.rosbag1 import Writer  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402

from rosplan_multirobot.analysis.__main__ import main  # noqa: E402
from rosplan_multirobot.analysis.bag import read_bag  # noqa: E402
from rosplan_multirobot.analysis.metrics import compute_metrics, idle_time  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PKG = "rosplan_multirobot/msg/"
# ROSPlan's types come from its message package (upstream/), the project's from msg/
DISPATCH = "rosplan_dispatch_msgs/msg/"
MSG_DIRS = {PKG: ROOT / "msg", DISPATCH: ROOT / "upstream" / "rosplan_dispatch_msgs" / "msg"}


def typestore():
    ts = get_typestore(Stores.ROS1_NOETIC)
    types = {}
    for pkg, name in ((DISPATCH, "ActionDispatch"), (DISPATCH, "ActionFeedback"), (PKG, "PathStep"),
                      (PKG, "RobotPath"), (PKG, "ContactEvent"), (PKG, "GoalOrder"), (PKG, "MissionStatus")):
        types.update(get_types_from_msg((MSG_DIRS[pkg] / (name + ".msg")).read_text(), pkg + name))
    ts.register(types)
    return ts


def write_run(path):
    ts = typestore()
    KV = ts.types["diagnostic_msgs/msg/KeyValue"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    AD, AF = ts.types[DISPATCH + "ActionDispatch"], ts.types[DISPATCH + "ActionFeedback"]
    Odom = ts.types["nav_msgs/msg/Odometry"]
    Header = ts.types["std_msgs/msg/Header"]
    Pose, PoseCov = ts.types["geometry_msgs/msg/Pose"], ts.types["geometry_msgs/msg/PoseWithCovariance"]
    Point, Quat = ts.types["geometry_msgs/msg/Point"], ts.types["geometry_msgs/msg/Quaternion"]
    Twist, TwistCov = ts.types["geometry_msgs/msg/Twist"], ts.types["geometry_msgs/msg/TwistWithCovariance"]
    Vec = ts.types["geometry_msgs/msg/Vector3"]
    Step, RP = ts.types[PKG + "PathStep"], ts.types[PKG + "RobotPath"]
    Pose2D = ts.types["geometry_msgs/msg/Pose2D"]
    Contact, MS = ts.types[PKG + "ContactEvent"], ts.types[PKG + "MissionStatus"]
    ns = lambda t: int(t * 1e9)

    def odom(x, y, t):
        zero = Vec(0.0, 0.0, 0.0)
        return Odom(Header(0, Time(int(t), 0), "map"), "base",
                    PoseCov(Pose(Point(x, y, 0.0), Quat(0.0, 0.0, 0.0, 1.0)), np.zeros(36)),
                    TwistCov(Twist(zero, zero), np.zeros(36)))

    with Writer(path) as w:
        c = {}
        for topic, t in (("/kcl_rosplan/action_dispatch", DISPATCH + "ActionDispatch"),
                         ("/kcl_rosplan/action_feedback", DISPATCH + "ActionFeedback"),
                         ("/robot1/ground_truth", "nav_msgs/msg/Odometry"),
                         ("/robot2/ground_truth", "nav_msgs/msg/Odometry"),
                         ("/robot_paths", PKG + "RobotPath"), ("/contacts", PKG + "ContactEvent"),
                         ("/rosplan_mission/status", PKG + "MissionStatus")):
            c[topic] = w.add_connection(topic, t, typestore=ts)

        def put(topic, t, msg):
            w.write(c[topic], ns(t), ts.serialize_ros1(msg, c[topic].msgtype))

        put("/kcl_rosplan/action_dispatch", 100.0,
            AD(0, 1, "goto_waypoint", [KV("v", "robot1"), KV("from", "wp1"), KV("to", "wp3")], 10.0, 0.0))
        put("/kcl_rosplan/action_dispatch", 100.0,
            AD(1, 1, "goto_waypoint", [KV("v", "robot2"), KV("from", "wp0"), KV("to", "wp5")], 10.0, 0.0))
        put("/kcl_rosplan/action_feedback", 100.5, AF(0, 1, 1, []))
        put("/kcl_rosplan/action_feedback", 100.5, AF(1, 1, 1, []))
        put("/robot_paths", 100.4, RP(Time(100, 0), "robot1", 0,
                                      [Step(move=0, step=i, x=i, y=0, heading=0,
                                            pose=Pose2D(0.5 * i, 0.0, 0.0), time=float(i))
                                       for i in range(3)]))
        for i in range(0, 81):
            t = 100.0 + i * 0.1
            put("/robot1/ground_truth", t, odom(min(1.0, i * 0.02), 0.0, t))
            put("/robot2/ground_truth", t, odom(3.0 - min(1.0, i * 0.02), 0.0, t))
        put("/contacts", 104.0, Contact(Time(104, 0), "robot1", "wall", Point(0.0, 0.0, 0.0), 0.01))
        put("/kcl_rosplan/action_feedback", 106.0, AF(0, 1, 2, []))
        put("/kcl_rosplan/action_feedback", 108.0, AF(1, 1, 10, [KV("reason", "blocked")]))
        put("/rosplan_mission/status", 108.1, MS(1, "dispatch", False, False, True, 0, "failed", []))


def test_metrics_from_bag(tmp_path):
    bag = str(tmp_path / "run.bag")
    write_run(bag)
    m = compute_metrics(read_bag(bag))
    assert m["goal_achieved"] is False
    assert m["makespan"] == pytest.approx(8.0, abs=1e-6)
    assert [(a["robot"], a["start"], a["end"], a["outcome"]) for a in m["actions"]] == [
        ("robot1", 0.5, 6.0, "succeeded"), ("robot2", 0.5, 8.0, "failed")]
    assert m["contacts"] == 1 and m["robot_robot_contacts"] == 0
    # the robots close from 3 m to 1 m apart
    assert m["min_robot_distance"] == pytest.approx(1.0, abs=0.01)
    assert m["path_length_executed"]["robot1"] == pytest.approx(1.0, abs=1e-6)
    assert m["path_length_planned"] == {"robot1": 1.0}
    assert m["idle_time"]["robot1"] == pytest.approx(8.0 - 5.5)


def test_cli_writes_json_and_plots(tmp_path, capsys):
    bag = str(tmp_path / "run.bag")
    write_run(bag)
    out = tmp_path / "out"
    assert main([bag, "--out", str(out), "--world", str(ROOT / "worlds" / "doors.yaml")]) == 0
    data = json.loads((out / "metrics.json").read_text())
    assert data["actions_failed"] == 1
    for name in ("gantt.png", "trajectories.png", "distances.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "makespan: 8.00 s" in capsys.readouterr().out


def test_cli_missing_bag_is_a_clear_error(tmp_path, capsys):
    assert main([str(tmp_path / "nope.bag"), "--out", str(tmp_path)]) == 2
    assert "no such bag" in capsys.readouterr().err


def test_idle_time_merges_overlapping_actions():
    rows = [{"robot": "r", "start": 0.0, "dispatch": 0.0, "end": 4.0},
            {"robot": "r", "start": 2.0, "dispatch": 2.0, "end": 5.0},
            {"robot": "r", "start": 7.0, "dispatch": 7.0, "end": 9.0}]
    assert idle_time(rows, "r", 10.0) == pytest.approx(3.0)
