"""Task planning: run a temporal planner, read its plan, validate it, build its partial order."""
from .commands import (
                       DEFAULT_COMMAND,
                       TEMPLATES,
                       PlannerCommandError,
                       build_argv,
                       lpg_binary,
                       planner_names,
                       resolve_template,
)
from .graph import (
                       ACTION_END,
                       ACTION_START,
                       CONDITION,
                       INTERFERENCE,
                       PLAN_START,
                       PLAN_START_ID,
                       START_END,
                       PlanEdge,
                       PlanGraph,
                       PlanNode,
                       build_plan_graph,
                       end_node_id,
                       start_node_id,
)
from .planner import EMPTY_PLAN_OUTPUT, PlanningResult, plan_problem
from .readers import (
                       FORMATS,
                       PlanLine,
                       PlanReadError,
                       read_kairos_output,
                       read_lpg_output,
                       read_plan_output,
                       read_popf_output,
)
from .runner import PlannerRun, run_planner
from .steps import makespan, read_plan_steps, to_plan_steps

__all__ = [
    "DEFAULT_COMMAND", "TEMPLATES", "PlannerCommandError", "build_argv", "lpg_binary",
    "planner_names", "resolve_template", "ACTION_END", "ACTION_START", "CONDITION", "INTERFERENCE", "PLAN_START",
    "PLAN_START_ID", "START_END", "PlanEdge", "PlanGraph", "PlanNode", "build_plan_graph",
    "end_node_id", "start_node_id", "EMPTY_PLAN_OUTPUT", "PlanningResult", "plan_problem", "FORMATS", "PlanLine",
    "PlanReadError", "read_kairos_output", "read_lpg_output", "read_plan_output",
    "read_popf_output", "PlannerRun", "run_planner", "makespan", "read_plan_steps", "to_plan_steps",
]
