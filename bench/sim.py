"""Real-time factor of the Bullet simulator core with 1, 8, 50 and 100 robots driving, headless.

1 and 8 robots drive in the corridors world (the 8 start where simulation 2 starts them); 50
and 100 robots need more room, so they drive in 20 m x 20 m and 30 m x 30 m open worlds built
in code. Every robot gets
a new cmd_vel every 0.1 s of sim time (as a 10 Hz controller would): full speed ahead with a
slowly varying turn, so robots sweep the map, meet walls and each other.

    python bench/sim.py --out build/bench/sim.json [--seconds 20] [--repeat 3]
                        [--node-seconds 5 | --no-node] [--publish-rate 50] [--profile]

With ROS available (make bench-sim sources tools/env.sh) it also measures the bullet_sim node at
real_time_factor 0 on a private master: the same robots, driving on one constant cmd_vel, while
this process subscribes to every odom topic and /tf as the robots' own nodes would. It reports
the node's real-time factor next to the core's, the CPU of the node and of the subscribing
process, and how many odom and tf messages reached the subscriber per sim second (rate x robots
and rate when it keeps up; a subscriber that falls behind loses messages, the node never waits).
--profile adds the top functions of a cProfile of the core and a py-spy profile of the node.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import Optional, Sequence

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))
from rosplan_multirobot.sim import RobotSpec, SimConfig, Simulator  # noqa: E402
from rosplan_multirobot.world import load_world, open_world  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SIM2_STARTS = [(1, 1), (1, 3), (1, 4), (1, 7), (9, 1), (9, 3), (9, 5), (9, 7)]


def corridor_robots(world, count):
    return [RobotSpec("robot%d" % (i + 1), *world.cell_center(c), 0.0 if c[0] == 1 else math.pi)
            for i, c in enumerate(SIM2_STARTS[:count])]


def grid_robots(world, count, spacing=4):
    cells = [(x, y) for y in range(3, world.height - 2, spacing)
             for x in range(3, world.width - 2, spacing)]
    return [RobotSpec("robot%d" % (i + 1), *world.cell_center(c), (i * 2.4) % (2 * math.pi))
            for i, c in enumerate(cells[:count])]


def run_case(name, world, robots, seconds, config):
    sim = Simulator(world, robots, config)
    steps_per_command = max(1, int(round(0.1 / config.physics_step)))
    phases = np.arange(len(robots)) * 0.7
    steps = int(round(seconds / config.physics_step))
    start, cpu_start = time.perf_counter(), time.process_time()
    for _ in range(0, steps, steps_per_command):
        t = sim.time
        turns = 1.2 * np.sin(0.4 * t + phases)
        for i, robot in enumerate(sim.names):
            sim.set_command(robot, 0.5, turns[i])
        sim.step(steps_per_command)
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    summary = sim.contacts.summary()
    sim.close()
    return {"case": name, "robots": len(robots), "world": world.name,
            "sim_seconds": round(steps * config.physics_step, 3), "wall_seconds": round(wall, 3),
            "real_time_factor": round(steps * config.physics_step / wall, 1),
            # CPU seconds are less sensitive than wall seconds to other load on a shared machine
            "cpu_real_time_factor": round(steps * config.physics_step / max(cpu, 1e-9), 1),
            "step_us": round(wall / steps * 1e6, 1), "contacts": summary["contacts"],
            "min_robot_distance": summary["min_robot_distance"],
            # the 1-minute load average as the case ended: how busy the machine was
            "load_average": round(os.getloadavg()[0], 2)}


def free_port():
    import socket
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def process_cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a process so far (Linux /proc)."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def py_spy_top(raw_path: str, count: int = 8, thread: str = "") -> list:
    """The functions with the most samples of their own in a py-spy raw (collapsed) profile,
    counting only the stacks that contain `thread` (the main thread: "<module> (script"); the
    percentages are of that thread's wall time."""
    own, total = {}, 0
    with open(raw_path) as f:
        for line in f:
            stack, _, n = line.rstrip().rpartition(" ")
            if not stack or thread not in stack:
                continue
            total += int(n)
            frame = stack.split(";")[-1]
            name = frame.split(" (")[0]
            where = frame.split(" (")[1].split(":")[0].rsplit("/", 1)[-1] if " (" in frame else ""
            key = "%s (%s)" % (name, where)
            own[key] = own.get(key, 0) + int(n)
    top = sorted(own.items(), key=lambda kv: -kv[1])[:count]
    return [{"function": k, "own_percent": round(100.0 * n / max(total, 1), 1)} for k, n in top]


def core_profile(world, robots, seconds, config, count: int = 8) -> list:
    """cProfile of one core run: the functions with the most time of their own."""
    import cProfile
    import pstats
    profiler = cProfile.Profile()
    profiler.runcall(run_case, "profile", world, robots, seconds, config)
    stats = pstats.Stats(profiler)
    total = sum(v[2] for v in stats.stats.values())
    rows = sorted(stats.stats.items(), key=lambda kv: -kv[1][2])[:count]
    return [{"function": "%s (%s:%d)" % (fn, os.path.basename(path), line),
             "own_percent": round(100.0 * v[2] / max(total, 1e-9), 1)}
            for (path, line, fn), v in rows]


class NodeBench:
    """A private rosmaster and one bullet_sim process per case; sim time read from /clock."""

    def __init__(self, work_dir: str) -> None:
        import subprocess
        self.subprocess = subprocess
        self.work_dir = work_dir
        self.port = free_port()
        os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d/" % self.port
        self.master = subprocess.Popen(["rosmaster", "--core", "-p", str(self.port)],
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        import rosgraph
        for _ in range(100):
            if rosgraph.is_master_online():
                break
            time.sleep(0.1)
        import rospy
        self.rospy = rospy
        rospy.init_node("bench_sim", anonymous=True, disable_signals=True)

    def run(self, name: str, world, robots: list, seconds: float, rate: float = 50.0,
            profile_dir: Optional[str] = None, extra: Sequence[str] = ()) -> dict:
        import yaml
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from tf2_msgs.msg import TFMessage

        from rosplan_multirobot.world import save_world
        rospy = self.rospy
        world_file = os.path.join(self.work_dir, "bench_world_%s.yaml" % world.name)
        save_world(world, world_file)
        robot_yaml = yaml.safe_dump([{"name": r.name, "x": r.x, "y": r.y, "yaw": r.yaw}
                                     for r in robots], default_flow_style=True, width=1 << 20).strip()
        # One cmd_vel per robot drives it for the whole case: no command timeout (at 50x real
        # time a 10 Hz controller would have to publish 500 times a wall second per robot).
        node = self.subprocess.Popen(
            ["rosrun", "rosplan_multirobot", "bullet_sim", "__name:=bullet_sim",
             "_world:=" + world_file, "_robots:=" + robot_yaml, "_real_time_factor:=0",
             "_publish_rate:=%g" % rate, "_cmd_vel_timeout:=0"] + list(extra),
            stdout=self.subprocess.DEVNULL, stderr=self.subprocess.DEVNULL)
        clock = []
        counts = {"odom": 0, "tf": 0}
        driving = set()

        def on_odom(msg: Odometry) -> None:
            counts["odom"] += 1
            if msg.twist.twist.linear.x > 0.4:
                driving.add(msg.child_frame_id)

        def on_tf(msg: TFMessage) -> None:
            counts["tf"] += 1
        subs = [rospy.Subscriber("/clock", Clock, lambda m: clock.append(
            (time.perf_counter(), m.clock.to_sec())))]
        subs += [rospy.Subscriber("/%s/odom" % r.name, Odometry, on_odom) for r in robots]
        subs.append(rospy.Subscriber("/tf", TFMessage, on_tf))
        pubs = [rospy.Publisher("/%s/cmd_vel" % r.name, Twist, queue_size=1) for r in robots]
        deadline = time.perf_counter() + 30
        while not clock and time.perf_counter() < deadline:
            time.sleep(0.05)
        for k, pub in enumerate(pubs):      # one command each, repeated until connected
            msg = Twist()
            msg.linear.x, msg.angular.z = 0.5, 0.3 + 0.05 * k
            for _ in range(40):
                if pub.get_num_connections():
                    break
                time.sleep(0.05)
            for _ in range(3):      # the first message after connecting can be lost
                pub.publish(msg)
                time.sleep(0.02)
        time.sleep(1.0)
        spy = None
        if profile_dir:
            # --nonblocking: py-spy must not stop the node for every sample (with a hundred
            # threads that halves its speed); the figures of a profiled run are not reported
            raw = os.path.join(profile_dir, "node_%d.raw" % len(robots))
            spy = self.subprocess.Popen(
                ["py-spy", "record", "--pid", str(node.pid), "--duration", str(int(seconds)),
                 "--rate", "100", "--nonblocking", "--format", "raw", "--output", raw],
                stdout=self.subprocess.DEVNULL, stderr=self.subprocess.DEVNULL)
        start = len(clock)
        counts["odom"] = counts["tf"] = 0
        node_cpu0, own_cpu0 = process_cpu_seconds(node.pid), time.process_time()
        time.sleep(seconds)
        node_cpu = process_cpu_seconds(node.pid) - node_cpu0
        own_cpu = time.process_time() - own_cpu0
        end = len(clock)
        received = dict(counts)
        if spy is not None:
            try:        # on a loaded machine py-spy can take far longer than its duration
                spy.wait(timeout=seconds + 60)
            except self.subprocess.TimeoutExpired:
                spy.kill()
                spy.wait()
        node.send_signal(2)
        try:
            node.wait(timeout=20)
        except self.subprocess.TimeoutExpired:
            node.kill()
        for sub in subs:
            sub.unregister()
        for pub in pubs:
            pub.unregister()
        if end - start < 2:
            return {"case": name, "robots": len(robots), "real_time_factor": None}
        (w0, s0), (w1, s1) = clock[start], clock[end - 1]
        sim_s = s1 - s0
        result = {"case": name, "robots": len(robots), "sim_seconds": round(sim_s, 3),
                  "wall_seconds": round(w1 - w0, 3),
                  "real_time_factor": round(sim_s / (w1 - w0), 1),
                  "node_cpu_percent": round(100.0 * node_cpu / seconds),
                  # sim seconds per CPU second of the node: what it would reach on a free core
                  "cpu_real_time_factor": round(sim_s / max(node_cpu * (w1 - w0) / seconds, 1e-9), 1),
                  "subscriber_cpu_percent": round(100.0 * own_cpu / seconds),
                  "publish_rate_hz": rate,
                  # what the subscribing process got: rate x robots when it keeps up
                  "odom_received_per_sim_s": round(received["odom"] / max(sim_s, 1e-9), 1),
                  "tf_received_per_sim_s": round(received["tf"] / max(sim_s, 1e-9), 1),
                  "robots_driving": len(driving), "load_average": round(os.getloadavg()[0], 2)}
        if spy is not None and os.path.exists(raw):
            profiles = {"profile": py_spy_top(raw, thread="<module> (bullet_sim")}
            return profiles
        return result

    def close(self) -> None:
        self.rospy.signal_shutdown("bench done")
        self.master.terminate()
        self.master.wait(timeout=10)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "sim.json"))
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds per case")
    parser.add_argument("--physics-step", type=float, default=0.01)
    parser.add_argument("--node-seconds", type=float, default=5.0,
                        help="wall seconds per case for the node measurement")
    parser.add_argument("--publish-rate", type=float, default=50.0,
                        help="the node's odom, tf, ground truth and clock rate (Hz of sim time)")
    parser.add_argument("--no-node", action="store_true", help="measure the core only")
    parser.add_argument("--node-param", action="append", default=[],
                        help="extra private parameter for the node, as _name:=value")
    parser.add_argument("--repeat", type=int, default=3, help="core runs per case (best kept)")
    parser.add_argument("--robots", type=int, action="append",
                        help="run only the case with this many robots (1, 8, 50, 100; repeatable)")
    parser.add_argument("--profile", action="store_true",
                        help="also profile: the core with cProfile, the node with py-spy "
                             "(pip install py-spy); top functions go into the JSON")
    args = parser.parse_args(argv)
    config = SimConfig(physics_step=args.physics_step)
    corridors = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    big = open_world(40, 40, name="open40x40")
    bigger = open_world(60, 60, name="open60x60")
    cases = [("1 robot, corridors", corridors, corridor_robots(corridors, 1)),
             ("8 robots, corridors", corridors, corridor_robots(corridors, 8)),
             ("50 robots, open 20x20 m", big, grid_robots(big, 50)),
             ("100 robots, open 30x30 m", bigger, grid_robots(bigger, 100))]
    if args.robots:
        cases = [c for c in cases if len(c[2]) in args.robots]
    # issue 32: the node within 2x of its core, at least these real-time factors
    targets = {1: None, 8: 120.0, 50: 30.0, 100: 10.0}
    out_dir = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(out_dir, exist_ok=True)
    profile_dir = None
    if args.profile:
        import shutil
        profile_dir = os.path.join(out_dir, "sim_profiles")
        os.makedirs(profile_dir, exist_ok=True)
        if not shutil.which("py-spy"):
            print("py-spy not on PATH: the node is not profiled (pip install py-spy)")
    results = []
    for name, world, robots in cases:
        # Best of N: on a shared machine the slower runs measure the neighbours, not the code.
        runs = sorted((run_case(name, world, robots, args.seconds, config)
                       for _ in range(args.repeat)), key=lambda r: r["wall_seconds"])
        r = runs[0]
        r["repeats"] = args.repeat
        r["median_real_time_factor"] = runs[len(runs) // 2]["real_time_factor"]
        r["target"] = targets[r["robots"]]
        if args.profile:
            r["profile"] = core_profile(world, robots, args.seconds, config)
        results.append(r)

    node_results = []
    if not args.no_node:
        try:
            import rospy  # noqa: F401
        except ImportError:
            print("rospy not importable: skipping the node measurement (source tools/env.sh)")
        else:
            import shutil
            spy_dir = profile_dir if profile_dir and shutil.which("py-spy") else None
            bench = NodeBench(out_dir)
            try:
                for name, world, robots in cases:
                    result = bench.run(name, world, robots, args.node_seconds, args.publish_rate,
                                       None, args.node_param)
                    if spy_dir:
                        result.update(bench.run(name, world, robots, args.node_seconds,
                                                args.publish_rate, spy_dir, args.node_param))
                    node_results.append(result)
            finally:
                bench.close()
    for r in results:
        node = next((n for n in node_results if n["robots"] == r["robots"]), {})
        r["node"] = node
        rtf = node.get("real_time_factor")
        r["node_real_time_factor"] = rtf
        r["core_over_node"] = round(r["real_time_factor"] / rtf, 2) if rtf else None
        r["meets_target"] = r["target"] is None or (rtf is not None and rtf >= r["target"])
    report = {"benchmark": "sim", "physics_step": args.physics_step,
              "publish_rate_hz": args.publish_rate, "results": results, "node": node_results}
    with open(args.out, "w") as f:
        json.dump(report, f, indent=2)

    def cell(value: object) -> object:
        return "-" if value is None else value
    header = ["case", "robots", "core RTF", "median", "us/step", "contacts", "node RTF", "target",
              "core/node", "node CPU %", "node RTF (cpu)", "subscriber CPU %", "odom recv/sim s",
              "tf recv/sim s", "load core/node"]
    rows = [[r["case"], r["robots"], r["real_time_factor"], r["median_real_time_factor"],
             r["step_us"], r["contacts"], cell(r["node_real_time_factor"]),
             "-" if r["target"] is None else ">= %g" % r["target"], cell(r["core_over_node"]),
             cell(r["node"].get("node_cpu_percent")),
             cell(r["node"].get("cpu_real_time_factor")),
             cell(r["node"].get("subscriber_cpu_percent")),
             cell(r["node"].get("odom_received_per_sim_s")),
             cell(r["node"].get("tf_received_per_sim_s")),
             "%s/%s" % (r["load_average"], cell(r["node"].get("load_average")))] for r in results]
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows, strict=True)]
    print("Bullet simulator, headless, physics step %g s; core: best of %d runs of %g sim s; node: "
          "real_time_factor 0, odom + tf at %g Hz sim time, all subscribed by one process, %g wall s"
          % (args.physics_step, args.repeat, args.seconds, args.publish_rate, args.node_seconds))
    for row in [header] + rows:
        print("  ".join(str(x).ljust(w) for x, w in zip(row, widths, strict=True)))
    if args.profile:
        for r in results:
            for who, top in (("core", r.get("profile")), ("node", r["node"].get("profile"))):
                if top:
                    print("%s, %d robots: %s" % (who, r["robots"], "; ".join(
                        "%s %.1f%%" % (t["function"], t["own_percent"]) for t in top[:4])))
    md = os.path.splitext(args.out)[0] + ".md"
    with open(md, "w") as f:
        f.write("| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n")
        for row in rows:
            f.write("| " + " | ".join(str(x) for x in row) + " |\n")
    print("wrote %s and %s" % (args.out, md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
