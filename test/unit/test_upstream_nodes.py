"""ROSPlan's node types and launch files (upstream/rosplan_knowledge_base,
upstream/rosplan_planning_system) run this project's nodes: every wrapper is in the table of
rosplan_multirobot.ros.adapters.upstream_nodes and names itself, every node it runs exists in scripts/,
the launch files declare master's arguments and start only node types that exist."""
import os
import re
import sys
import xml.etree.ElementTree as ET

import pytest

from rosplan_multirobot.ros.adapters.upstream_nodes import NODE_TYPES, command_line, run_as

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
UPSTREAM = os.path.join(ROOT, "upstream")
NODE_PACKAGES = ("rosplan_knowledge_base", "rosplan_planning_system")

# ROSPlan master's launch files (rosplan_knowledge_base/launch, rosplan_planning_system/launch):
# file -> the arguments it declares
MASTER_ARGS = {
    "rosplan_knowledge_base/launch/rosplan_knowledge_base.launch": {"domain_path", "use_unknowns", "kb_rate"},
    "rosplan_planning_system/launch/interfaced_planning_system.launch": {
        "domain_path", "problem_path", "autom_gen_problem_path", "data_path", "use_problem_topic",
        "planner_command", "planner_interface"},
    "rosplan_planning_system/launch/includes/problem_interface.launch": {
        "node_name", "knowledge_base", "domain_path", "problem_path", "problem_topic", "planning_language"},
    "rosplan_planning_system/launch/includes/planner_interface.launch": {
        "node_name", "use_problem_topic", "problem_topic", "planner_topic", "domain_path", "problem_path",
        "data_path", "planner_command", "planner_interface"},
    "rosplan_planning_system/launch/includes/parsing_interface.launch": {
        "node_name", "knowledge_base", "epsilon_time", "planner_topic", "plan_topic"},
    "rosplan_planning_system/launch/includes/dispatch_interface.launch": {
        "node_name", "knowledge_base", "plan_topic", "action_dispatch_topic", "action_feedback_topic",
        "display_edge_type", "timeout_actions", "action_timeout_fraction"},
    "rosplan_planning_system/launch/includes/simulated_action.launch": {
        "pddl_action_name", "action_duration", "action_duration_stddev", "action_probability",
        "knowledge_base", "action_dispatch_topic", "action_feedback_topic"},
}
# node types master's launch files and tests start (besides the chimp planner interface)
MASTER_LAUNCHED = {"knowledgeBase", "problemInterface", "popf_planner_interface",
                   "pddl_esterel_plan_parser", "pddl_esterel_plan_dispatcher", "simulatedAction"}


def wrappers():
    return {(pkg, name) for pkg in NODE_PACKAGES
            for name in os.listdir(os.path.join(UPSTREAM, pkg, "scripts"))}


def test_every_wrapper_is_in_the_table_and_runs_itself():
    assert wrappers() == {(spec.package, t) for t, spec in NODE_TYPES.items()}
    for pkg, name in wrappers():
        path = os.path.join(UPSTREAM, pkg, "scripts", name)
        assert os.access(path, os.X_OK), path
        with open(path) as f:
            calls = re.findall(r'run_as\("([^"]+)"\)', f.read())
        assert calls == [name], path


@pytest.mark.parametrize("upstream_type", sorted(NODE_TYPES))
def test_every_type_runs_a_node_of_this_project(upstream_type):
    assert os.access(os.path.join(ROOT, "scripts", NODE_TYPES[upstream_type].node), os.X_OK)


def test_the_types_master_launches_are_all_served():
    assert MASTER_LAUNCHED <= set(NODE_TYPES)


def test_the_mode_is_appended_after_the_launchers_arguments():
    argv = command_line("pddl_esterel_plan_dispatcher", "/x/scripts/rosplan_plan_dispatcher",
                        ["wrapper", "__name:=rosplan_plan_dispatcher", "__log:=/tmp/l.log"])
    assert argv[1:] == ["/x/scripts/rosplan_plan_dispatcher", "__name:=rosplan_plan_dispatcher",
                        "__log:=/tmp/l.log", "_dispatch_mode:=graph", "_plan_topic_type:=esterel",
                        "_latch_action_dispatch:=true"]
    # upstream's esterel parser publishes the EsterelPlan on its plan topic, its simple one a CompletePlan
    assert command_line("pddl_esterel_plan_parser", "p", ["w"])[-1] == "_plan_topic_type:=esterel"
    assert command_line("pddl_simple_plan_parser", "p", ["w"]) == [sys.executable, "p"]
    assert command_line("pddl_simple_plan_dispatcher", "d", ["w"])[-2:] == [
        "_dispatch_mode:=sequential_on_completion", "_latch_action_dispatch:=true"]
    # every upstream dispatcher latches action_dispatch, as upstream's do
    assert all("_latch_action_dispatch:=true" in command_line(t, "d", ["w"])
               for t in ("pddl_simple_plan_dispatcher", "pddl_esterel_plan_dispatcher", "online_plan_dispatcher"))
    assert command_line("knowledgeBase", "kb", ["w", "a"])[1:] == ["kb", "a"]


def test_an_unknown_type_exits_naming_it():
    with pytest.raises(SystemExit) as e:
        run_as("rddlsim_planner_interface", ["w"])
    assert "rddlsim_planner_interface: not a ROSPlan node type" in str(e.value)


@pytest.mark.parametrize("launch", sorted(MASTER_ARGS))
def test_the_launch_files_declare_masters_arguments_and_start_known_types(launch):
    root = ET.parse(os.path.join(UPSTREAM, launch)).getroot()
    declared = {a.get("name") for a in root.iter("arg")}
    assert MASTER_ARGS[launch] <= declared, "%s lacks %s" % (launch, sorted(MASTER_ARGS[launch] - declared))
    defaults = {a.get("name"): a.get("default", "") for a in root.iter("arg")}
    for node in root.iter("node"):
        kind = re.sub(r"\$\(arg (\w+)\)", lambda m: defaults[m.group(1)], node.get("type"))
        assert node.get("pkg") in NODE_PACKAGES and kind in NODE_TYPES, (launch, node.get("type"))
        assert NODE_TYPES[kind].package == node.get("pkg"), (launch, kind)
    for include in root.iter("include"):
        target = include.get("file").replace("$(find rosplan_planning_system)/", "rosplan_planning_system/")
        assert target in MASTER_ARGS, (launch, target)
        passed = {a.get("name") for a in include.iter("arg")}
        target_args = {a.get("name") for a in ET.parse(os.path.join(UPSTREAM, target)).getroot().iter("arg")}
        assert passed <= target_args, (launch, target, sorted(passed - target_args))


def test_every_launch_file_of_the_node_packages_is_checked():
    found = {os.path.relpath(os.path.join(d, f), UPSTREAM)
             for pkg in NODE_PACKAGES for d, _, fs in os.walk(os.path.join(UPSTREAM, pkg, "launch"))
             for f in fs if f.endswith(".launch")}
    assert found == set(MASTER_ARGS)


def test_the_project_node_is_found_in_the_source_tree_without_the_package_crawl(monkeypatch):
    # the wrapper's fast path: scripts/<node> beside this package's package.xml, no roslib
    import builtins
    real_import = builtins.__import__

    def no_roslib(name, *args, **kwargs):
        if name.startswith("roslib") or name.startswith("rospkg"):
            raise AssertionError("the package path was crawled")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_roslib)
    from rosplan_multirobot.ros.adapters.upstream_nodes import project_script
    assert project_script("rosplan_knowledge_base") == os.path.join(ROOT, "scripts", "rosplan_knowledge_base")
