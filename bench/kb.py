"""make bench-kb: the knowledge base with 10,000 facts loaded.

Measures update_array and query_state calls per second through the ROS services (a private
roscore on a free port, the real rosplan_knowledge_base node), core condition evaluation in µs,
and removing 10,000 instances (each with a fact) in one update_array, in the core and through
the node, beside a baseline that makes one pass over the facts per removed instance.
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
from rosplan_multirobot.knowledge import KnowledgeBase, Query, Update  # noqa: E402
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
        from rosplan_knowledge_msgs.msg import KnowledgeItem
        from rosplan_knowledge_msgs.srv import KnowledgeQueryService, KnowledgeUpdateServiceArray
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
        result = {"update_array_per_s": rate(move, seconds), "query_state_per_s": rate(lambda: query(q), seconds)}
        result["ros_remove_10000_instances_s"] = ros_remove(update, REMOVED)
        return result
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


REMOVED = 10000


def removal_arrays(n):
    names = ["x%d" % i for i in range(n)]
    add = ([Update(op="add_knowledge", kind="instance", instance_name=x, instance_type="waypoint") for x in names]
           + [Update(op="add_knowledge", name="visited", values=[("", x)]) for x in names])
    remove = [Update(op="remove_knowledge", kind="instance", instance_name=x) for x in names]
    return add, remove


def core_remove(dom, prob, n):
    kb = KnowledgeBase(dom, prob)
    add, remove = removal_arrays(n)
    kb.apply_all(add)
    start = time.perf_counter()
    kb.apply_all(remove)
    return time.perf_counter() - start


def baseline_remove(dom, prob, n):
    """One pass over every fact, value and goal per removed instance (a copy each time)."""
    kb = KnowledgeBase(dom, prob)
    add, remove = removal_arrays(n)
    kb.apply_all(add)
    facts, fluents, instances = set(kb.current.facts), dict(kb.current.fluents), dict(kb.instances)
    start = time.perf_counter()
    for u in remove:
        doomed = {u.instance_name}
        instances = {o: t for o, t in instances.items() if o not in doomed}
        facts = {f for f in facts if doomed.isdisjoint(f[1:])}
        fluents = {k: v for k, v in fluents.items() if doomed.isdisjoint(k[1:])}
    return time.perf_counter() - start


def ros_remove(update, n):
    from diagnostic_msgs.msg import KeyValue
    from rosplan_knowledge_msgs.msg import KnowledgeItem
    names = ["x%d" % i for i in range(n)]
    add = ([KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_type="waypoint", instance_name=x)
            for x in names]
           + [KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="visited",
                            values=[KeyValue(key="wp", value=x)]) for x in names])
    assert update([0] * len(add), add).success
    remove = [KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_name=x) for x in names]
    start = time.perf_counter()
    assert update([2] * len(remove), remove).success
    return time.perf_counter() - start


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
    core_eval = timeit.timeit(lambda: g.holds("at_start", kb.current) and g.holds("over_all", kb.current),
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
              "core_query_us": core_query,
              "core_remove_10000_instances_s": core_remove(dom, prob, REMOVED),
              "baseline_pass_per_removal_10000_s": baseline_remove(dom, prob, REMOVED), **ros}
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fo:
        json.dump(result, fo, indent=2)
    print("%-38s %12s" % ("knowledge base (10,000 facts)", "value"))
    for k, v in result.items():
        print("%-38s %12.3f" % (k, v))


if __name__ == "__main__":
    main()
