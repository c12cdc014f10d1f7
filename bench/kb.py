"""make bench-kb: the knowledge base with 10,000 facts loaded.

Measures update_array and query_state calls per second through the ROS services (a private
roscore on a free port, the real rosplan_knowledge_base node) and core condition evaluation in µs.
"""
import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
import timeit

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:  # the catkin devel space (tools/env.sh) also provides the generated messages
    import rosplan_multirobot.msg  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))
from rosplan_multirobot.knowledge import KnowledgeBase, Query  # noqa: E402
from rosplan_multirobot.pddl import ground_action, load_domain, parse_problem  # noqa: E402

DOMAIN = os.path.join(ROOT, "domains", "doors", "domain.pddl")


def big_problem(n_waypoints=100):
    """n*(n-1) connected facts + robots: 9,900 + 100 visited = 10,000 facts for n = 100."""
    wps = ["wp%d" % i for i in range(n_waypoints)]
    init = ["(connected %s %s)" % (a, b) for a in wps for b in wps if a != b]
    init += ["(visited %s)" % w for w in wps[:n_waypoints - 2]]
    init += ["(robot_at robot1 wp0)", "(robot_at robot2 wp1)"]
    return ("(define (problem big) (:domain turtlebot_doors) (:objects %s - waypoint robot1 robot2 - robot)"
            " (:init %s) (:goal (robot_at robot1 wp5)))" % (" ".join(wps), " ".join(init)))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rate(fn, seconds):
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        fn()
        n += 1
    return n / (time.perf_counter() - start)


def ros_bench(problem_path, seconds):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d/" % port)
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    procs = [subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    try:
        import rospy
        from diagnostic_msgs.msg import KeyValue

        from rosplan_multirobot.msg import KnowledgeItem
        from rosplan_multirobot.srv import KnowledgeQueryService, KnowledgeUpdateServiceArray
        time.sleep(2.0)
        procs.append(subprocess.Popen(["rosrun", "rosplan_multirobot", "rosplan_knowledge_base",
                                       "_domain_path:=" + DOMAIN, "_problem_path:=" + problem_path],
                                      env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        rospy.init_node("bench_kb", anonymous=True, disable_signals=True)
        rospy.wait_for_service("/rosplan_knowledge_base/update_array", timeout=60)
        update = rospy.ServiceProxy("/rosplan_knowledge_base/update_array", KnowledgeUpdateServiceArray,
                                    persistent=True)
        query = rospy.ServiceProxy("/rosplan_knowledge_base/query_state", KnowledgeQueryService, persistent=True)

        def at(wp):
            return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="robot_at",
                                 values=[KeyValue(key="v", value="robot1"), KeyValue(key="wp", value=wp)])
        where = ["wp0"]

        def move():
            to = "wp2" if where[0] == "wp0" else "wp0"
            assert update([2, 0], [at(where[0]), at(to)]).success
            where[0] = to
        q = [at("wp0"), KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="connected",
                                      values=[KeyValue(key="from", value="wp3"), KeyValue(key="to", value="wp4")])]
        return {"update_array_per_s": rate(move, seconds), "query_state_per_s": rate(lambda: query(q), seconds)}
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "kb.json"))
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()
    dom = load_domain(DOMAIN)
    text = big_problem()
    prob = parse_problem(text, dom)
    kb = KnowledgeBase(dom, prob)
    g = ground_action(dom, prob, "goto_waypoint", ["robot1", "wp0", "wp7"])
    loops = 20000
    core_eval = timeit.timeit(lambda: g.holds("at_start", kb.state) and g.holds("over_all", kb.state),
                              number=loops) / loops * 1e6
    core_query = timeit.timeit(lambda: kb.query([Query(name="robot_at", values=[("v", "robot1"), ("wp", "wp0")])]),
                               number=loops) / loops * 1e6
    with tempfile.NamedTemporaryFile("w", suffix=".pddl", delete=False) as f:
        f.write(text)
    try:
        ros = ros_bench(f.name, args.seconds)
    finally:
        os.unlink(f.name)
    result = {"facts": len(prob.init.facts), "core_condition_eval_us": core_eval,
              "core_query_us": core_query, **ros}
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fo:
        json.dump(result, fo, indent=2)
    print("%-34s %12s" % ("knowledge base (10,000 facts)", "value"))
    for k, v in result.items():
        print("%-34s %12.1f" % (k, v))


if __name__ == "__main__":
    main()
