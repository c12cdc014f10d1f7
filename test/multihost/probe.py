#!/usr/bin/env python3
"""The multi-host test's observer, run as a ROS node on the server host: waits for the stack,
runs the mission (optionally pulling one robot host's cable for a while once that robot drives),
waits for the link to be back, then writes a JSON report of what it saw:

- the mission's answer and how long it took (wall s), or that it did not answer in time;
- every action feedback: its publisher (callerid), the address the TCP connection it came over
  has at the other end, and the host in that node's URI at the master;
- contacts, the simulator's contact summary, the mission status messages;
- the knowledge base after the mission (robot_at, open/close, connected, goals) next to the
  simulator's ground truth (robot poses, door states);
- which nodes still answer an XML-RPC call within a deadline.

Every wait has a deadline; the report is written whatever happens."""
import argparse
import json
import subprocess
import sys
import threading
import time
import traceback
import xmlrpc.client
from typing import Any, Dict, List, Optional
from urllib.parse import urlparse

import rosgraph
import rospy
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from rosplan_knowledge_msgs.srv import GetAttributeService
from rospy.impl.registration import get_topic_manager
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger

from rosplan_multirobot.msg import ContactEvent, MissionStatus, SubGoalAchieved
from rosplan_multirobot.srv import RunMission

FEEDBACK = "/kcl_rosplan/action_feedback"
KB = "/rosplan_knowledge_base"


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout: float):
        super().__init__()
        self.timeout = timeout

    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = self.timeout
        return conn


def call_node(uri: str, timeout: float = 3.0) -> Optional[str]:
    """None when the node at uri answers getPid within timeout, else why not."""
    try:
        code, msg, _ = xmlrpc.client.ServerProxy(
            uri, transport=_TimeoutTransport(timeout)).getPid("/multihost_probe")
        return None if code == 1 else "getPid: %s" % msg
    except Exception as e:  # noqa: BLE001 - any failure is the answer
        return "%s: %s" % (type(e).__name__, e)


def kv(values) -> Dict[str, str]:
    return {p.key: p.value for p in values}


class Probe:
    def __init__(self, args: argparse.Namespace):
        self.args = args
        self.robots: Dict[str, str] = dict(item.split("=", 1) for item in args.robots.split(","))
        self.lock = threading.Lock()
        self.t0 = time.time()
        self.dispatches: List[Dict[str, Any]] = []
        self.feedback: List[Dict[str, Any]] = []
        self.contacts: List[Dict[str, Any]] = []
        self.status: List[Dict[str, Any]] = []
        self.min_distance: Optional[float] = None
        self.doors = ""
        self.poses: Dict[str, List[float]] = {}
        self.sim_time: Optional[float] = None
        self.progress: Dict[str, List[float]] = {}     # /sub_goal_achieved publisher -> walls
        self.cut: Dict[str, Any] = {}
        self.cut_armed = threading.Event()
        self.cutter: Optional[threading.Thread] = None
        self.report: Dict[str, Any] = {"robots": self.robots, "errors": []}

    def wall(self) -> float:
        return round(time.time() - self.t0, 3)

    def sim(self) -> Optional[float]:
        """The simulator's clock as last received (this node may have started on wall time,
        before the server's launch set /use_sim_time)."""
        return self.sim_time

    # ------------------------------------------------------------------ listening
    def subscribe(self) -> None:
        rospy.Subscriber("/clock", Clock, self._on_clock, queue_size=1)
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, self._on_dispatch,
                         queue_size=100)
        rospy.Subscriber(FEEDBACK, ActionFeedback, self._on_feedback, queue_size=200)
        rospy.Subscriber("/contacts", ContactEvent, self._on_contact, queue_size=100)
        rospy.Subscriber("/min_robot_distance", Float64, self._on_distance, queue_size=10)
        rospy.Subscriber("/rosplan_mission/status", MissionStatus, self._on_status, queue_size=20)
        rospy.Subscriber("/door_states", String, self._on_doors, queue_size=5)
        rospy.Subscriber("/sub_goal_achieved", SubGoalAchieved, self._on_progress, queue_size=200)
        for robot in self.robots:
            rospy.Subscriber("/%s/ground_truth" % robot, Odometry, self._on_pose, robot,
                             queue_size=1)

    def _on_clock(self, m: Clock) -> None:
        self.sim_time = m.clock.to_sec()

    def _on_dispatch(self, m: ActionDispatch) -> None:
        params = kv(m.parameters)
        with self.lock:
            self.dispatches.append({"wall": self.wall(), "sim": self.sim(),
                                    "plan": m.plan_id, "id": m.action_id, "name": m.name,
                                    "params": params})
        if self.args.cut and m.name == "goto_waypoint" and self.args.cut in params.values():
            self.cut_armed.set()

    def _on_feedback(self, m: ActionFeedback) -> None:
        caller = m._connection_header.get("callerid", "?")
        with self.lock:
            self.feedback.append({"wall": self.wall(), "sim": self.sim(), "plan": m.plan_id,
                                  "id": m.action_id, "status": m.status, "callerid": caller,
                                  "info": kv(m.information)})

    def _on_contact(self, m: ContactEvent) -> None:
        with self.lock:
            self.contacts.append({"wall": self.wall(), "a": m.body_a, "b": m.body_b,
                                  "penetration": m.penetration})

    def _on_distance(self, m: Float64) -> None:
        with self.lock:
            if self.min_distance is None or m.data < self.min_distance:
                self.min_distance = m.data

    def _on_status(self, m: MissionStatus) -> None:
        with self.lock:
            self.status.append({"wall": self.wall(), "attempt": m.attempt, "stage": m.stage,
                                "ok": m.ok, "goal_achieved": m.goal_achieved, "final": m.final,
                                "replans": m.replans, "detail": m.detail})

    def _on_progress(self, m: SubGoalAchieved) -> None:
        caller = m._connection_header.get("callerid", "?")
        with self.lock:
            self.progress.setdefault(caller, []).append(self.wall())

    def _on_doors(self, m: String) -> None:
        self.doors = m.data

    def _on_pose(self, m: Odometry, robot: str) -> None:
        p = m.pose.pose.position
        self.poses[robot] = [p.x, p.y]

    # ------------------------------------------------------------------ steps
    def wait_ready(self) -> None:
        """Services up and this node's feedback subscription connected to every robot."""
        deadline = time.monotonic() + self.args.wait_deadline
        names = ["/rosplan_mission/run_mission", "/nav_multirobot/plan_path",
                 KB + "/state/propositions"] + self.args.wait_for.split()
        for name in names:
            left = deadline - time.monotonic()
            if left <= 0:
                raise RuntimeError("service %s not up within %.0f s" % (name,
                                                                       self.args.wait_deadline))
            rospy.wait_for_service(name, timeout=left)
        while time.monotonic() < deadline:
            callers = set(self.feedback_connections())
            if all(any(c.startswith("/%s/" % r) for c in callers) for r in self.robots):
                return
            time.sleep(0.1)
        raise RuntimeError("feedback publishers of %s not connected within %.0f s"
                           % (sorted(self.robots), self.args.wait_deadline))

    def feedback_connections(self) -> Dict[str, str]:
        """callerid of each feedback publisher -> the address its connection comes from."""
        impl = get_topic_manager().get_subscriber_impl(FEEDBACK)
        out = {}
        for conn in list(impl.connections if impl else []):
            try:
                out[conn.callerid_pub] = conn.socket.getpeername()[0]
            except (OSError, AttributeError):
                out[conn.callerid_pub] = "closed"
        return out

    def cut_link(self) -> None:
        """Once the cut robot's first goto_waypoint is dispatched: after cut_delay s its host's
        link goes down for cut_seconds s."""
        if not self.cut_armed.wait(timeout=self.args.mission_deadline):
            self.cut["error"] = "no goto_waypoint of %s dispatched" % self.args.cut
            return
        time.sleep(self.args.cut_delay)
        dev = ["ip", "-n", self.args.cut_netns, "link", "set", self.args.cut_dev]
        self.cut["down_sim"] = self.sim()
        self.cut["down"] = self.wall()
        subprocess.run(dev + ["down"], check=True, timeout=10)
        time.sleep(self.args.cut_seconds)
        self.cut["up_sim"] = self.sim()
        self.cut["up"] = self.wall()
        subprocess.run(dev + ["up"], check=True, timeout=10)

    def run_mission(self) -> None:
        result: Dict[str, Any] = {}

        def call():
            try:
                res = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
                result.update(success=res.success, goal_achieved=res.goal_achieved,
                              replans=res.replans, detail=res.detail)
            except Exception as e:  # noqa: BLE001 - reported, the test decides
                result.update(success=False, goal_achieved=False, replans=-1,
                              detail="run_mission failed: %s" % e)

        if self.args.cut:
            self.cutter = threading.Thread(target=self._guard(self.cut_link), daemon=True)
            self.cutter.start()
        start = self.wall()
        self.report["mission_start"] = start
        caller = threading.Thread(target=call, daemon=True)
        caller.start()
        caller.join(self.args.mission_deadline)
        self.report["mission_end"] = self.wall()
        result["answered"] = not caller.is_alive()
        result["wall_s"] = round(self.wall() - start, 3)
        self.report["mission"] = result

    def settle(self) -> None:
        """After the mission: when a link was cut, until it is back and the cut robot has sent
        action feedback again (what it was sent while cut off reaches it when the server's TCP
        connections resend, after their back-off: up to ~20 s after a 30 s cut), at most 45 s;
        then 2 s for the last messages (feedback, contacts, a cut-off robot's recovery) before
        the state is read. Also notes when the robot's host was first heard from at all (its
        executor's 2 Hz progress heartbeat)."""
        if self.cutter is not None:
            self.cutter.join(self.args.cut_delay + self.args.cut_seconds + 15.0)
            up = self.cut.get("up")
            deadline = time.monotonic() + 45.0
            prefix = "/%s/" % self.args.cut
            while up is not None and time.monotonic() < deadline:
                with self.lock:
                    heard = [t for c, ts in self.progress.items() if c.startswith(prefix)
                             for t in ts if t >= up]
                    fed = [f["wall"] for f in self.feedback
                           if f["callerid"].startswith(prefix) and f["wall"] >= up]
                if heard or fed:
                    self.cut.setdefault("heard_again", min(heard + fed))
                if fed:
                    break
                time.sleep(0.1)
        time.sleep(2.0)
        self.report["state_read"] = self.wall()

    def _guard(self, fn):
        def run():
            try:
                fn()
            except Exception:  # noqa: BLE001 - into the report
                self.report["errors"].append(traceback.format_exc())
        return run

    def read_state(self) -> None:
        """The knowledge base's facts next to the simulator's ground truth."""
        query = rospy.ServiceProxy(KB + "/state/propositions", GetAttributeService)
        kb: Dict[str, List[List[str]]] = {}
        for pred in ("robot_at", "open", "close", "connected"):
            items = query(pred).attributes
            kb[pred] = [[it.attribute_name] + [p.value for p in it.values]
                        for it in items if not it.is_negative]
        goals = rospy.ServiceProxy(KB + "/state/goals", GetAttributeService)("").attributes
        self.report["kb"] = kb
        self.report["goals"] = [[g.attribute_name] + [p.value for p in g.values] for g in goals]
        self.report["poses"] = dict(self.poses)
        # how long the simulator drives a robot on its last cmd_vel (0: until the next one)
        self.report["cmd_vel_timeout"] = float(rospy.get_param("/bullet_sim/cmd_vel_timeout",
                                                               0.0))
        self.report["doors"] = self.doors
        try:
            summary = rospy.ServiceProxy("/bullet_sim/get_contact_summary", Trigger)()
            self.report["contact_summary"] = json.loads(summary.message or "{}")
        except (rospy.ServiceException, ValueError) as e:
            self.report["errors"].append("contact summary: %s" % e)

    def read_graph(self) -> None:
        """Each node's URI host at the master, and whether it still answers."""
        master = rosgraph.Master("/multihost_probe")
        pubs, subs, srvs = master.getSystemState()
        nodes = sorted({n for _, ns in pubs + subs + srvs for n in ns})
        info = {}
        for node in nodes:
            try:
                uri = master.lookupNode(node)
            except rosgraph.MasterError as e:
                info[node] = {"uri": None, "error": str(e)}
                continue
            info[node] = {"uri": uri, "host": urlparse(uri).hostname, "error": call_node(uri)}
        self.report["nodes"] = info
        self.report["feedback_connections"] = self.feedback_connections()

    def finish(self) -> None:
        with self.lock:
            self.report.update(dispatches=self.dispatches, feedback=self.feedback,
                               contacts=self.contacts, status=self.status,
                               min_robot_distance=self.min_distance, cut=self.cut)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", required=True, help="robot=host address,...")
    ap.add_argument("--out", required=True)
    ap.add_argument("--wait-for", default="")
    ap.add_argument("--wait-deadline", type=float, default=90.0)
    ap.add_argument("--mission-deadline", type=float, default=120.0)
    ap.add_argument("--cut", default="", help="robot whose host's link is cut")
    ap.add_argument("--cut-netns", default="")
    ap.add_argument("--cut-dev", default="")
    ap.add_argument("--cut-delay", type=float, default=1.0)
    ap.add_argument("--cut-seconds", type=float, default=5.0)
    args = ap.parse_args(rospy.myargv()[1:])
    rospy.init_node("multihost_probe")
    probe = Probe(args)
    probe.subscribe()
    ok = True
    for step in (probe.wait_ready, probe.run_mission, probe.settle, probe.read_state,
                 probe.read_graph):
        try:
            step()
        except Exception:  # noqa: BLE001 - into the report, the test decides
            probe.report["errors"].append("%s: %s" % (step.__name__, traceback.format_exc()))
            ok = False
            if step == probe.wait_ready:
                break
    probe.finish()
    with open(args.out, "w") as f:
        json.dump(probe.report, f, indent=1, sort_keys=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
