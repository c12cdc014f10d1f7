"""The analysis on bags of domains the project never shipped: the robot from the recorded robot
parameter key (never the first parameter), cancelled vs failed, plans whose action ids restart,
robot-wall contacts, arrival by pose, no empty plots, 26 robots in natural order."""
import itertools
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")
from rosbags.rosbag1 import Writer  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402

from rosplan_multirobot.analysis.__main__ import main, summary  # noqa: E402
from rosplan_multirobot.analysis.bag import ROBOT_KEY_TOPIC, read_bag  # noqa: E402
from rosplan_multirobot.analysis.metrics import compute_metrics  # noqa: E402
from rosplan_multirobot.analysis.palette import ROBOT_COLOURS, natural_sorted, robot_colours  # noqa: E402
from rosplan_multirobot.world import load_world  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PKG = "rosplan_multirobot/msg/"
# ROSPlan's types come from its message package (upstream/), the project's from msg/
DISPATCH = "rosplan_dispatch_msgs/msg/"
MSG_DIRS = {PKG: ROOT / "msg", DISPATCH: ROOT / "upstream" / "rosplan_dispatch_msgs" / "msg"}


class Bag:
    """Writes the topics the recorder keeps, with the messages' real definitions."""

    def __init__(self, path):
        self.ts = get_typestore(Stores.ROS1_NOETIC)
        types = {}
        for pkg, name in ((DISPATCH, "ActionDispatch"), (DISPATCH, "ActionFeedback"), (PKG, "PathStep"),
                          (PKG, "RobotPath"), (PKG, "ContactEvent"), (PKG, "GoalOrder"), (PKG, "MissionStatus")):
            types.update(get_types_from_msg((MSG_DIRS[pkg] / (name + ".msg")).read_text(), pkg + name))
        self.ts.register(types)
        self.t = self.ts.types
        self.writer = Writer(path)
        self.writer.open()
        self.conns = {}

    def put(self, topic, msgtype, t, msg):
        if topic not in self.conns:
            self.conns[topic] = self.writer.add_connection(topic, msgtype, typestore=self.ts)
        conn = self.conns[topic]
        self.writer.write(conn, int(t * 1e9), self.ts.serialize_ros1(msg, conn.msgtype))

    def robot_key(self, t, key):
        self.put(ROBOT_KEY_TOPIC, "std_msgs/msg/String", t, self.t["std_msgs/msg/String"](key))

    def dispatch(self, t, plan, action, name, params, duration=5.0):
        KV = self.t["diagnostic_msgs/msg/KeyValue"]
        self.put("/kcl_rosplan/action_dispatch", DISPATCH + "ActionDispatch", t, self.t[DISPATCH + "ActionDispatch"](
            action, plan, name, [KV(k, v) for k, v in params.items()], duration, 0.0))

    def feedback(self, t, plan, action, status):
        self.put("/kcl_rosplan/action_feedback", DISPATCH + "ActionFeedback", t,
                 self.t[DISPATCH + "ActionFeedback"](action, plan, status, []))

    def pose(self, robot, t, x, y):
        T = self.t
        zero = T["geometry_msgs/msg/Vector3"](0.0, 0.0, 0.0)
        msg = T["nav_msgs/msg/Odometry"](
            T["std_msgs/msg/Header"](0, T["builtin_interfaces/msg/Time"](int(t), 0), "map"), "base",
            T["geometry_msgs/msg/PoseWithCovariance"](
                T["geometry_msgs/msg/Pose"](T["geometry_msgs/msg/Point"](x, y, 0.0),
                                            T["geometry_msgs/msg/Quaternion"](0.0, 0.0, 0.0, 1.0)),
                np.zeros(36)),
            T["geometry_msgs/msg/TwistWithCovariance"](T["geometry_msgs/msg/Twist"](zero, zero),
                                                       np.zeros(36)))
        self.put("/%s/ground_truth" % robot, "nav_msgs/msg/Odometry", t, msg)

    def path(self, t, robot, points):
        T = self.t
        steps = [T[PKG + "PathStep"](move=0, step=i, x=0, y=0, heading=0,
                                     pose=T["geometry_msgs/msg/Pose2D"](x, y, 0.0), time=float(i))
                 for i, (x, y) in enumerate(points)]
        self.put("/robot_paths", PKG + "RobotPath", t,
                 T[PKG + "RobotPath"](T["builtin_interfaces/msg/Time"](int(t), 0), robot, 0, steps))

    def contact(self, t, a, b):
        T = self.t
        self.put("/contacts", PKG + "ContactEvent", t, T[PKG + "ContactEvent"](
            T["builtin_interfaces/msg/Time"](int(t), 0), a, b, T["geometry_msgs/msg/Point"](0.0, 0.0, 0.0), 0.01))

    def mission(self, t, replans, final, achieved):
        self.put("/rosplan_mission/status", PKG + "MissionStatus", t, self.t[PKG + "MissionStatus"](
            replans + 1, "dispatch", achieved, achieved, final, replans, "x", []))

    def close(self):
        self.writer.close()


def courier_bag(path, record_key=True):
    """Two plans of the courier domain (robot parameter ?agent, not always first): plan 1's
    move_through is cancelled when its plan fails, plan 2's action ids restart at 0."""
    b = Bag(path)
    if record_key:
        b.robot_key(99.0, "agent")
    pick = {"p": "p3", "agent": "c3", "w": "hall"}
    b.dispatch(100.0, 1, 0, "pick", pick)
    b.dispatch(100.0, 1, 1, "open_door", {"d": "d", "agent": "o1", "w": "hall"})
    b.feedback(100.1, 1, 0, 1)
    b.feedback(100.1, 1, 1, 1)
    b.feedback(103.0, 1, 0, 2)
    b.dispatch(103.1, 1, 2, "move_through", {"d": "d", "agent": "c3", "from": "hall", "to": "lab"})
    b.feedback(103.2, 1, 2, 1)
    b.feedback(104.0, 1, 1, 10)                    # open_door fails: the plan fails
    b.dispatch(104.0, 1, 2, "cancel_action", {"d": "d", "agent": "c3", "from": "hall", "to": "lab"})
    b.feedback(104.5, 1, 2, 10)                    # ... and move_through is cancelled
    b.mission(104.6, 0, False, False)
    b.dispatch(106.0, 2, 0, "open_door", {"d": "d", "agent": "o1", "w": "hall"})
    b.feedback(106.1, 2, 0, 1)
    b.feedback(110.0, 2, 0, 2)
    b.dispatch(110.1, 2, 1, "move_through", {"d": "d", "agent": "c3", "from": "hall", "to": "lab"})
    b.feedback(110.2, 2, 1, 1)
    b.feedback(116.0, 2, 1, 2)
    b.mission(116.1, 1, True, True)
    b.close()


def test_robot_comes_from_the_recorded_key_not_the_first_parameter(tmp_path):
    bag = str(tmp_path / "courier.bag")
    courier_bag(bag)
    run = read_bag(bag)
    assert run.robot_key == "agent"
    m = compute_metrics(run)
    assert m["robot_key_source"] == "recorded"
    assert [(a["plan_id"], a["action_id"], a["robot"], a["name"]) for a in m["actions"]] == [
        (1, 0, "c3", "pick"), (1, 1, "o1", "open_door"), (1, 2, "c3", "move_through"),
        (2, 0, "o1", "open_door"), (2, 1, "c3", "move_through")]
    assert m["robots"] == ["c3", "o1"]          # never the packages or the door
    # makespan 16 s; c3 busy 2.9 + 1.3 (cancelled) + 5.8 s, o1 3.9 + 3.9 s
    assert m["idle_time"] == {"c3": pytest.approx(6.0, abs=1e-3), "o1": pytest.approx(8.2, abs=1e-3)}


def test_robot_key_given_on_the_command_line_overrides_a_bag_without_it(tmp_path, capsys):
    bag = str(tmp_path / "courier.bag")
    courier_bag(bag, record_key=False)
    m = compute_metrics(read_bag(bag))
    assert m["robot_key_source"] == "default" and m["robots"] == []
    assert "not recorded in the bag" in summary(m)
    assert main([bag, "--out", str(tmp_path / "out"), "--robot-key", "agent", "--no-plots"]) == 0
    assert "robot parameter key: agent (given)" in capsys.readouterr().out


def test_cancelled_is_not_failed_and_plans_are_separated(tmp_path, capsys):
    bag = str(tmp_path / "courier.bag")
    courier_bag(bag)
    m = compute_metrics(read_bag(bag))
    outcome = {(a["plan_id"], a["action_id"]): a["outcome"] for a in m["actions"]}
    assert outcome == {(1, 0): "succeeded", (1, 1): "failed", (1, 2): "cancelled",
                       (2, 0): "succeeded", (2, 1): "succeeded"}
    assert (m["actions_failed"], m["actions_cancelled"], m["plans"], m["replans"]) == (1, 1, 2, 1)
    assert [p["first_dispatch"] for p in m["plan_starts"]] == [0.0, 6.0]
    out = tmp_path / "out"
    assert main([bag, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "actions: 3 succeeded, 1 failed, 1 cancelled, 2 plan(s), 1 replan(s)" in text
    assert (out / "gantt.png").exists()


def test_no_robot_poses_draws_no_empty_plots_and_says_why(tmp_path, capsys):
    bag = str(tmp_path / "courier.bag")
    courier_bag(bag)
    out = tmp_path / "out"
    assert main([bag, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "minimum robot distance: n/a (no robot poses recorded)" in text
    assert "None" not in text.split("actions per robot")[0]
    assert sorted(p.name for p in out.glob("*.png")) == ["gantt.png"]
    assert "not drawn (no data): distances, trajectories" in text


def sim1_bag(path):
    """robot1 reaches wp6 and then opens door b from there (the door's `to` side is no goal of
    it: open_door is no drive), robot2 stops 1.2 m short of wp10; one robot-wall,
    one robot-door and one robot-robot contact."""
    b = Bag(path)
    b.robot_key(99.0, "v")
    world = load_world(str(ROOT / "worlds" / "doors.yaml"))
    goals = {"robot1": ("wp1", "wp6"), "robot2": ("wp0", "wp10")}
    for i, (robot, (a, z)) in enumerate(goals.items()):
        b.dispatch(100.0, 0, i, "goto_waypoint", {"v": robot, "from": a, "to": z}, 10.0)
        b.feedback(100.1, 0, i, 1)
        b.path(100.2, robot, [world.waypoint_position(a), world.waypoint_position(z)])
    for k in range(101):
        t = 100.0 + 0.1 * k
        for robot, (a, z) in goals.items():
            (xa, ya), (xz, yz) = world.waypoint_position(a), world.waypoint_position(z)
            u = k / 100 * (1.0 if robot == "robot1" else 0.8)
            b.pose(robot, t, xa + u * (xz - xa), ya + u * (yz - ya))
    b.contact(102.0, "robot1", "wall")
    b.contact(103.0, "robot2", "door_b")
    b.contact(104.0, "robot1", "robot2")
    b.feedback(110.0, 0, 0, 2)
    b.feedback(110.0, 0, 1, 2)
    b.dispatch(110.1, 0, 2, "open_door", {"v": "robot1", "d": "b", "w": "wp6", "from": "wp5", "to": "wp8"})
    b.feedback(110.2, 0, 2, 1)
    b.feedback(110.8, 0, 2, 2)
    b.close()
    return world


def test_contacts_by_kind_and_arrival_by_ground_truth(tmp_path, capsys):
    bag = str(tmp_path / "sim1.bag")
    world = sim1_bag(bag)
    m = compute_metrics(read_bag(bag), world=world)
    assert (m["robot_robot_contacts"], m["robot_wall_contacts"], m["robot_door_contacts"]) == (1, 1, 1)
    assert (m["arrivals"]["robot1"]["goal"], m["arrivals"]["robot1"]["arrived"]) == ("wp6", True)
    assert m["arrivals"]["robot2"]["arrived"] is False           # a succeeded goto, not there
    # 1.20 m short of wp10's cell: 0.71 m from the nearest of its slots, the neighbour cell
    # on its way
    assert m["arrivals"]["robot2"]["distance"] == pytest.approx(0.707, abs=0.01)
    assert m["robots_arrived"] == 1
    assert main([bag, "--out", str(tmp_path / "out"), "--world", str(ROOT / "worlds" / "doors.yaml")]) == 0
    text = capsys.readouterr().out
    assert "contacts: 3 (robot-robot 1, robot-wall 1, robot-door 1)" in text
    assert "robots arrived: 1/2 within 0.25 m of their last goal" in text
    assert "robot2     NOT at wp10" in text


def test_26_robots_get_distinct_colours_in_natural_order(tmp_path, capsys):
    names = ["robot%d" % i for i in range(1, 27)]
    colours = robot_colours(reversed(names))
    assert len(set(colours.values())) == 26
    assert natural_sorted(names[::-1])[:3] == ["robot1", "robot2", "robot3"]
    assert list(colours)[9:11] == ["robot10", "robot11"]

    def lab(hexcolour):
        rgb = np.array([int(hexcolour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
        c = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
        xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                        [0.0193, 0.1192, 0.9505]]) @ c / np.array([0.95047, 1.0, 1.08883])
        f = np.where(xyz > 0.008856, np.cbrt(xyz), 7.787 * xyz + 16 / 116)
        return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])
    closest = min(np.linalg.norm(lab(a) - lab(b)) for a, b in itertools.combinations(ROBOT_COLOURS, 2))
    assert len(ROBOT_COLOURS) >= 24 and closest > 25.0

    bag = str(tmp_path / "many.bag")
    b = Bag(bag)
    b.robot_key(99.0, "v")
    for i, robot in enumerate(reversed(names)):
        b.dispatch(100.0, 0, i, "goto_waypoint", {"v": robot, "from": "a", "to": "b"})
        b.feedback(101.0, 0, i, 2)
    b.close()
    assert main([bag, "--out", str(tmp_path / "out"), "--no-plots"]) == 0
    per_robot = [line for line in capsys.readouterr().out.splitlines()
                 if line.startswith("actions per robot")][0]
    assert per_robot.startswith("actions per robot: robot1 1, robot2 1, robot3 1")
    assert per_robot.index("robot9 1") < per_robot.index("robot10 1")
