"""bench/fleet_live.py keeps one row per robots, host, requested real-time factor and hog count
(the overload mode's rows beside the idle ones), and its hogs are busy until stopped."""
import importlib.util
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
spec = importlib.util.spec_from_file_location("fleet_live", os.path.join(ROOT, "bench", "fleet_live.py"))
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


def test_rows_of_the_overload_mode_and_of_another_rate_are_kept_apart():
    idle = {"robots": 50, "robot_host": "fleet", "requested_rtf": 1.0, "hog": 0}
    hogged = dict(idle, hog=4, load_average=41.3)
    fast = dict(idle, requested_rtf=4.0)
    old = {"robots": 50, "robot_host": "fleet"}          # a row written before the two keys
    keys = {bench.row_key(r) for r in (idle, hogged, fast, old)}
    assert len(keys) == 3 and bench.row_key(old) == bench.row_key(idle)
    assert bench.host_label(idle) == "fleet"
    assert bench.host_label(hogged) == "fleet, 4 hogs (load 41)"
    assert bench.host_label(fast) == "fleet, rtf 4 requested"


def test_hogs_spin_until_stopped():
    hogs = bench.start_hogs(2)
    try:
        assert [h.poll() for h in hogs] == [None, None]
    finally:
        bench.stop_hogs(hogs)
    assert all(h.returncode is not None for h in hogs)


def test_the_acceptance_delay_runs_from_a_dispatch_to_its_first_enabled_feedback():
    # robot1's action 0 enabled 0.5 s after its dispatch (told twice: the first counts), its
    # action 1 after 3 s; robot2's action 2 never enabled (left out)
    probe = {"clock": [], "status": [],
             "dispatch": [(10.0, 1, 0, "goto_waypoint", "robot1"),
                          (10.1, 1, 2, "goto_waypoint", "robot2"),
                          (20.0, 1, 1, "goto_waypoint", "robot1")],
             "feedback": [(10.5, 1, 0, 1), (11.0, 1, 0, 1), (19.0, 1, 0, 2), (23.0, 1, 1, 1)]}
    out = bench.timing(probe)
    assert out["accept_delay_s"] == {"count": 2, "median": 3.0, "p95": 3.0, "max": 3.0}
    assert out["dispatch_latency_ms"]["count"] == 1
    assert out["dispatch_latency_ms"]["mean"] == 1000.0
    row = {"robots": 100, "robot_host": "fleet", "wall_s": 1.0, **out}
    assert "| 3.0 / 3.0 |" in bench.table([row])
