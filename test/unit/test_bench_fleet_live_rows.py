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
