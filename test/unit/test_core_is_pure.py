"""The core stays pure: no module outside rosplan_multirobot/ros/ imports ROS (rospy, rosgraph,
message packages, ...) or the ros/ layer, at the top of the file or inside a function."""
import ast
from pathlib import Path
from typing import Iterator, Set, Tuple

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "rosplan_multirobot"

# Top-level modules that need a ROS installation or a running master.
ROS_MODULES = {
    "rospy", "rosgraph", "roslib", "rosbag", "genpy", "actionlib", "actionlib_msgs", "rostopic",
    "rosservice", "rosnode", "roslaunch", "rosparam", "rosmsg", "tf", "tf2_ros", "message_filters",
}
# This package's ROS parts: the node layer and the generated messages, services and actions.
ROS_SUBPACKAGES = {"ros", "msg", "srv", "action"}

# Known leaks still to move into ros/ (files relative to the package). The list may only shrink:
# a ROS import in any other core module fails the test.
KNOWN_LEAKS: Set[str] = set()


def imported_modules(tree: ast.AST, package: Tuple[str, ...]) -> Iterator[str]:
    """Every module an import statement anywhere in tree names (relative imports resolved)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                yield ".".join(base + ((node.module,) if node.module else ()))
            else:
                yield node.module or ""


def ros_dependency(module: str) -> str:
    """The ROS part module belongs to ('' if none): 'rospy', 'rosplan_multirobot.ros', a *_msgs."""
    parts = module.split(".")
    if parts[0] in ROS_MODULES or parts[0].endswith(("_msgs", "_srvs")):
        return parts[0]
    if parts[0] == "rosplan_multirobot" and len(parts) > 1 and parts[1] in ROS_SUBPACKAGES:
        return ".".join(parts[:2])
    return ""


def ros_imports(path: Path) -> Set[str]:
    rel = path.relative_to(PACKAGE.parent)
    package = tuple(rel.parent.parts)    # what '.' names, for a package's __init__ too
    tree = ast.parse(path.read_text(), str(path))
    return {dep for m in imported_modules(tree, package) if (dep := ros_dependency(m))}


def core_files() -> Iterator[Path]:
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.relative_to(PACKAGE).parts[0] not in ROS_SUBPACKAGES:
            yield path


def test_the_check_sees_ros_imports() -> None:
    tree = ast.parse("def f():\n    import rospy\n    from rosplan_multirobot.msg import X\n"
                     "from ..ros.knowledge_base import fact_item\nfrom std_msgs.msg import String\n")
    deps = {ros_dependency(m) for m in imported_modules(tree, ("rosplan_multirobot", "dispatch"))}
    assert deps == {"rospy", "rosplan_multirobot.msg", "rosplan_multirobot.ros", "std_msgs"}
    tree = ast.parse("import math\nfrom ..pddl import State\nfrom .plan import robot_of\n")
    assert {ros_dependency(m) for m in imported_modules(tree, ("rosplan_multirobot", "dispatch"))} == {""}


def test_no_ros_import_outside_the_ros_layer() -> None:
    files = list(core_files())
    assert len(files) > 50    # the walk found the package
    leaks = {}
    for path in files:
        rel = str(path.relative_to(PACKAGE))
        found = ros_imports(path)
        if found and rel not in KNOWN_LEAKS:
            leaks[rel] = sorted(found)
    assert leaks == {}, "ROS imported outside rosplan_multirobot/ros/: %s" % leaks
