"""Fleet benchmark on generated warehouses (issue 26): bench/fleet.py with
`--worlds generated:20 --sizes 16,32 --stopped 0,2` on both backends -- 20 unseen warehouses
(scenario/warehouses.py, seeds 0..19) x 16 and 32 robots x grid and roadmap x without and with
two drives stopped half-way. Its own target (make bench-fleet-generated, build/bench/
fleet_generated.json and .md) because the 160 missions take far longer than make bench-fleet;
any option of bench/fleet.py given after these overrides them
(make bench-fleet-generated BENCH_ARGS="--worlds generated:2 --sizes 16").
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import fleet  # noqa: E402

DEFAULTS = ["--worlds", "generated:20", "--sizes", "16,32", "--stopped", "0,2",
            "--backends", "grid,roadmap"]

if __name__ == "__main__":
    sys.argv[1:] = DEFAULTS + sys.argv[1:]
    fleet.main()
