"""make bench-plan_graph: plan-graph build time and edges against plan size, beside the pairwise baseline."""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:
    import rosplan_multirobot.bench  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))
from rosplan_multirobot.bench.plan_graph import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
