"""NextDispatchLatency: a robot's success paired with the dispatch of its next action, in either
order, and the log line bench/fleet_live.py reads back."""
import importlib.util
import os

from test_dispatch_multirobot_order import DOMAIN, FLEET, FLEET_PLAN

from rosplan_multirobot.dispatch import make_items
from rosplan_multirobot.dispatch.latency import NextDispatchLatency
from rosplan_multirobot.pddl import ground_action, parse_problem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def fleet_latency():
    problem = parse_problem(FLEET, DOMAIN)
    return NextDispatchLatency(make_items(DOMAIN, problem, FLEET_PLAN, ground_action))


def test_pairs_each_robot_s_success_with_its_own_next_dispatch():
    latency = fleet_latency()
    assert latency.next_of == {0: 2, 1: 3}      # r1: 0 then 2, r2: 1 then 3
    for action_id in (0, 1):
        latency.dispatch(action_id, 0.0)
    assert latency.seconds == []                # first actions follow no success
    latency.success(1, 8.0)
    latency.dispatch(3, 8.004)                  # r2's next, 4 ms after its success
    latency.success(0, 9.0)                     # r1's success; its next is not out yet
    assert latency.text() is not None and len(latency.seconds) == 1
    latency.dispatch(2, 9.010)
    assert [round(s, 3) for s in latency.seconds] == [0.004, 0.010]


def test_a_next_action_dispatched_before_the_success_arrives_counts_negative_once():
    latency = fleet_latency()
    latency.dispatch(0, 0.0)
    latency.dispatch(2, 9.0)                    # the knowledge base showed r1 at s1 first
    latency.success(0, 9.03)
    latency.success(0, 9.5)                     # a duplicate success changes nothing
    latency.dispatch(2, 9.6)                    # nor a duplicate dispatch
    assert [round(s, 3) for s in latency.seconds] == [-0.03]
    assert "(1 dispatched before the success arrived)" in latency.text()


def test_the_fleet_live_bench_reads_the_line_back(tmp_path):
    latency = fleet_latency()
    latency.success(0, 1.0)
    latency.dispatch(2, 1.02)
    latency.dispatch(3, 2.0)
    latency.success(1, 2.01)
    log = tmp_path / "rosplan_plan_dispatcher-8.log"
    log.write_text("[rosout][INFO] 2026-12-25 05:43:29,094: plan 1: %s\n" % latency.text())
    spec = importlib.util.spec_from_file_location("fleet_live", os.path.join(ROOT, "bench", "fleet_live.py"))
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.dispatcher_latency(str(tmp_path)) == {
        "count": 2, "mean": 5.0, "p95": 20.0, "max": 20.0, "before_success": 1}
