#!/usr/bin/env python3
"""A scenario split across hosts, the ROS 1 way: one network namespace per host (hosts.py), the
server side (master, knowledge base, planning, dispatch, mission, nav_multirobot, simulator) on
one, each robot group on its own, every process with its own host's ROS_IP and the server's
ROS_MASTER_URI, as docs/deployment.md tells a user. probe.py runs the mission on the server
host and reports; the checks:

- the mission answers within its deadline and achieves the goal, with zero contacts;
- every robot's action feedback arrives from its own host's address (the TCP peer of the
  connection it came over, and the host in its node's URI at the master);
- the knowledge base agrees with the simulator after the mission (one robot_at per robot, at
  the robot's pose; doors open or closed as in the simulator, connected through a door iff open);
- every node still answers; the run's namespaces are gone afterwards, and those of an earlier
  killed run are removed before it starts.

With --cut ROBOT one robot host's link goes down for --cut-seconds once that robot drives, then
comes back: the mission must still answer in time, replanning or finishing, with the knowledge
base consistent. The figures (when the server side noticed, how the mission ended) are written
to <ROS_HOME>/multihost/<case>-figures.json and printed.

Args: --case NAME (a key of CASES); --outcome FILE checks the outcome.json a run saved in its
log directory again, without running anything. Needs root (ip netns), as make test runs in CI."""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
import unittest
from typing import Any, Dict, List, Optional

import rospy

import rostest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import hosts  # noqa: E402 - next to this file

MASTER_PORT = 11662     # inside the server's namespace: no other run can hold it

CASES: Dict[str, Dict[str, Any]] = {
    # sim1: robot1 and robot2 on hosts of their own; robot1's host runs robot.launch alone,
    # with the arguments sim1.launch gives it (docs/deployment.md)
    "sim1": {"launch": "sim1.launch", "groups": {"robot1": ["robot1"], "robot2": ["robot2"]},
             "args": ["real_time_factor:=5"], "interfaces": ["goto_waypoint", "open_door",
                                                             "close_door"],
             "alone": {"robot1": ["robot.launch", "robot_name:=robot1", "initial_waypoint:=wp1",
                                  "doors:=true", "nav_door_service:=/nav_multirobot/set_door",
                                  "path_timeout:=30.0", "seed:=1", "use_sim_time:=true"]},
             "world": "doors.yaml", "mission_deadline": 90.0},
    # sim2: eight robots on four robot hosts, two each
    "sim2": {"launch": "sim2.launch",
             "groups": {"host%d" % h: ["robot%d" % (2 * h - 1), "robot%d" % (2 * h)]
                        for h in range(1, 5)},
             "args": ["real_time_factor:=3", "speed_perturbation:=0.3"],
             "interfaces": ["goto_waypoint"], "world": "corridors.yaml",
             "mission_deadline": 100.0},
    # sim1 with robot2's host cut off for a few seconds while robot2 drives
    "sim1_linkcut": {"launch": "sim1.launch",
                     "groups": {"robot1": ["robot1"], "robot2": ["robot2"]},
                     "args": ["real_time_factor:=2"], "interfaces": ["goto_waypoint", "open_door",
                                                                     "close_door"],
                     "world": "doors.yaml", "mission_deadline": 150.0,
                     "cut": "robot2", "cut_delay": 1.0, "cut_seconds": 5.0},
    # the same cut for 30 s, past the dispatcher's action timeout (not in make test: it takes
    # over a minute; run by hand, docs/deployment.md)
    "sim1_longcut": {"launch": "sim1.launch",
                     "groups": {"robot1": ["robot1"], "robot2": ["robot2"]},
                     "args": ["real_time_factor:=2"], "interfaces": ["goto_waypoint", "open_door",
                                                                     "close_door"],
                     "world": "doors.yaml", "mission_deadline": 200.0,
                     "cut": "robot2", "cut_delay": 1.0, "cut_seconds": 30.0},
}


def repo_root() -> str:
    return os.path.realpath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", ".."))


def host_env(master: str, address: Optional[str] = None) -> Dict[str, str]:
    """What a user sets on a host: the server's ROS_MASTER_URI and, when given, its own ROS_IP
    (nothing inherited from this test's loopback master)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    env["ROS_MASTER_URI"] = master
    if address:
        env["ROS_IP"] = address
    return env


def in_env(argv: List[str]) -> List[str]:
    """argv run after sourcing tools/env.sh, as a user does on the server."""
    return ["bash", "-c", 'source "$0" && exec "$@"', os.path.join(repo_root(), "tools", "env.sh")
            ] + argv


def via_loader(argv: List[str]) -> List[str]:
    """argv run by tools/env-loader.sh, as roslaunch's <machine env-loader> runs it on a robot
    host: only ROS_MASTER_URI given, the host's address found from its route to the master."""
    return [os.path.join(repo_root(), "tools", "env-loader.sh")] + argv


def tail(path: str, lines: int = 25) -> str:
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError:
        return "(no log %s)" % path


def run_case(name: str) -> Dict[str, Any]:
    """Build the network, run the case, tear it down (whatever happens); what was seen."""
    case = CASES[name]
    out: Dict[str, Any] = {"case": name}
    dead = subprocess.Popen(["true"])
    dead.wait()
    fake = "%s%d-0000-server" % (hosts.PREFIX, dead.pid)     # as a killed run leaves it
    hosts.ip("netns", "add", fake)
    out["leftovers_removed"] = hosts.remove_leftovers()
    out["fake_leftover"] = fake
    net = hosts.VirtualNetwork(["server"] + list(case["groups"]))
    log_dir = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "multihost",
                           "%s-%s" % (name, net.tag))
    os.makedirs(log_dir, exist_ok=True)
    out["log_dir"] = log_dir
    master = "http://%s:%d/" % (net.address("server"), MASTER_PORT)
    robot_hosts = {r: h for h, rs in case["groups"].items() for r in rs}
    out["robot_address"] = {r: net.address(h) for r, h in robot_hosts.items()}
    try:
        net.create()
        server_log = os.path.join(log_dir, "server.log")
        server = net.spawn("server", in_env(
            ["roslaunch", "-p", str(MASTER_PORT), "rosplan_multirobot", case["launch"],
             "robots:=none", "autostart:=false"] + case["args"]),
            host_env(master, net.address("server")), server_log)
        robots = {}
        for host, group in case["groups"].items():
            launch = case.get("alone", {}).get(host) or (
                [case["launch"], "server:=false", "robots:=" + " ".join(group)] + case["args"])
            robots[host] = net.spawn(host, via_loader(
                ["roslaunch", "--wait", "rosplan_multirobot"] + launch),
                host_env(master), os.path.join(log_dir, host + ".log"))
        report_path = os.path.join(log_dir, "report.json")
        waits = ["/%s/%s_interface/get_loggers" % (r, i) for r in robot_hosts
                 for i in case["interfaces"]]
        argv = [sys.executable, os.path.join(os.path.dirname(os.path.realpath(__file__)),
                                             "probe.py"),
                "--robots", ",".join("%s=%s" % kv for kv in out["robot_address"].items()),
                "--out", report_path, "--wait-for", " ".join(waits),
                "--wait-deadline", "60", "--mission-deadline", str(case["mission_deadline"])]
        if case.get("cut"):
            cut_host = net.hosts[robot_hosts[case["cut"]]]
            argv += ["--cut", case["cut"], "--cut-netns", cut_host.netns, "--cut-dev",
                     cut_host.dev, "--cut-delay", str(case["cut_delay"]),
                     "--cut-seconds", str(case["cut_seconds"])]
        probe_log = os.path.join(log_dir, "probe.log")
        probe = net.spawn("server", in_env(argv), host_env(master, net.address("server")),
                          probe_log)
        deadline = time.monotonic() + 60 + case["mission_deadline"] + 30
        while probe.poll() is None and time.monotonic() < deadline:
            if server.poll() is not None:
                out["error"] = "server launch exited (%s):\n%s" % (server.returncode,
                                                                   tail(server_log))
                break
            time.sleep(0.2)
        if probe.poll() is None and "error" not in out:
            out["error"] = "probe still running after its deadline:\n" + tail(probe_log)
        out["exited"] = {h: p.poll() for h, p in robots.items()}
        if os.path.exists(report_path):
            with open(report_path) as f:
                out["report"] = json.load(f)
        elif "error" not in out:
            out["error"] = "probe wrote no report (exit %s):\n%s" % (probe.poll(), tail(probe_log))
    finally:
        net.close()
        out["left_after_close"] = [n for n in hosts.namespaces() if n.startswith(net.base)]
        with open(os.path.join(log_dir, "outcome.json"), "w") as f:
            json.dump(out, f, indent=1, sort_keys=True)
    return out


def figures(out: Dict[str, Any]) -> Dict[str, Any]:
    """The link-cut figures: when the link went down and up, what the server side saw of the
    cut robot and when, and how the mission ended (wall seconds from the probe's start)."""
    rep = out.get("report", {})
    cut = rep.get("cut", {})
    robot = CASES[out["case"]]["cut"]
    down, up = cut.get("down"), cut.get("up")
    fb = [f for f in rep.get("feedback", []) if f["callerid"].startswith("/%s/" % robot)]
    first_fail = next((f for f in fb if f["status"] == 10 and down is not None
                       and f["wall"] >= down), None)
    statuses_after = [s for s in rep.get("status", []) if down is not None and s["wall"] >= down]
    first_not_ok = next((s for s in statuses_after if not s["ok"]), None)
    detected = [t for t in (first_fail and first_fail["wall"],
                            first_not_ok and first_not_ok["wall"]) if t is not None]
    silent = [f["wall"] for f in fb if down is not None and f["wall"] < down]
    robot_ids = {(d["plan"], d["id"]) for d in rep.get("dispatches", [])
                 if d["name"] != "cancel_action" and robot in d["params"].values()}
    cancel = next((d["wall"] for d in rep.get("dispatches", []) if d["name"] == "cancel_action"
                   and (d["plan"], d["id"]) in robot_ids and down is not None
                   and d["wall"] >= down), None)
    resumed = next((f["wall"] for f in fb if up is not None and f["wall"] >= up), None)
    mission = rep.get("mission", {})
    return {
        "cut_robot": robot, "link_down_s": down, "link_up_s": up,
        "cut_wall_s": None if down is None or up is None else round(up - down, 3),
        "cut_sim_s": (None if cut.get("down_sim") is None or cut.get("up_sim") is None
                      else round(cut["up_sim"] - cut["down_sim"], 3)),
        "last_feedback_before_cut_s": silent[-1] if silent else None,
        "first_feedback_after_link_up_s": None if resumed is None else round(resumed - up, 3),
        "heard_again_after_link_up_s": (None if cut.get("heard_again") is None
                                        else round(cut["heard_again"] - up, 3)),
        "time_to_detect_s": None if not detected else round(min(detected) - down, 3),
        "detected_by": (None if not detected else
                        ("action feedback failed: %s" % first_fail["info"]
                         if first_fail and first_fail["wall"] == min(detected)
                         else "mission status: %s" % first_not_ok["detail"])),
        "cancel_of_its_action_s": None if cancel is None else round(cancel - down, 3),
        "mission_answered": mission.get("answered"),
        "mission_wall_s": mission.get("wall_s"),
        "goal_achieved": mission.get("goal_achieved"),
        "replans": mission.get("replans"),
        "detail": mission.get("detail"),
        "contacts": len(rep.get("contacts", [])),
        "robot_robot_contacts": rep.get("contact_summary", {}).get("robot_robot"),
    }


class MultiHost(unittest.TestCase):
    case = "sim1"
    outcome = ""        # a saved outcome.json to check again instead of a new run

    @classmethod
    def setUpClass(cls):
        if cls.outcome:
            with open(cls.outcome) as f:
                cls.out = json.load(f)
        else:
            cls.out = run_case(cls.case)
        cls.rep = cls.out.get("report", {})
        if CASES[cls.case].get("cut"):
            cls.fig = figures(cls.out)
            path = os.path.join(os.path.dirname(cls.out["log_dir"]), cls.case + "-figures.json")
            with open(path, "w") as f:
                json.dump(cls.fig, f, indent=1)
            print("link-cut figures (%s): %s" % (path, json.dumps(cls.fig)))

    def setUp(self):
        self.assertNotIn("error", self.out, self.out.get("error"))
        self.assertIn("report", self.out, "no report; logs in %s" % self.out.get("log_dir"))

    # ------------------------------------------------------------------ the mission
    def test_mission_answers_in_time_and_achieves_the_goal(self):
        m = self.rep["mission"]
        self.assertTrue(m["answered"], "run_mission still running after %s s" % m["wall_s"])
        self.assertTrue(m["success"], m)
        self.assertTrue(m["goal_achieved"], m)
        if not CASES[self.case].get("cut"):
            self.assertEqual(m["replans"], 0, m)

    def test_no_robot_touches_another(self):
        summary = self.rep["contact_summary"]
        self.assertEqual(summary.get("robot_robot"), 0, summary)
        self.assertEqual([c for c in self.rep["contacts"]
                          if c["b"] != "wall" and not c["b"].startswith("door_")], [])

    def test_zero_contacts(self):
        if CASES[self.case].get("cut") and not self.rep.get("cmd_vel_timeout"):
            self.skipTest("link cut: the cut robot's body drives on with its last command (the "
                          "simulator's ~cmd_vel_timeout is 0), its wall contacts are a figure")
        self.assertEqual(self.rep["contacts"], [])
        self.assertEqual(self.rep["contact_summary"].get("contacts"), 0, self.rep["contact_summary"])

    def test_link_was_cut_mid_mission(self):
        if not CASES[self.case].get("cut"):
            self.skipTest("no link cut in this case")
        cut = self.rep["cut"]
        self.assertNotIn("error", cut)
        self.assertLess(self.rep["mission_start"], cut["down"])
        self.assertGreater(self.rep["mission_end"], cut["up"], "the mission ended before the "
                           "link came back: the cut was not mid-mission")

    # ------------------------------------------------------------------ hosts
    def test_feedback_of_each_robot_arrives_from_its_own_host(self):
        addresses = self.out["robot_address"]
        conns = self.rep["feedback_connections"]
        robots_seen = set()
        for f in self.rep["feedback"]:
            caller = f["callerid"]
            robot = caller.strip("/").split("/")[0]
            self.assertIn(robot, addresses, "feedback from %s, not a robot's node" % caller)
            robots_seen.add(robot)
            self.assertEqual(conns.get(caller), addresses[robot],
                             "%s's feedback connection comes from %s" % (caller, conns.get(caller)))
            self.assertEqual(self.rep["nodes"][caller]["host"], addresses[robot], caller)
        self.assertEqual(robots_seen, set(addresses))
        # and each robot executes only its own actions
        by_id = {(d["plan"], d["id"]): d for d in self.rep["dispatches"]}
        for f in self.rep["feedback"]:
            d = by_id.get((f["plan"], f["id"]))
            self.assertIsNotNone(d, f)
            self.assertIn(f["callerid"].strip("/").split("/")[0], d["params"].values(), (f, d))

    def test_every_node_runs_on_its_hosts_address_and_still_answers(self):
        addresses = self.out["robot_address"]
        server = self.rep["nodes"]["/rosplan_knowledge_base"]["host"]
        for node, info in self.rep["nodes"].items():
            self.assertIsNone(info["error"], node)
            robot = node.strip("/").split("/")[0]
            self.assertEqual(info["host"], addresses.get(robot, server), node)

    # ------------------------------------------------------------------ state
    def test_knowledge_base_agrees_with_the_simulator(self):
        sys.path.insert(0, os.path.join(repo_root(), "src"))
        from rosplan_multirobot.nav.slots import slot_distance
        from rosplan_multirobot.world import load_world
        world = load_world(os.path.join(repo_root(), "worlds", CASES[self.case]["world"]))
        kb = self.rep["kb"]
        for robot in self.out["robot_address"]:
            at = [f[2] for f in kb["robot_at"] if f[1] == robot]
            self.assertEqual(len(at), 1, "%s robot_at %s" % (robot, at))
            px, py = self.rep["poses"][robot]
            # A waypoint is its slots (its cell and free neighbours: robots sent to one
            # waypoint stop on different cells of it); a robot stopped between waypoints (a
            # drive that failed) is at the nearest one.
            nearest = min(sorted(world.waypoints),
                          key=lambda w: slot_distance(world, w, px, py))
            self.assertEqual(at[0], nearest, "%s at (%.2f, %.2f), the knowledge base says %s"
                             % (robot, px, py, at[0]))
            if self.rep["mission"].get("goal_achieved"):
                self.assertLess(slot_distance(world, at[0], px, py), 0.35,
                                "%s at (%.2f, %.2f), on no slot of %s" % (robot, px, py, at[0]))
        sim_doors = dict(kv.split("=") for kv in self.rep["doors"].split(",") if kv)
        self.assertEqual(set(sim_doors), set(world.doors))
        connected = {tuple(f[1:3]) for f in kb["connected"]}
        for door, state in sim_doors.items():
            is_open = [door] in [f[1:] for f in kb["open"]]
            is_closed = [door] in [f[1:] for f in kb["close"]]
            self.assertNotEqual(is_open, is_closed, "door %s open and close: %s %s"
                                % (door, is_open, is_closed))
            self.assertEqual(is_open, state == "open", "door %s: simulator %s" % (door, state))
            a, b = world.doors[door].between
            self.assertEqual((a, b) in connected, is_open, door)
            self.assertEqual((b, a) in connected, is_open, door)
        if self.rep["mission"].get("goal_achieved"):
            facts = {tuple(f) for pred in kb.values() for f in pred}
            for goal in self.rep["goals"]:
                self.assertIn(tuple(goal), facts, "goal %s" % goal)

    # ------------------------------------------------------------------ clean-up
    def test_namespaces_removed_after_the_run_and_leftovers_before(self):
        self.assertEqual(self.out["left_after_close"], [])
        self.assertIn(self.out["fake_leftover"], self.out["leftovers_removed"])
        self.assertNotIn(self.out["fake_leftover"], hosts.namespaces())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", choices=sorted(CASES), required=True)
    ap.add_argument("--outcome", default="", help="check a saved outcome.json, run nothing")
    args, _ = ap.parse_known_args(rospy.myargv()[1:])     # the rest is rostest's
    MultiHost.case, MultiHost.outcome = args.case, args.outcome
    # rostest ends an overdue test with SIGINT, a timeout with SIGTERM: both unwind through the
    # clean-up (a SIGKILL does not: the next run removes what it left)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    rostest.rosrun("rosplan_multirobot", "multihost_" + args.case, MultiHost)


if __name__ == "__main__":
    main()
