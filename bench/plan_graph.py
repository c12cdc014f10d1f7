"""make bench-plan_graph: plan-graph build time and edges against plan size, beside the pairwise
baseline. With a built workspace each parse includes building and serialising the two plan
messages, as the parsing interface does (the ROS layer's part, given to the pure bench here)."""
import os
import sys
from io import BytesIO

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:
    import rosplan_multirobot.bench  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))
from rosplan_multirobot.bench.plan_graph import main  # noqa: E402


def message_writer():
    """(domain, steps, graph) -> None building and serialising CompletePlan and EsterelPlan;
    None without a built workspace (no generated messages)."""
    try:
        from rosplan_multirobot.ros.convert.plan_conversion import complete_plan, esterel_plan
    except ImportError:
        return None

    def write(domain, steps, graph):
        for message in (complete_plan(domain, steps, 1), esterel_plan(domain, graph, 1)):
            message.serialize(BytesIO())
    return write


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:], message_writer(), [sys.executable, os.path.abspath(__file__)]))
