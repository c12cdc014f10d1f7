"""The layers of rosplan_multirobot, read from its import statements alone (ast, nothing imported):

- no cycle between modules;
- no cycle between packages: the top-level subpackages (actions, dispatch, nav, scenario, ...) and
  top-level modules (world, angles, ...), an arrow from one to another for every import from a
  module of the one of a module of the other; a package that imports one above it closes a cycle;
- the core is pure: no module outside ros/ imports ROS (rospy, rosgraph, message packages, ...)
  or the ros/ layer.

Every import statement counts: at the top of a module, inside a function, under
`if TYPE_CHECKING:`. An import moved into a function still makes the two modules depend on each
other; it only hides the cycle from Python until the function runs. Relative imports are
resolved. Importing a.b.c also runs a/__init__.py and a/b/__init__.py, so it is an arrow to those
packages too, unless the importer is inside them (then they are already being imported).
"""
import ast
from itertools import pairwise
from pathlib import Path
from typing import Dict, Iterable, Iterator, List, Mapping, Optional, Set, Tuple

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "rosplan_multirobot"
ROOT = PACKAGE.name

# Top-level modules that need a ROS installation or a running master.
ROS_MODULES = {
    "rospy", "rosgraph", "roslib", "rosbag", "genpy", "actionlib", "actionlib_msgs", "rostopic",
    "rosservice", "rosnode", "roslaunch", "rosparam", "rosmsg", "tf", "tf2_ros", "message_filters",
}
# This package's ROS parts: the node layer and the generated messages, services and actions.
ROS_SUBPACKAGES = {"ros", "msg", "srv", "action"}

Graph = Dict[str, Dict[str, int]]     # module -> {module it imports: line of the first import}


def module_name(path: Path, package_dir: Path = PACKAGE) -> str:
    parts = path.relative_to(package_dir.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


Imported = Tuple[str, str, int]    # (module, name imported from it or '', line)


def imported_modules(tree: ast.AST, package: Tuple[str, ...]) -> Iterator[Imported]:
    """Every import anywhere in tree: `import m` as (m, '', line), `from m import n` as
    (m, n, line) (n may be a module of m or a name in it); relative imports resolved against
    package (what '.' names)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, "", node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ((node.module,) if node.module else ()))
            else:
                base = node.module or ""
            for alias in node.names:
                yield base, alias.name, node.lineno


def parse(path: Path, package_dir: Path = PACKAGE) -> Tuple[str, List[Imported]]:
    """The module's name and what it imports."""
    name = module_name(path, package_dir)
    package = tuple(path.relative_to(package_dir.parent).parent.parts)   # '.' of a package's __init__ too
    return name, list(imported_modules(ast.parse(path.read_text(), str(path)), package))


def _ancestors(module: str) -> Iterator[str]:
    parts = module.split(".")
    for i in range(1, len(parts)):
        yield ".".join(parts[:i])


def import_graph(package_dir: Path = PACKAGE) -> Graph:
    """Module -> the package's modules it imports (see the module docstring for what counts)."""
    parsed = dict(parse(p, package_dir) for p in sorted(package_dir.rglob("*.py")))
    graph: Graph = {}
    for name, imports in parsed.items():
        out = graph.setdefault(name, {})
        own = set(_ancestors(name))     # being imported already while name runs
        for module, imported, line in imports:
            target = "%s.%s" % (module, imported) if imported else module
            if imported and target not in parsed:
                target = module         # a name defined in module (its own package's __init__ too)
                if target != name and target in parsed:
                    out.setdefault(target, line)
            for dep in [target] + list(_ancestors(target)):
                if dep in parsed and dep != name and dep not in own:
                    out.setdefault(dep, line)
    return graph


def package_of(module: str) -> str:
    """The top-level subpackage or module of the package that module belongs to."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def package_graph(graph: Graph) -> Dict[str, Dict[str, Tuple[str, str, int]]]:
    """Package -> {package it imports: (importing module, imported module, line), the first seen}."""
    out: Dict[str, Dict[str, Tuple[str, str, int]]] = {}
    for module in sorted(graph):
        edges = out.setdefault(package_of(module), {})
        # the module itself rather than the packages around it (importing a.b.c is an arrow to a too)
        for target, line in sorted(graph[module].items(), key=lambda kv: (-kv[0].count("."), kv[0])):
            if package_of(target) != package_of(module):
                edges.setdefault(package_of(target), (module, target, line))
    return out


def cycles(graph: Mapping[str, Mapping[str, object]]) -> List[List[str]]:
    """One cycle (a, b, ..., a) through each strongly connected component of more than one node
    (Tarjan's algorithm, iterative), as a list of nodes ending where it starts."""
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on_stack: Set[str] = set()
    found: List[List[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, successors = work[-1]
            nxt = next(successors, None)
            if nxt is not None:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph.get(nxt, ())))))
                elif nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.add(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(_cycle_in(graph, component))
    return found


def _cycle_in(graph: Mapping[str, Mapping[str, object]], component: Set[str]) -> List[str]:
    """A shortest cycle through the component's first node, by breadth-first search inside it."""
    start = min(component)
    came_from: Dict[str, Optional[str]] = {start: None}
    frontier = [start]
    while frontier:
        following = []
        for node in frontier:
            for nxt in sorted(graph.get(node, ())):
                if nxt == start:
                    path = [node]
                    while path[-1] != start:
                        previous = came_from[path[-1]]
                        assert previous is not None
                        path.append(previous)
                    return [*reversed(path), start]
                if nxt in component and nxt not in came_from:
                    came_from[nxt] = node
                    following.append(nxt)
        frontier = following
    raise AssertionError("no cycle in strongly connected component %s" % sorted(component))


def module_cycle_text(graph: Graph, cycle: List[str]) -> str:
    steps = ["%s (line %d) -> %s" % (a, graph[a][b], b) for a, b in pairwise(cycle)]
    return "; ".join(steps)


def package_cycle_text(packages: Dict[str, Dict[str, Tuple[str, str, int]]], cycle: List[str]) -> str:
    steps = []
    for a, b in pairwise(cycle):
        module, target, line = packages[a][b]
        steps.append("%s -> %s (%s line %d imports %s)" % (a, b, module, line, target))
    return "; ".join(steps)


def ros_dependency(module: str) -> str:
    """The ROS part module belongs to ('' if none): 'rospy', 'rosplan_multirobot.ros', a *_msgs."""
    parts = module.split(".")
    if parts[0] in ROS_MODULES or parts[0].endswith(("_msgs", "_srvs")):
        return parts[0]
    if parts[0] == ROOT and len(parts) > 1 and parts[1] in ROS_SUBPACKAGES:
        return ".".join(parts[:2])
    return ""


def ros_dependencies(imports: Iterable[Imported]) -> Iterator[str]:
    """The ROS parts imports reach: `from rosplan_multirobot import ros` reaches ros/ too."""
    for module, name, _ in imports:
        for dep in (ros_dependency(module), ros_dependency("%s.%s" % (module, name)) if name else ""):
            if dep:
                yield dep


def test_the_walk_resolves_imports_anywhere_in_a_module() -> None:
    tree = ast.parse("import math\nfrom ..pddl import State\nfrom . import plan as p\n"
                     "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .modes import Policy\n"
                     "def f():\n    from ..world import World\n")
    found = {(module, name) for module, name, _ in imported_modules(tree, (ROOT, "dispatch"))}
    assert {("math", ""), ("rosplan_multirobot.pddl", "State"), ("rosplan_multirobot.dispatch", "plan"),
            ("rosplan_multirobot.dispatch.modes", "Policy"), ("rosplan_multirobot.world", "World")} <= found


def test_the_check_names_a_cycle_it_finds() -> None:
    graph = {"a": {"b": 3}, "b": {"c": 7}, "c": {"a": 1, "d": 2}, "d": {}, "e": {"e": 1, "a": 4}}
    assert cycles(graph) == [["a", "b", "c", "a"]]
    assert module_cycle_text(graph, ["a", "b", "c", "a"]) == \
        "a (line 3) -> b; b (line 7) -> c; c (line 1) -> a"
    assert cycles({"a": {"b": 1}, "b": {"c": 1}, "c": {}}) == []
    modules = {"p.x.m": {"p.y.n": 5}, "p.y.n": {"p.x": 9}, "p.x": {}}
    assert package_graph(modules) == {"x": {"y": ("p.x.m", "p.y.n", 5)}, "y": {"x": ("p.y.n", "p.x", 9)}}


def test_the_graph_sees_the_package() -> None:
    graph = import_graph()
    assert len(graph) > 100     # the walk found the modules
    # a relative import, an import inside a function and a package's __init__ all count
    assert "rosplan_multirobot.dispatch.plan" in graph["rosplan_multirobot.dispatch.modes"]
    assert "rosplan_multirobot.sim" in graph["rosplan_multirobot.bench.trajectory_drive"]
    assert "rosplan_multirobot.nav.roadmap" in graph["rosplan_multirobot.bench.trajectory_drive"]
    assert "rosplan_multirobot.nav" in graph["rosplan_multirobot.bench.trajectory_drive"]


def test_no_cycle_between_modules() -> None:
    graph = import_graph()
    found = [module_cycle_text(graph, c) for c in cycles(graph)]
    assert found == [], "import cycles between modules (move the shared part down):\n  " + "\n  ".join(found)


def test_no_cycle_between_packages() -> None:
    packages = package_graph(import_graph())
    found = [package_cycle_text(packages, c) for c in cycles(packages)]
    assert found == [], ("import cycles between packages of %s (an arrow runs up; move the shared "
                         "part down):\n  " % ROOT) + "\n  ".join(found)


def test_the_check_sees_ros_imports() -> None:
    tree = ast.parse("def f():\n    import rospy\n    from rosplan_multirobot.msg import X\n"
                     "from ..ros.knowledge_base import fact_item\nfrom std_msgs.msg import String\n"
                     "from .. import ros\n")
    deps = set(ros_dependencies(imported_modules(tree, (ROOT, "dispatch"))))
    assert deps == {"rospy", "rosplan_multirobot.msg", "rosplan_multirobot.ros", "std_msgs"}
    tree = ast.parse("import math\nfrom ..pddl import State\nfrom .plan import robot_of\n")
    assert set(ros_dependencies(imported_modules(tree, (ROOT, "dispatch")))) == set()


def test_no_ros_import_outside_the_ros_layer() -> None:
    leaks = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.relative_to(PACKAGE).parts[0] in ROS_SUBPACKAGES:
            continue
        name, imports = parse(path)
        found = sorted(set(ros_dependencies(imports)))
        if found:
            leaks[name] = found
    assert leaks == {}, "ROS imported outside %s/ros/: %s" % (ROOT, leaks)


# The ROS layer, bottom up: conversions between messages and core types, the adapters nodes
# share (knowledge-base client, node context, liveness, publishers), the executables.
ROS_LAYERS = ("convert", "adapters", "nodes")
ROS_PACKAGE = "%s.ros" % ROOT
# A node module is read params, build the core, wire topics and services: past this many lines
# it carries policy that belongs in the core.
NODE_LINES = 250
# Node modules not yet under NODE_LINES (lines today): each may only shrink.
NODE_LINES_PENDING: Dict[str, int] = {}


def ros_layer(module: str) -> Optional[str]:
    """convert, adapters or nodes for a module of ros/ (None outside them, or ros/__init__)."""
    parts = module.split(".")
    if parts[:2] != [ROOT, "ros"] or len(parts) < 3:
        return None
    return parts[2] if parts[2] in ROS_LAYERS else ""


def test_the_ros_layer_is_three_packages() -> None:
    ros = PACKAGE / "ros"
    loose = sorted(p.name for p in ros.glob("*.py") if p.name != "__init__.py")
    assert loose == [], "modules of ros/ outside nodes/, convert/, adapters/: %s" % loose
    subpackages = sorted(p.name for p in ros.iterdir() if p.is_dir() and p.name != "__pycache__")
    assert subpackages == sorted(ROS_LAYERS)


def test_ros_layers_import_only_downwards() -> None:
    graph = import_graph()
    upward = []
    for module, targets in sorted(graph.items()):
        layer = ros_layer(module)
        if not layer:
            continue
        for target, line in sorted(targets.items()):
            other = ros_layer(target)
            if other and ROS_LAYERS.index(other) > ROS_LAYERS.index(layer):
                upward.append("%s (line %d) imports %s" % (module, line, target))
    assert upward == [], "ros/ imports up its layers (%s):\n  %s" % (" < ".join(ROS_LAYERS),
                                                                      "\n  ".join(upward))


def defines_a_node(tree: ast.AST) -> List[str]:
    """What in the module makes it a node: a call of init_node, a top-level main()."""
    found = ["init_node (line %d)" % n.lineno for n in ast.walk(tree) if isinstance(n, ast.Call)
             and (getattr(n.func, "attr", None) or getattr(n.func, "id", None)) == "init_node"]
    if isinstance(tree, ast.Module):
        found += ["main (line %d)" % n.lineno for n in tree.body
                  if isinstance(n, ast.FunctionDef) and n.name == "main"]
    return found


def test_the_check_sees_a_node_definition() -> None:
    assert defines_a_node(ast.parse("import rospy\ndef main():\n    rospy.init_node('x')\n")) == \
        ["init_node (line 3)", "main (line 2)"]
    assert defines_a_node(ast.parse("from rospy import init_node\ninit_node('x')\n")) == \
        ["init_node (line 2)"]
    assert defines_a_node(ast.parse("def run():\n    return rospy.get_name()\n")) == []


def test_only_ros_nodes_define_nodes() -> None:
    found = {}
    for path in sorted((PACKAGE / "ros").rglob("*.py")):
        if path.relative_to(PACKAGE / "ros").parts[0] == "nodes":
            continue
        what = defines_a_node(ast.parse(path.read_text(), str(path)))
        if what:
            found[module_name(path)] = what
    assert found == {}, "nodes defined outside ros/nodes/: %s" % found


def test_node_modules_stay_small() -> None:
    sizes = {p.stem: len(p.read_text().splitlines()) for p in (PACKAGE / "ros" / "nodes").glob("*.py")}
    over = {name: n for name, n in sizes.items()
            if n > max(NODE_LINES, NODE_LINES_PENDING.get(name, 0))}
    assert over == {}, ("ros/nodes/ modules over %d lines (move the policy into the core, the "
                        "message handling into convert/ or adapters/): %s" % (NODE_LINES, over))
    # a pending one that shrank under the limit leaves the list
    done = sorted(name for name in NODE_LINES_PENDING if sizes.get(name, 0) <= NODE_LINES)
    assert done == [], "under %d lines now, remove from NODE_LINES_PENDING: %s" % (NODE_LINES, done)
