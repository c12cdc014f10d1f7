"""ROSPlan's node types, run by this project's nodes: the executables of the rosplan_knowledge_base
and rosplan_planning_system packages (upstream/) are thin wrappers that call run_as(<their own
name>), which replaces the process by the project's node (scripts/<node>) with the parameters
that make it behave as that upstream node, so a launch file written for ROSPlan
(`pkg="rosplan_planning_system" type="pddl_esterel_plan_dispatcher"`) starts this project's
dispatcher in its plan-graph mode.

A mode parameter is given on the command line (`_dispatch_mode:=graph`), which wins over a
<param> of the same name: the executable is the mode, as upstream's are. Every other parameter
of the launch file reaches the project's node unchanged.

Upstream node types not listed (panda, rddlsim, chimp, pprp, upm and online planner interfaces:
HTN, RDDL, hierarchical, probabilistic and online planning) have no wrapper; roslaunch then names
the missing type.
"""
import os
import pathlib
import sys
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

PROJECT = "rosplan_multirobot"


@dataclass(frozen=True)
class UpstreamNode:
    package: str                                  # ROSPlan's package of the node type
    node: str                                     # this project's scripts/<node> that runs it
    params: Tuple[Tuple[str, str], ...] = field(default=())   # private params fixed by the type
    note: str = ""                                # how it differs from upstream's, for the docs


def _planner(note: str = "") -> UpstreamNode:
    # one planner interface runs any planner: ~planner_command names it, the plan format is read
    # from the output (~plan_format auto), so every upstream interface name is the same node
    return UpstreamNode("rosplan_planning_system", "rosplan_planner_interface", (), note)


# upstream's dispatchers latch action_dispatch; this project's interfaces ignore the replay
LATCHED = ("latch_action_dispatch", "true")

NODE_TYPES: Dict[str, UpstreamNode] = {
    "knowledgeBase": UpstreamNode("rosplan_knowledge_base", "rosplan_knowledge_base"),
    "problemInterface": UpstreamNode("rosplan_planning_system", "rosplan_problem_interface"),
    "popf_planner_interface": _planner(),
    "lpg_planner_interface": _planner(),
    "ff_planner_interface": _planner(),
    "metricff_planner_interface": _planner(),
    "fd_planner_interface": _planner(),
    "tfd_planner_interface": _planner(),
    "smt_planner_interface": _planner(),
    # both parsers are one node: ~plan_topic carries the type upstream's parser of that name
    # publishes there (CompletePlan / EsterelPlan); the EsterelPlan is on ~plan_graph too
    "pddl_simple_plan_parser": UpstreamNode("rosplan_planning_system", "rosplan_parsing_interface"),
    "pddl_esterel_plan_parser": UpstreamNode(
        "rosplan_planning_system", "rosplan_parsing_interface", (("plan_topic_type", "esterel"),),
        "~plan_topic carries the EsterelPlan as master's parser builds it (no CompletePlan is "
        "published); ~plan_graph carries this project's graph of the plan"),
    # upstream's simple dispatcher sends one action at a time, each when the previous one
    # completed, whatever its planned start time
    "pddl_simple_plan_dispatcher": UpstreamNode(
        "rosplan_planning_system", "rosplan_plan_dispatcher",
        (("dispatch_mode", "sequential_on_completion"), LATCHED)),
    # upstream's esterel dispatcher takes the EsterelPlan on its plan topic (the actions of its
    # start nodes; their order is this project's graph of them)
    "pddl_esterel_plan_dispatcher": UpstreamNode(
        "rosplan_planning_system", "rosplan_plan_dispatcher",
        (("dispatch_mode", "graph"), ("plan_topic_type", "esterel"), LATCHED)),
    # upstream's simulated action interface: every dispatch of its action, whatever the robot
    "simulatedAction": UpstreamNode("rosplan_planning_system", "upstream_simulated_action"),
    "online_plan_dispatcher": UpstreamNode(
        "rosplan_planning_system", "rosplan_plan_dispatcher", (("dispatch_mode", "sequential_on_completion"), LATCHED),
        "dispatches a whole plan one action at a time; no online planner feeds it actions"),
}


def command_line(upstream_type: str, script: str, argv: Sequence[str]) -> List[str]:
    """The argv that runs `script` (the project's node) as `upstream_type`, with argv's own
    arguments (remappings, __name, __log) before the type's fixed params."""
    spec = NODE_TYPES[upstream_type]
    return [sys.executable, script, *argv[1:], *("_%s:=%s" % (k, v) for k, v in spec.params)]


def project_script(node: str) -> str:
    """The path of this project's node executable: scripts/<node> of the rosplan_multirobot
    package (an install space's copy when there is no source tree). OSError naming the node."""
    # in a source tree the package root is an ancestor of this module: found without importing
    # roslib and crawling the package path (a quarter of the wrapper's start-up cost)
    for parent in pathlib.Path(__file__).resolve().parents:
        manifest = parent / "package.xml"
        if manifest.is_file():
            script = parent / "scripts" / node
            if "<name>%s</name>" % PROJECT in manifest.read_text(errors="replace") and \
                    script.is_file() and os.access(script, os.X_OK):
                return str(script)
            break
    import roslib.packages
    import rospkg
    try:
        found = roslib.packages.find_node(PROJECT, node)
    except rospkg.ResourceNotFound as e:
        raise OSError("package %s not found (is its workspace sourced?): %s" % (PROJECT, e)) from e
    # the source script, not catkin's devel relay: the relay only execs the same file again
    scripts = [p for p in found if os.path.basename(os.path.dirname(p)) == "scripts"]
    candidates: List[str] = scripts or list(found)
    if not candidates:
        raise OSError("package %s has no node %s" % (PROJECT, node))
    return candidates[0]


def run_as(upstream_type: str, argv: Optional[Sequence[str]] = None) -> None:
    """Replace this process by the project's node for `upstream_type` (never returns); exit
    status 1 with the reason when the type or the node is unknown."""
    argv = list(sys.argv if argv is None else argv)
    spec = NODE_TYPES.get(upstream_type)
    if spec is None:
        sys.exit("%s: not a ROSPlan node type this project runs (known: %s)"
                 % (upstream_type, ", ".join(sorted(NODE_TYPES))))
    try:
        script = project_script(spec.node)
    except OSError as e:
        sys.exit("%s: %s" % (upstream_type, e))
    command = command_line(upstream_type, script, argv)
    os.execv(command[0], command)
