"""Real-time factor of the Bullet simulator core with 1, 8 and 50 robots driving, headless.

1 and 8 robots drive in the corridors world (the 8 start where simulation 2 starts them); 50
robots need more room, so they drive in a 20 m x 20 m open world built in code. Every robot gets
a new cmd_vel every 0.1 s of sim time (as a 10 Hz controller would): full speed ahead with a
slowly varying turn, so robots sweep the map, meet walls and each other.

    python bench/sim.py --out build/bench/sim.json [--seconds 20] [--repeat 3]
                        [--node-seconds 6 | --no-node]

With ROS available (make bench-sim sources tools/env.sh) it also measures the bullet_sim node at
real_time_factor 0 on a private master: the same robots, driving on one constant cmd_vel, while
this process subscribes to every odom topic and /tf as the robots' own nodes would, once with
the default queued publishers and once with ~synchronous_publish.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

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
            "min_robot_distance": summary["min_robot_distance"]}


def free_port():
    import socket
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class NodeBench:
    """A private rosmaster and one bullet_sim process per case; sim time read from /clock."""

    def __init__(self, work_dir):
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

    def run(self, name, world, robots, seconds, synchronous=False):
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
        node = self.subprocess.Popen(
            ["rosrun", "rosplan_multirobot", "bullet_sim", "__name:=bullet_sim",
             "_world:=" + world_file, "_robots:=" + robot_yaml, "_real_time_factor:=0",
             "_synchronous_publish:=%s" % str(synchronous).lower()],
            stdout=self.subprocess.DEVNULL, stderr=self.subprocess.DEVNULL)
        clock = []
        counts = {"odom": 0}
        driving = set()

        def on_odom(msg):
            counts["odom"] += 1
            if msg.twist.twist.linear.x > 0.4:
                driving.add(msg.child_frame_id)
        subs = [rospy.Subscriber("/clock", Clock, lambda m: clock.append(
            (time.perf_counter(), m.clock.to_sec())))]
        subs += [rospy.Subscriber("/%s/odom" % r.name, Odometry, on_odom) for r in robots]
        subs.append(rospy.Subscriber("/tf", TFMessage, lambda _: None))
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
        start = len(clock)
        counts["odom"] = 0
        time.sleep(seconds)
        end = len(clock)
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
        return {"case": name, "robots": len(robots), "sim_seconds": round(s1 - s0, 3),
                "wall_seconds": round(w1 - w0, 3),
                "real_time_factor": round((s1 - s0) / (w1 - w0), 1),
                "odom_msgs_per_wall_s": round(counts["odom"] / seconds),
                "robots_driving": len(driving)}

    def close(self):
        self.rospy.signal_shutdown("bench done")
        self.master.terminate()
        self.master.wait(timeout=10)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "sim.json"))
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds per case")
    parser.add_argument("--physics-step", type=float, default=0.01)
    parser.add_argument("--node-seconds", type=float, default=4.0,
                        help="wall seconds per case for the node measurement")
    parser.add_argument("--no-node", action="store_true", help="measure the core only")
    parser.add_argument("--repeat", type=int, default=3, help="core runs per case (best kept)")
    args = parser.parse_args(argv)
    config = SimConfig(physics_step=args.physics_step)
    corridors = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    big = open_world(40, 40, name="open40x40")
    cases = [("1 robot, corridors", corridors, corridor_robots(corridors, 1)),
             ("8 robots, corridors", corridors, corridor_robots(corridors, 8)),
             ("50 robots, open 20x20 m", big, grid_robots(big, 50))]
    targets = {1: None, 8: 50.0, 50: 10.0}
    results = []
    for name, world, robots in cases:
        # Best of N: on a shared machine the slower runs measure the neighbours, not the code.
        runs = sorted((run_case(name, world, robots, args.seconds, config)
                       for _ in range(args.repeat)), key=lambda r: r["wall_seconds"])
        r = runs[0]
        r["repeats"] = args.repeat
        r["median_real_time_factor"] = runs[len(runs) // 2]["real_time_factor"]
        r["target"] = targets[r["robots"]]
        r["meets_target"] = r["target"] is None or r["real_time_factor"] >= r["target"]
        results.append(r)

    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    node_results = []
    if not args.no_node:
        try:
            import rospy  # noqa: F401
        except ImportError:
            print("rospy not importable: skipping the node measurement (source tools/env.sh)")
        else:
            bench = NodeBench(os.path.dirname(os.path.abspath(args.out)))
            try:
                for name, world, robots in cases:
                    for synchronous in (False, True):
                        result = bench.run(name, world, robots, args.node_seconds, synchronous)
                        result["synchronous_publish"] = synchronous
                        node_results.append(result)
            finally:
                bench.close()
    for r in results:
        for key, synchronous in (("node_real_time_factor", False),
                                 ("node_sync_real_time_factor", True)):
            node = next((n for n in node_results if n["robots"] == r["robots"]
                         and n["synchronous_publish"] == synchronous), None)
            r[key] = node and node["real_time_factor"]
    report = {"benchmark": "sim", "physics_step": args.physics_step,
              "command_rate_hz": 10, "results": results, "node": node_results}
    with open(args.out, "w") as f:
        json.dump(report, f, indent=2)
    header = ["case", "robots", "sim s", "wall s", "core RTF", "median", "core RTF (cpu)",
              "target", "us/step", "contacts", "node RTF", "node RTF (sync)"]
    rows = [[r["case"], r["robots"], r["sim_seconds"], r["wall_seconds"], r["real_time_factor"],
             r["median_real_time_factor"], r["cpu_real_time_factor"],
             "-" if r["target"] is None else ">= %g" % r["target"], r["step_us"], r["contacts"],
             "-" if r["node_real_time_factor"] is None else r["node_real_time_factor"],
             "-" if r["node_sync_real_time_factor"] is None else r["node_sync_real_time_factor"]]
            for r in results]
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows, strict=True)]
    print("Bullet simulator, headless, physics step %g s; core: best of %d runs of %g sim s; "
          "node: real_time_factor 0, odom + tf subscribed, %g wall s"
          % (args.physics_step, args.repeat, args.seconds, args.node_seconds))
    for row in [header] + rows:
        print("  ".join(str(x).ljust(w) for x, w in zip(row, widths, strict=True)))
    md = os.path.splitext(args.out)[0] + ".md"
    with open(md, "w") as f:
        f.write("| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n")
        for row in rows:
            f.write("| " + " | ".join(str(x) for x in row) + " |\n")
    print("wrote %s and %s" % (args.out, md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
