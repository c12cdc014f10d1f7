"""The whole stack live with 8, 16, 32, 50 and 100 robots: a station mission on a plaza run
through the knowledge base, the planner, the dispatcher, nav_multirobot, the Bullet simulator,
the robots' interfaces in one fleet_host process and the bag recorder.

    python bench/fleet_live.py --out build/bench/fleet_live.json [--sizes 8,16,32,50,100]
                               [--real-time-factor 1] [--planner kairos_first]
                               [--robot-host fleet] [--timeout 540] [--profile] [--hog 4]

Mission: robot k starts on its depot bay, visits its station across the plaza and comes back
(goal: `visited` the station and `robot_at` the bay; the robot in column c drives to the
station of the neighbouring column, so neighbouring lanes cross). The problem connects each
bay with its station only: the plan is forced, task planning stays small for any fleet.

World: each size runs on the smallest plaza with a bay per robot. Up to 50 robots that is
worlds/plaza50.yaml (10 columns x 5 rows of bays, as every earlier run, so their rows stay
comparable); 51 to 100 robots run on worlds/plaza100.yaml (10 x 10, the same lanes, gaps and
pillars with a depot and a station field twice as deep: a bay is 11.5 m south of its
station's row instead of 6.5 m).
bench/plaza_world.py makes both files.

Per size it reports: the achieved real-time factor (sim seconds per wall second from the first
dispatch to the last feedback, the clock sampled live), wall time of the run and of the mission,
the task planning time (wall, from the planner interface's log; the mission pauses sim time
meanwhile), nav_multirobot's planning
time per request (from its log: each batch's time over its requests), the dispatcher's latency
from an action's success feedback to the dispatch of the same robot's next action (its own
figure from its log, and the probe's from the two messages' arrival), the robot host's delay
from a dispatch to the action's ACTION_ENABLED (the probe's), robot-robot
contacts (simulator events, from the bag), and peak memory and CPU per node. The simulator
publishes at --publish-rate (20 Hz of sim time, as simulation 2). --profile adds a
py-spy profile (own time per function) of the main processes at the largest size. Results go
to --out (merged with earlier sizes in it: the sizes may be run in pieces) and a table.

--hog N is the overload mode (issue 32): N busy processes (one Python loop each) run beside the
stack for the whole size, as other work on the robot's computer would; the row records N and the
load average at its end. A starved stack may slow down; it must not collide or lose actions.
A row is kept per robots, host, requested real-time factor and hog count.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from typing import Any, Dict, Iterator, List, Optional, Tuple

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SRC = os.path.join(ROOT, "src")
sys.path.insert(0, SRC)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

DOMAIN = os.path.join(ROOT, "domains", "doors", "domain.pddl")
# (world file, columns, rows of bays) smallest first: a size runs on the first plaza with a bay
# per robot, so the sizes up to 50 stay on plaza50 (their results comparable with earlier runs)
PLAZAS = ((os.path.join(ROOT, "worlds", "plaza50.yaml"), 10, 5),
          (os.path.join(ROOT, "worlds", "plaza100.yaml"), 10, 10))
SIZES = (8, 16, 32, 50, 100)
MAIN_NODES = ("fleet_host", "nav_multirobot", "bullet_sim", "rosplan_plan_dispatcher",
              "rosplan_knowledge_base", "rosplan_mission")


# ------------------------------------------------------------------ the mission
def plaza_for(count: int) -> Tuple[str, int, int]:
    """(world file, columns, rows) of the smallest plaza with a bay for each of `count` robots."""
    for world, columns, rows in PLAZAS:
        if 1 <= count <= columns * rows:
            return world, columns, rows
    largest = PLAZAS[-1][1] * PLAZAS[-1][2]
    raise ValueError("the largest plaza (%s) has %d bays, asked for %d robots"
                     % (os.path.relpath(PLAZAS[-1][0], ROOT), largest, count))


def robot_places(count: int) -> List[Tuple[str, str, str]]:
    """(robot, bay, station) of the first `count` robots: the depot's front row first."""
    _, columns, _ = plaza_for(count)
    out = []
    for k in range(count):
        row, column = divmod(k, columns)
        out.append(("robot%d" % (k + 1), "d%d_%d" % (column, row), "s%d_%d" % (column ^ 1, row)))
    return out


def scenario_data(count: int, args: argparse.Namespace) -> Dict[str, Any]:
    places = robot_places(count)
    return {
        "name": "plaza%d" % count,
        "world": plaza_for(count)[0],
        "domain": DOMAIN,
        "robots": {r: {"start": bay, "yaw": "north", "capabilities": ["goto_waypoint"]}
                   for r, bay, _ in places},
        "goals": {"robots": {r: bay for r, bay, _ in places},
                  "visit": [station for _, _, station in places]},
        "launch": {"robot_host": args.robot_host, "planner": args.planner,
                   "real_time_factor": args.real_time_factor, "record": True,
                   "max_replans": 1.0},
    }


def sparse_problem(scenario: Any, count: int) -> str:
    """The mission's problem with each bay connected to its station only (both ways)."""
    from rosplan_multirobot.pddl import State, load_domain, parse_problem, write_problem
    from rosplan_multirobot.scenario.generate import distance, goal_atoms
    domain = load_domain(DOMAIN)
    places = robot_places(count)
    objects = {r: "robot" for r, _, _ in places}
    facts, fluents = set(), {}
    for robot, bay, station in places:
        objects[bay] = objects[station] = "waypoint"
        facts.add(("robot_at", robot, bay))
        for a, b in ((bay, station), (station, bay)):
            facts.add(("connected", a, b))
            fluents[("distance", a, b)] = distance(scenario.world, a, b)
    text = write_problem(domain, scenario.name, objects, State(facts, fluents),
                         goal_atoms(scenario))
    parse_problem(text, domain, "%s (bench problem)" % scenario.name)
    return text


# ------------------------------------------------------------------ processes
def children_of(root: int) -> List[int]:
    """Every descendant of `root` (by the parent field of /proc/<pid>/stat)."""
    parents: Dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open("/proc/%s/stat" % entry) as f:
                    parents[int(entry)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
    out, frontier = [], [root]
    while frontier:
        pid = frontier.pop()
        kids = [p for p, parent in parents.items() if parent == pid]
        out += kids
        frontier += kids
    return out


def node_name(pid: int) -> Optional[str]:
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            argv = f.read().decode(errors="replace").split("\0")
    except OSError:
        return None
    for a in argv:
        if a.startswith("__name:="):
            return a[len("__name:="):]
    if any(a.endswith("rosmaster") for a in argv):
        return "rosmaster"
    return None


def process_sample(pid: int) -> Optional[Tuple[float, int]]:
    """(CPU seconds so far, peak resident kB) of a process, None when it is gone."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        cpu = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        peak = 0
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    peak = int(line.split()[1])
        return cpu, peak
    except (OSError, IndexError, ValueError):
        return None


class Sampler:
    """CPU seconds and peak memory of every node process under a roslaunch."""

    def __init__(self, root: int) -> None:
        self.root = root
        self.names: Dict[int, str] = {}
        self.first: Dict[int, Tuple[float, float]] = {}    # pid -> (wall, cpu) first seen
        self.last: Dict[int, Tuple[float, float, int]] = {}  # pid -> (wall, cpu, peak kB)

    def sample(self) -> None:
        now = time.monotonic()
        for pid in [self.root] + children_of(self.root):
            if pid not in self.names:
                name = node_name(pid) if pid != self.root else "roslaunch"
                if name is None:
                    continue
                self.names[pid] = name
            got = process_sample(pid)
            if got is None:
                continue
            self.first.setdefault(pid, (now, got[0]))
            self.last[pid] = (now, got[0], got[1])

    def table(self) -> Dict[str, Dict[str, float]]:
        out: Dict[str, Dict[str, float]] = {}
        for pid, name in self.names.items():
            if pid not in self.last:
                continue
            (w0, c0), (w1, c1, peak) = self.first[pid], self.last[pid]
            row = out.setdefault(name, {"processes": 0, "cpu_s": 0.0, "cpu_percent": 0.0,
                                        "peak_mb": 0.0})
            row["processes"] += 1
            row["cpu_s"] = round(row["cpu_s"] + c1, 2)
            row["cpu_percent"] = round(row["cpu_percent"]
                                       + 100.0 * (c1 - c0) / max(w1 - w0, 1e-6), 1)
            row["peak_mb"] = round(max(row["peak_mb"], peak / 1024.0), 1)
        return out


def py_spy(pid: int, seconds: float, path: str) -> subprocess.Popen:
    return subprocess.Popen(["py-spy", "record", "--nonblocking", "--rate", "50", "-d",
                             str(int(seconds)), "-f", "raw", "-o", path, "--pid", str(pid)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def profile_top(raw_path: str, count: int = 6) -> List[Dict[str, Any]]:
    """The functions with the most samples of their own in a py-spy raw profile, in percent of
    all samples (every thread)."""
    own: Dict[str, int] = {}
    total = 0
    try:
        with open(raw_path) as f:
            for line in f:
                stack, _, n = line.rstrip().rpartition(" ")
                if not stack:
                    continue
                frame = stack.split(";")[-1]
                name, _, where = frame.partition(" (")
                key = "%s (%s)" % (name, where.split(":")[0].rsplit("/", 1)[-1])
                own[key] = own.get(key, 0) + int(n)
                total += int(n)
    except OSError:
        return []
    top = sorted(own.items(), key=lambda kv: -kv[1])[:count]
    return [{"function": k, "own_percent": round(100.0 * n / max(total, 1), 1)} for k, n in top]


# ------------------------------------------------------------------ the probe (a ROS node)
def probe_main(out_path: str) -> None:
    """Subscribes the clock, dispatch, feedback and mission status with wall times; writes them
    to `out_path` at shutdown."""
    # the package's messages are generated into the catkin workspace (tools/env.sh), not src/
    sys.path[:] = [p for p in sys.path if os.path.abspath(p) != SRC]
    import rospy
    from rosgraph_msgs.msg import Clock
    from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

    from rosplan_multirobot.msg import MissionStatus
    rospy.init_node("fleet_live_probe", disable_signals=True)
    data: Dict[str, List[Any]] = {"clock": [], "dispatch": [], "feedback": [], "status": []}
    last_clock = [0.0]

    def on_clock(msg: Any) -> None:
        now = time.monotonic()
        if now - last_clock[0] >= 0.2:
            last_clock[0] = now
            data["clock"].append((now, msg.clock.to_sec()))

    def on_dispatch(msg: Any) -> None:
        robot = {kv.key: kv.value for kv in msg.parameters}.get("v", "")
        data["dispatch"].append((time.monotonic(), msg.plan_id, msg.action_id, msg.name, robot))

    def on_feedback(msg: Any) -> None:
        data["feedback"].append((time.monotonic(), msg.plan_id, msg.action_id, msg.status))

    def on_status(msg: Any) -> None:
        data["status"].append((time.monotonic(), msg.attempt, msg.stage, msg.ok, msg.final))

    rospy.Subscriber("/clock", Clock, on_clock, queue_size=10)
    rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, on_dispatch, queue_size=500)
    rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, on_feedback, queue_size=500)
    rospy.Subscriber("/rosplan_mission/status", MissionStatus, on_status, queue_size=50)
    stop = [False]

    def on_term(*_: Any) -> None:
        stop[0] = True
    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, on_term)
    while not stop[0]:
        time.sleep(0.2)
    with open(out_path, "w") as f:
        json.dump(data, f)
    rospy.signal_shutdown("done")


# ------------------------------------------------------------------ one run
def log_lines(log_dir: str, node_prefix: str) -> Iterator[str]:
    """Every line of the run's log files of the nodes whose name starts with node_prefix."""
    for root, _, files in os.walk(log_dir):
        for name in files:
            if name.startswith(node_prefix) and name.endswith(".log"):
                with open(os.path.join(root, name), errors="replace") as f:
                    yield from f


def nav_planning(log_dir: str) -> Dict[str, Any]:
    """nav_multirobot's planning time from its log: batches, requests, ms per request, max."""
    import re
    batch = re.compile(r"planned (\d+) requests? (?:together )?\(.*?\) in ([0-9.]+) s")
    requests, seconds, worst, batches = 0, 0.0, 0.0, 0
    for line in log_lines(log_dir, "nav_multirobot"):
        m = batch.search(line)
        if m:
            batches += 1
            requests += int(m.group(1))
            seconds += float(m.group(2))
            worst = max(worst, float(m.group(2)))
    return {"batches": batches, "requests": requests,
            "ms_per_request": round(1000.0 * seconds / requests, 1) if requests else None,
            "max_batch_ms": round(1000.0 * worst, 1)}


def task_planning(log_dir: str) -> Dict[str, Any]:
    """The planner interface's own account of each plan (its log): wall seconds per plan."""
    import re
    found = re.compile(r"plan found for .*?: (\d+) actions, makespan ([0-9.]+) s, planner took "
                       r"([0-9.]+) s")
    plans = []
    for line in log_lines(log_dir, "rosplan_planner_interface"):
        m = found.search(line)
        if m:
            plans.append({"actions": int(m.group(1)), "makespan": float(m.group(2)),
                          "wall_s": float(m.group(3))})
    return {"plans": plans, "wall_s": round(sum(p["wall_s"] for p in plans), 2)}


def timing(probe: Dict[str, Any]) -> Dict[str, Any]:
    """Real-time factor, planning time and dispatcher latency from the probe's records."""
    from rosplan_multirobot.stats import nearest_rank
    out: Dict[str, Any] = {}
    dispatches, feedback = probe["dispatch"], probe["feedback"]
    if dispatches and feedback:
        t0, t1 = dispatches[0][0], max(f[0] for f in feedback)
        clock = [(w, s) for w, s in probe["clock"] if t0 <= w <= t1]
        if len(clock) >= 2 and clock[-1][0] > clock[0][0]:
            out["real_time_factor"] = round((clock[-1][1] - clock[0][1])
                                            / (clock[-1][0] - clock[0][0]), 3)
            out["dispatch_wall_s"] = round(clock[-1][0] - clock[0][0], 1)
            out["dispatch_sim_s"] = round(clock[-1][1] - clock[0][1], 1)
    # dispatcher latency as the probe sees it: a robot's success feedback -> the dispatch of
    # its next action. The two arrive from different publishers (the robot's host, the
    # dispatcher), each late by its own delivery: a loaded robot host delivers the success to
    # the probe after the dispatcher has answered it, so a pair may come out negative. Those
    # count too (leaving them out biases the figures up); dispatcher_latency (from the
    # dispatcher's log) is the dispatcher's own.
    succeeded = {(p, a): w for w, p, a, status in feedback
                 if status == 2}            # ACTION_SUCCEEDED_TO_GOAL_STATE
    by_robot: Dict[str, List[Tuple[float, int, int]]] = {}
    for w, p, a, _, robot in dispatches:
        by_robot.setdefault(robot, []).append((w, p, a))
    latencies = []
    for seq in by_robot.values():
        seq.sort()
        for (_, p, a), (w_next, p_next, _) in zip(seq, seq[1:], strict=False):
            done = succeeded.get((p, a))
            if p_next == p and done is not None:
                latencies.append(w_next - done)
    # a robot host's acceptance: the dispatch -> the action's first ACTION_ENABLED. The
    # dispatcher's latency ends at the dispatch; a host that is slow to take it up delays the
    # robot by this much more
    enabled: Dict[Tuple[int, int], float] = {}
    for w, p, a, status in feedback:
        if status == 1:                     # ACTION_ENABLED
            enabled.setdefault((p, a), w)
    accepts = sorted(enabled[(p, a)] - w for w, p, a, _, _ in dispatches if (p, a) in enabled)
    if accepts:
        out["accept_delay_s"] = {
            "count": len(accepts), "median": round(accepts[len(accepts) // 2], 2),
            "p95": round(nearest_rank(accepts, 0.95), 2),
            "max": round(accepts[-1], 2)}
    if latencies:
        latencies.sort()
        out["dispatch_latency_ms"] = {
            "count": len(latencies),
            "mean": round(1000.0 * sum(latencies) / len(latencies), 1),
            "p95": round(1000.0 * nearest_rank(latencies, 0.95), 1),
            "max": round(1000.0 * latencies[-1], 1),
            "min": round(1000.0 * latencies[0], 1)}
    return out


def dispatcher_latency(log_dir: str) -> Optional[Dict[str, Any]]:
    """The dispatcher's own account of the latency from the arrival of a robot's success to
    the dispatch of its next action (its log's line at the end of each plan), the last plan's."""
    import re
    found = re.compile(r"(\d+) dispatches after their robot's success, latency from its arrival "
                       r"(-?[0-9.]+) ms mean, (-?[0-9.]+) ms p95, (-?[0-9.]+) ms max "
                       r"\((\d+) dispatched before the success arrived\)")
    out = None
    for line in log_lines(log_dir, "rosplan_plan_dispatcher"):
        m = found.search(line)
        if m:
            out = {"count": int(m.group(1)), "mean": float(m.group(2)),
                   "p95": float(m.group(3)), "max": float(m.group(4)),
                   "before_success": int(m.group(5))}
    return out


def start_hogs(count: int) -> List["subprocess.Popen[bytes]"]:
    """`count` busy processes (the overload mode): each spins a Python loop until killed."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]


def stop_hogs(hogs: List["subprocess.Popen[bytes]"]) -> None:
    for hog in hogs:
        hog.kill()
    for hog in hogs:
        hog.wait(timeout=10)


def row_key(r: Dict[str, Any]) -> Tuple[Any, ...]:
    return (r["robot_host"], r.get("requested_rtf", 1.0), r.get("hog", 0), r["robots"])


def run_size(count: int, args: argparse.Namespace, port: int) -> Dict[str, Any]:
    from rosplan_multirobot.analysis.bag import read_bag
    from rosplan_multirobot.analysis.metrics import compute_metrics
    from rosplan_multirobot.scenario.generate import PROBLEM_FILE, generate
    from rosplan_multirobot.scenario.load import scenario_from_dict
    out_dir = os.path.abspath(os.path.join(args.work_dir, "plaza%d" % count))
    subprocess.run(["rm", "-rf", out_dir], check=True)
    scenario = scenario_from_dict(scenario_data(count, args), path="<fleet_live %d>" % count,
                                  base_dir=ROOT)
    paths = generate(scenario, out_dir)
    with open(os.path.join(out_dir, PROBLEM_FILE), "w") as f:
        f.write(sparse_problem(scenario, count))
    with open(paths["launch"]) as f:
        text = f.read()
    # the simulator's streams at --publish-rate Hz of sim time (the generated launch keeps
    # bullet_sim.launch's default): the controllers run at 20 Hz, the bag records every stream
    sim = '    <arg name="gui" value="$(arg gui)"/>\n'
    if sim not in text:
        raise RuntimeError("the generated launch has no simulator include to set rates in")
    text = text.replace(sim, sim + '    <arg name="publish_rate" value="%g"/>\n'
                        % args.publish_rate, 1)
    with open(paths["launch"], "w") as f:
        f.write(text)
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = "http://127.0.0.1:%d/" % port
    env["ROS_LOG_DIR"] = os.path.join(out_dir, "log")
    began = time.monotonic()
    launch = subprocess.Popen(["roslaunch", "-p", str(port), paths["launch"]], env=env, cwd=out_dir,
                              stdout=open(os.path.join(out_dir, "roslaunch.out"), "w"),
                              stderr=subprocess.STDOUT, start_new_session=True)
    probe_path = os.path.join(out_dir, "probe.json")
    probe = None
    sampler = Sampler(launch.pid)
    profiles: Dict[str, Tuple[subprocess.Popen, str]] = {}
    deadline = began + args.timeout
    timed_out = False
    while launch.poll() is None:
        if probe is None and time.monotonic() - began > 2.0:
            probe = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--probe",
                                      probe_path], env=env, start_new_session=True)
        sampler.sample()
        if args.profile and not profiles and count == max(args.sizes) and \
                time.monotonic() - began > args.profile_after:
            for pid, name in sampler.names.items():
                if name in MAIN_NODES:
                    raw = os.path.join(out_dir, "profile_%s.raw" % name)
                    profiles[name] = (py_spy(pid, args.profile_seconds, raw), raw)
        if time.monotonic() > deadline:
            timed_out = True
            break
        time.sleep(1.0)
    wall = time.monotonic() - began
    from rosplan_multirobot.scenario.runner import stop_launch
    stop_launch(launch, grace=30.0)
    if probe is not None:
        probe.send_signal(signal.SIGTERM)
        try:
            probe.wait(timeout=20)
        except subprocess.TimeoutExpired:
            probe.kill()
    for proc, _ in profiles.values():
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
    row: Dict[str, Any] = {"robots": count, "robot_host": args.robot_host,
                           "planner": args.planner, "requested_rtf": args.real_time_factor,
                           "wall_s": round(wall, 1), "timed_out": timed_out}
    try:
        with open(os.path.join(out_dir, "result.json")) as f:
            result = json.load(f)
        row.update(goal_achieved=result.get("goal_achieved"), replans=result.get("replans"),
                   mission_sim_s=round(float(result.get("mission_time", 0.0)), 1))
    except (OSError, ValueError):
        row.update(goal_achieved=False, detail="no result.json (the mission did not end)")
    try:
        with open(probe_path) as f:
            row.update(timing(json.load(f)))
    except (OSError, ValueError):
        pass
    bag = os.path.join(out_dir, scenario.name + ".bag")
    if os.path.exists(bag):
        metrics = compute_metrics(read_bag(bag))
        row.update(contacts_robot_robot=metrics["robot_robot_contacts"],
                   contacts_robot_wall=metrics["robot_wall_contacts"],
                   min_robot_gap=metrics["min_robot_gap"],
                   actions_succeeded=metrics["actions_succeeded"],
                   actions_failed=metrics["actions_failed"],
                   robots_arrived=metrics["robots_arrived"])
    else:
        row["contacts_robot_robot"] = None
    row["nav"] = nav_planning(os.path.join(out_dir, "log"))
    row["dispatcher_latency_ms"] = dispatcher_latency(os.path.join(out_dir, "log"))
    row["task_planning"] = task_planning(os.path.join(out_dir, "log"))
    row["nodes"] = sampler.table()
    if profiles:
        row["profile"] = {name: profile_top(raw) for name, (_, raw) in profiles.items()}
    return row


# ------------------------------------------------------------------ report
def host_label(r: Dict[str, Any]) -> str:
    """The host column: the robot host, a requested real-time factor other than 1, the hogs."""
    label = str(r["robot_host"])
    if r.get("requested_rtf", 1.0) != 1.0:
        label += ", rtf %g requested" % r["requested_rtf"]
    if r.get("hog"):
        label += ", %d hogs (load %.0f)" % (r["hog"], r.get("load_average", 0.0))
    return label


def table(rows: List[Dict[str, Any]]) -> str:
    head = ("| robots | host | goal | RTF achieved | wall s | mission sim s | task planning s | "
            "nav ms/req | nav max batch ms | dispatch latency ms, dispatcher (mean / p95) | "
            "probe (mean / p95 / min) | accepted after dispatch s (median / max) | "
            "r-r contacts | "
            "min gap m | top CPU % (node) | peak MB (node) |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        nodes = r.get("nodes", {})
        top = sorted(nodes.items(), key=lambda kv: -kv[1]["cpu_percent"])[:3]
        peak = sorted(nodes.items(), key=lambda kv: -kv[1]["peak_mb"])[:2]
        lat = r.get("dispatch_latency_ms") or {}
        own = r.get("dispatcher_latency_ms") or {}
        nav = r.get("nav") or {}
        accept = r.get("accept_delay_s") or {}
        lines.append("| %s |" % " | ".join(str(v) for v in (
            r["robots"], host_label(r), r.get("goal_achieved"), r.get("real_time_factor", "-"),
            r["wall_s"], r.get("mission_sim_s", "-"), (r.get("task_planning") or {}).get("wall_s", "-"),
            nav.get("ms_per_request", "-"), nav.get("max_batch_ms", "-"),
            "%s / %s" % (own.get("mean", "-"), own.get("p95", "-")),
            "%s / %s / %s" % (lat.get("mean", "-"), lat.get("p95", "-"), lat.get("min", "-")),
            "%s / %s" % (accept.get("median", "-"), accept.get("max", "-")),
            r.get("contacts_robot_robot", "-"), r.get("min_robot_gap", "-"),
            ", ".join("%s %s" % (v["cpu_percent"], k) for k, v in top),
            ", ".join("%s %s" % (v["peak_mb"], k) for k, v in peak))))
    return "\n".join(lines)


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "fleet_live.json"))
    parser.add_argument("--sizes", default=",".join(map(str, SIZES)),
                        help="robot counts, comma-separated; each runs on the smallest plaza "
                        "with a bay per robot: worlds/plaza50.yaml up to 50 robots, "
                        "worlds/plaza100.yaml (10 x 10 bays) up to 100")
    parser.add_argument("--real-time-factor", type=float, default=1.0)
    parser.add_argument("--planner", default="kairos_first")
    parser.add_argument("--robot-host", default="fleet", choices=("fleet", "per_robot"))
    parser.add_argument("--publish-rate", type=float, default=20.0,
                        help="Hz of sim time of the simulator's odom, tf, ground truth, clock")
    parser.add_argument("--timeout", type=float, default=540.0,
                        help="wall seconds one size may take")
    parser.add_argument("--work-dir", default=os.path.join(ROOT, "build", "bench", "fleet_live"))
    parser.add_argument("--keep-going", action="store_true",
                        help="run the larger sizes also after a size missed its goal")
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--profile-after", type=float, default=45.0)
    parser.add_argument("--profile-seconds", type=float, default=30.0)
    parser.add_argument("--hog", type=int, default=0,
                        help="busy processes beside the stack (the overload mode)")
    parser.add_argument("--port", type=int, default=int(os.environ.get("ROS_PORT", "11611")) + 7)
    parser.add_argument("--probe", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.probe:
        probe_main(args.probe)
        return 0
    args.sizes = [int(s) for s in args.sizes.split(",") if s]
    os.makedirs(args.work_dir, exist_ok=True)
    try:
        with open(args.out) as f:
            previous = {row_key(r): r for r in json.load(f).get("rows", [])}
    except (OSError, ValueError):
        previous = {}
    for count in args.sizes:
        print("fleet_live: %d robots (%s) ..." % (count, args.robot_host), flush=True)
        hogs = start_hogs(args.hog)
        try:
            row = run_size(count, args, args.port)
        finally:
            load = os.getloadavg()[0]
            stop_hogs(hogs)
        row["hog"], row["load_average"] = args.hog, round(load, 1)
        previous[row_key(row)] = row
        print(table([row]), flush=True)
        failed = not row.get("goal_achieved")
        rows = sorted(previous.values(), key=row_key)
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            json.dump({"rows": rows}, f, indent=1)
        if failed and not args.keep_going:
            print("fleet_live: %d robots did not reach the goal (see %s): larger sizes not run"
                  % (count, os.path.join(args.work_dir, "plaza%d" % count)), flush=True)
            break
    rows = sorted(previous.values(), key=row_key)
    print(table(rows))
    with open(os.path.splitext(args.out)[0] + ".md", "w") as f:
        f.write(table(rows) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
