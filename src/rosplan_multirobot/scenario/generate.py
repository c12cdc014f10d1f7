"""Generators: from a validated Scenario, the PDDL problem, the waypoint file, the world file
(with the scenario's extra waypoints and door states) and the launch file with one group per robot;
and, when some robot lacks an operator its type could be planned for, a copy of the domain in
which it cannot be (scenario/capabilities.py), which the launch then names.

The problem is built as a State and written by the PDDL core's writer, then parsed back against
the domain, so a generated file is always one the knowledge base will load. Every name of the
domain's parts (predicates, operators, the robot key) is the scenario's vocabulary's
(pddl/vocabulary.py, resolved by validation.py), never spelt here.
"""
from __future__ import annotations

import json
import math
import os
from typing import Any, Dict, List, Optional, Sequence, Set, Tuple
from xml.sax.saxutils import quoteattr

import yaml

from ..pddl import State, UndefinedFluent, load_domain, parse_problem, write_problem
from ..pddl.state import AtomKey
from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from ..pddl.vocabulary import Vocabulary
from ..world import World, world_to_data
from .capabilities import Capabilities, scenario_capabilities
from .launch_args import launch_defaults
from .launch_args import launch_text as _launch_arg_text
from .model import PACKAGE_ROOT, Robot, Scenario, problem_objects, scenario_to_dict

PROBLEM_FILE, WAYPOINT_FILE, WORLD_FILE, LAUNCH_FILE, SCENARIO_FILE, DOMAIN_FILE = (
    "problem.pddl", "waypoints.yaml", "world.yaml", "mission.launch", "scenario.yaml", "domain.pddl")
ORDERS_FILE = "orders.json"      # an order stream's orders, for order_feeder

# The launch arguments a scenario may set (scenario/launch_args.py), with their defaults.
LAUNCH_DEFAULTS = launch_defaults()
# What the generated launch includes, as launch/sim1.launch does: the simulator,
# nav_multirobot, the planning system, then launch/robot.launch per robot (it opens the robot's
# <group ns>, sets tf_prefix and starts one node per action), recording, and the mission runner.
SIM_LAUNCH = "$(find rosplan_multirobot)/launch/bullet_sim.launch"
NAV_LAUNCH = "$(find rosplan_multirobot)/launch/nav_multirobot.launch"
MISSION_LAUNCH = "$(find rosplan_multirobot)/launch/mission.launch"
ROBOT_LAUNCH = "$(find rosplan_multirobot)/launch/robot.launch"
RECORD_LAUNCH = "$(find rosplan_multirobot)/launch/record.launch"
WORLD_SERVER_LAUNCH = "$(find rosplan_multirobot)/launch/world_server.launch"
RVIZ_LAUNCH = "$(find rosplan_multirobot)/launch/rviz.launch"
FLEET_HOST_LAUNCH = "$(find rosplan_multirobot)/launch/fleet_host.launch"

def distance(world: World, a: str, b: str) -> float:
    """Euclidean metres between the cell centres, rounded to 3 decimals as in domains/doors/."""
    (xa, ya), (xb, yb) = world.waypoint_position(a), world.waypoint_position(b)
    return round(math.hypot(xa - xb, ya - yb), 3)


def connected_pairs(scenario: Scenario) -> Set[Tuple[str, str]]:
    """The initial `connected` facts: waypoints in one free region with every door closed, plus
    both directions across each initially open door -- exactly what open_door would have added,
    so close_door later removes all the door contributed."""
    pairs = set(scenario.world.connections(open_doors=[]))
    for name in scenario.open_doors:
        a, b = scenario.world.doors[name].between
        pairs.update({(a, b), (b, a)})
    return pairs


def drivable_pairs(scenario: Scenario) -> Set[Tuple[str, str]]:
    """Every (from, to) a plan can drive between: the initial connections plus both directions
    across every door, open or closed -- a door the plan opens connects its `between` pair, and
    a drive's duration (distance ?from ?to) over it must be defined too."""
    pairs = connected_pairs(scenario)
    for door in scenario.world.doors.values():
        a, b = door.between
        pairs.update({(a, b), (b, a)})
    return pairs


def initial_state(scenario: Scenario) -> State:
    vocab = scenario.vocabulary
    facts: Set[AtomKey] = set()
    fluents: Dict[AtomKey, float] = {}
    for robot in scenario.robots.values():
        facts.add((vocab.at, robot.name, robot.start))
    for door in scenario.world.doors.values():
        facts.add((vocab.door_open if scenario.doors_open[door.name] else vocab.door_closed, door.name))
        # One unlock/lock fact per switch waypoint: the door operators work from any of them.
        for switch in door.operated_from:
            facts.add((vocab.unlock, door.name, switch) + tuple(door.between))
            facts.add((vocab.lock, door.name, switch) + tuple(door.between))
    for a, b in connected_pairs(scenario):
        facts.add((vocab.connected, a, b))
    if vocab.distance:
        for a, b in drivable_pairs(scenario):
            fluents[(vocab.distance, a, b)] = distance(scenario.world, a, b)
    # the user's own (validation.py refuses any of the predicates and the function above)
    facts |= scenario.init_state.facts
    fluents.update(scenario.init_state.fluents)
    return State(facts, fluents)


def goal_atoms(scenario: Scenario) -> List[Tuple[str, ...]]:
    goals, vocab = scenario.goals, scenario.vocabulary
    atoms: List[Tuple[str, ...]] = [(vocab.at, r, wp) for r, wp in goals.robots.items()]
    atoms += [(vocab.door_open if is_open else vocab.door_closed, d) for d, is_open in goals.doors.items()]
    atoms += [(vocab.visited, wp) for wp in goals.visit]
    atoms += [a for a in goals.fact_atoms if a not in atoms]
    return atoms


def capabilities(scenario: Scenario) -> Capabilities:
    """The capability predicates and facts of the scenario's robots (empty when every robot may
    run every operator its type admits: the user's domain is then used as it is)."""
    return scenario_capabilities(scenario.domain_path, scenario.robots.values(),
                                 robot_key=scenario.vocabulary.robot_key, source=scenario.name)


def problem_text(scenario: Scenario) -> str:
    """The problem, written for (and parsed back against) the domain the mission loads: the
    user's, or its copy with capability predicates, whose facts the initial state then holds."""
    caps = capabilities(scenario)
    state = initial_state(scenario)
    state.facts |= caps.facts
    body = write_problem(caps.domain, scenario.name, problem_objects(scenario),
                         state, goal_atoms(scenario))
    vocab = scenario.vocabulary
    text = ("; Scenario %s: generated by `python -m rosplan_multirobot.scenario` from %s.\n"
            "; %s = waypoints sharing a free region with the doors closed (plus open doors);\n"
            % (scenario.name, scenario.path, vocab.connected))
    if vocab.distance:
        text += ("; %s = metres between cell centres, for every pair a drive can take%s.\n"
                 % (vocab.distance, " (through\n; doors too, open or closed)" if scenario.world.doors else ""))
    if caps.generated:
        text += ("; can_<operator> = the robot has that operator's interface (for the domain\n"
                 "; generated beside this file, %s).\n" % DOMAIN_FILE)
    text += body
    parse_problem(text, caps.domain, "%s (generated problem)" % scenario.name)  # must load back
    return text


def waypoint_file_data(scenario: Scenario) -> Dict[str, List[float]]:
    """ROSPlan's waypoint file: name: [x, y, yaw] in the map frame (cell centres, yaw 0)."""
    data = {}
    for name in scenario.waypoint_names():
        x, y = scenario.world.waypoint_position(name)
        data[name] = [round(x, 4), round(y, 4), 0.0]
    return data


def world_file_data(scenario: Scenario) -> Dict[str, Any]:
    """The world file the robots, simulator and nav_multirobot read for this scenario: the
    scenario's world with the extra (and pose-start) waypoints and the initial door states."""
    data = world_to_data(scenario.world)
    data["waypoints"] = {n: list(scenario.world.waypoints[n]) for n in scenario.waypoint_names()}
    for name, door in data["doors"].items():
        door["initially"] = "open" if scenario.doors_open[name] else "closed"
    return data


def world_file_text(scenario: Scenario) -> str:
    data = world_file_data(scenario)
    grid = data.pop("grid")
    head = {k: data.pop(k) for k in ("name", "resolution", "origin")}
    # Block style for the grid rows so the file reads as a map, flow style for cells.
    text: str = ("# World of scenario %s (from %s, with its waypoints and door states)\n"
                 % (scenario.name, os.path.relpath(scenario.world_path, PACKAGE_ROOT))
                 + yaml.safe_dump(head, default_flow_style=None, sort_keys=False)
                 + yaml.safe_dump({"grid": grid}, default_flow_style=False)
                 + yaml.safe_dump(data, default_flow_style=None, sort_keys=False, width=10 ** 6))
    return text


def robots_param(scenario: Scenario) -> List[Dict[str, object]]:
    """The simulator's ~robots parameter: every robot's name and start pose."""
    return [{"name": r.name, "x": round(r.x, 4), "y": round(r.y, 4), "yaw": round(r.yaw, 4)}
            for r in scenario.robots.values()]


# nav_multirobot's planned seconds per grid step (its ~step_duration default): what the timeouts
# the generator derives from the world count with
STEP_SECONDS = 2.0


def speed_factor(index: int) -> float:
    """k in [-1, 1], fixed per robot (by its place in the scenario): its maximum speed is
    nominal x (1 + speed_perturbation x k)."""
    return round(math.sin(2.4 * (index + 1)), 3)


def longest_waypoint_path(world: World) -> int:
    """Moves of the longest shortest path between two waypoints, every door open."""
    longest = 0
    for start in set(world.waypoints.values()):
        dist = world.move_distances(start)
        longest = max([longest] + [dist[c] for c in world.waypoints.values() if c in dist])
    return longest


def goto_duration(domain: Any, drive: str = DEFAULT_VOCABULARY.drive,
                  bindings: Sequence[Dict[str, str]] = (), fluents: Optional[Dict[AtomKey, float]] = None
                  ) -> float:
    """The drive operator's PDDL duration when it is a constant; when it depends on functions
    (e.g. (* 2 (distance ?from ?to))), the shortest it is for the given parameter bindings
    ('?from' -> waypoint) on `fluents`, the initial values; else 10 s."""
    action = domain.actions.get(drive) if hasattr(domain, "actions") else None
    state = State(set(), dict(fluents or {}))
    for op, expr in getattr(action, "duration_constraints", []) or []:
        if op != "=":
            continue
        values = []
        every: List[Dict[str, str]] = [{}]
        for binding in every + list(bindings):
            try:
                values.append(float(expr.ground(binding).value(state)))
            except (AttributeError, KeyError, TypeError, ValueError, UndefinedFluent):
                continue
        positive = [v for v in values if v > 0]
        if positive:
            return min(positive)
    return 10.0


def world_action_timeout_factor(scenario: Scenario, path_factor: float, margin: float) -> float:
    """An action timeout factor long enough for the world's longest path between two
    waypoints, planned with turns at every step, times the path factor plus margin, twice over
    (room for local repairs), in units of the drive's shortest PDDL duration (the timeout is
    that factor times an action's planned duration)."""
    vocab = scenario.vocabulary
    steps = 2 * longest_waypoint_path(scenario.world)    # a move and a turn per cell at worst
    budget = 2.0 * (steps * STEP_SECONDS * max(path_factor, 1.0) + margin)
    bindings = [{"?" + vocab.from_key: a, "?" + vocab.to_key: b} for a, b in drivable_pairs(scenario)]
    return float(math.ceil(budget / goto_duration(load_domain(scenario.domain_path), vocab.drive,
                                                  bindings, initial_state(scenario).fluents)))


def _launch_value(value: object) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def launch_text(scenario: Scenario, out_dir: str) -> str:
    """roslaunch XML laid out like launch/sim1.launch: simulator, nav_multirobot, planning system,
    one robot.launch group per robot (name, initial waypoint and yaw, the action nodes its
    capabilities ask for), optional recording, and mission_runner (autostart) that runs the
    mission and ends the launch when it is over."""
    out_dir = os.path.abspath(out_dir)
    domain_path = (os.path.join(out_dir, DOMAIN_FILE) if capabilities(scenario).generated
                   else scenario.domain_path)
    args = dict(LAUNCH_DEFAULTS)
    args.update(scenario.launch)
    if not args["action_timeout_factor"]:
        args["action_timeout_factor"] = world_action_timeout_factor(
            scenario, float(args["path_timeout_factor"]), float(args["path_timeout_margin"]))
    q = quoteattr
    lines = ['<launch>',
             '  <!-- Scenario %s, generated by python -m rosplan_multirobot.scenario from %s. -->'
             % (scenario.name, scenario.path)]
    for key in LAUNCH_DEFAULTS:
        lines.append('  <arg name="%s" default=%s/>' % (key, q(_launch_arg_text(args[key]))))
    lines += _system_includes(scenario, out_dir, domain_path)
    for i, robot in enumerate(scenario.robots.values()):
        lines += _robot_include(scenario.vocabulary, robot, i)
    lines += _closing_lines(scenario, out_dir)
    return "\n".join(lines) + "\n"


def _system_includes(scenario: Scenario, out_dir: str, domain_path: str) -> List[str]:
    """launch_text's arguments of the run and its simulator, nav_multirobot and planning system."""
    q = quoteattr
    robot_starts = "{%s}" % ", ".join("%s: %s" % (r.name, r.start) for r in scenario.robots.values())
    robots_yaml = yaml.safe_dump(robots_param(scenario), default_flow_style=True, width=10 ** 6).strip()
    vocab = scenario.vocabulary
    return [
        '  <arg name="autostart" default="true"/>',
        # an order stream's goal orders: spliced into the running plan, or (false) each round
        # waits for it to end, the baseline
        '  <arg name="splice_goals" default="%s"/>' % _launch_value(
            scenario.orders.splice if scenario.orders is not None else True),
        # sim s after the last order's arrival before the feeder stops waiting for the open ones
        '  <arg name="order_drain" default="600"/>',
        '  <arg name="gui" default="false"/>',
        '  <arg name="rviz" default="false"/>',
        '  <arg name="bag" default=%s/>' % q(os.path.join(out_dir, scenario.name + ".bag")),
        '  <arg name="result_file" default=%s/>' % q(os.path.join(out_dir, "result.json")),
        '  <arg name="world" default=%s/>' % q(os.path.join(out_dir, WORLD_FILE)),
        '  <arg name="domain" default=%s/>' % q(domain_path),
        '  <arg name="problem" default=%s/>' % q(os.path.join(out_dir, PROBLEM_FILE)),
        '',
        '  <include file=%s>' % q(SIM_LAUNCH),
        '    <arg name="world" value="$(arg world)"/>',
        '    <arg name="robots" value=%s/>' % q(robots_yaml),
        '    <arg name="real_time_factor" value="$(arg real_time_factor)"/>',
        '    <arg name="gui" value="$(arg gui)"/>',
        '  </include>',
        # as launch/sim1.launch: nav knows where every robot stands and keeps closed doors
        # closed until a door interface opens them
        '  <include file=%s>' % q(NAV_LAUNCH),
        '    <arg name="world" value="$(arg world)"/>',
        '    <arg name="robot_starts" value=%s/>' % q(robot_starts),
        '    <arg name="doors_passable" value="false"/>',
        '    <arg name="backend" value="$(arg nav_backend)"/>',
        '    <arg name="pause_simulator" value="$(eval \'/bullet_sim\' if arg(\'nav_pauses_simulation\') else \'\')"/>',
        '    <arg name="queue_at_busy_waypoints" value="$(arg nav_queues)"/>',
        '  </include>',
        '  <include file=%s>' % q(MISSION_LAUNCH),
        '    <arg name="domain_path" value="$(arg domain)"/>',
        '    <arg name="problem_path" value="$(arg problem)"/>',
        '    <arg name="generated_problem_path" value=%s/>' % q(os.path.join(out_dir, "kb_problem.pddl")),
        '    <arg name="data_path" value=%s/>' % q(os.path.join(out_dir, "rosplan_data")),
        '    <arg name="planner" value="$(arg planner)"/>',
        '    <arg name="dispatch_mode" value="$(arg dispatch_mode)"/>',
        # goto_waypoint's real duration is its path's, not the PDDL's
        '    <arg name="action_timeout_factor" value="$(arg action_timeout_factor)"/>',
        '    <arg name="max_replans" value="$(eval int(max_replans))"/>',
        # a cancelled goto answers once its robot is recorded at a waypoint: replanning before
        # would leave the robot out of the problem
        '    <arg name="cancel_wait" value="$(arg cancel_wait)"/>',
        # the vocabulary's robot key, for the dispatcher (and, recorded, the analysis)
        '    <arg name="robot_param_key" value="%s"/>' % vocab.robot_key,
        '    <arg name="robot_type" value="%s"/>' % vocab.robot_type,
        '    <arg name="location_predicate" value="%s"/>' % vocab.at,
        '    <arg name="robots" value=%s/>' % q(" ".join(scenario.robots)),
        '    <arg name="splice_goals" value="$(arg splice_goals)"/>',
        '  </include>']


def _robot_include(vocab: Vocabulary, robot: Robot, i: int) -> List[str]:
    """launch_text's robot.launch group of the i-th robot."""
    q = quoteattr
    caps = robot.capabilities
    simulated = [c for c in caps if vocab.role(c) == "act"]
    return ['',
            '  <!-- %s: group ns="%s" (tf_prefix, initial pose, one node per action) -->'
            % (robot.name, robot.name),
            '  <include file=%s>' % q(ROBOT_LAUNCH),
            '    <arg name="robot_name" value="%s"/>' % robot.name,
            '    <arg name="world" value="$(arg world)"/>',
            '    <arg name="initial_waypoint" value="%s"/>' % robot.start,
            '    <arg name="initial_yaw" value="%s"/>' % round(robot.yaw, 4),
            '    <arg name="goto" value="%s"/>' % _launch_value(vocab.drive in caps),
            '    <arg name="doors" value="%s"/>' % _launch_value(any(c in caps for c in vocab.door_operators)),
            '    <arg name="simulated_actions" value="%s"/>' % " ".join(simulated),
            '    <arg name="domain" value="$(arg domain)"/>',
            '    <arg name="robot_type" value="%s"/>' % robot.type,
            '    <arg name="robot_param_key" value="%s"/>' % vocab.robot_key,
            '    <arg name="drive_action" value="%s"/>' % vocab.drive,
            '    <arg name="location_predicate" value="%s"/>' % vocab.at,
            '    <arg name="from_param_key" value="%s"/>' % vocab.from_key,
            '    <arg name="to_param_key" value="%s"/>' % vocab.to_key,
            '    <arg name="open_door_action" value="%s"/>' % (vocab.open_door or DEFAULT_VOCABULARY.open_door),
            '    <arg name="close_door_action" value="%s"/>' % (vocab.close_door or DEFAULT_VOCABULARY.close_door),
            '    <arg name="door_param_key" value="%s"/>' % vocab.door_key,
            '    <arg name="duration_noise" value="$(arg duration_noise)"/>',
            '    <arg name="path_timeout" value="$(arg path_timeout)"/>',
            '    <arg name="path_timeout_factor" value="$(arg path_timeout_factor)"/>',
            '    <arg name="path_timeout_margin" value="$(arg path_timeout_margin)"/>',
            '    <arg name="action_timeout_factor" value="$(arg action_timeout_factor)"/>',
            '    <arg name="max_linear_speed" value="$(eval 0.5 * (1.0 + speed_perturbation'
            ' * %s))"/>' % speed_factor(i),
            '    <arg name="fail_drives" value="$(arg fail_drives)"/>',
            '    <arg name="nav_door_service" value="/nav_multirobot/set_door"/>',
            '    <arg name="seed" value="%d"/>' % (i + 1),
            '    <arg name="robot_host" value="$(arg robot_host)"/>',
            '  </include>']


def _closing_lines(scenario: Scenario, out_dir: str) -> List[str]:
    """launch_text's fleet host, world server, RViz, recording and mission_runner."""
    q = quoteattr
    vocab = scenario.vocabulary
    # the node names stay the doors domain's (users rely on them); what they serve is the vocabulary's
    waits = " ".join(["/nav_multirobot/plan_path"] + ["/%s/goto_waypoint_interface/get_loggers" % r.name
                                                   for r in scenario.robots.values()
                                                   if vocab.drive in r.capabilities])
    return ['',
            # robot_host fleet: one process runs every robot's nodes
            '  <include if="$(eval robot_host == \'fleet\')" file=%s>' % q(FLEET_HOST_LAUNCH),
            '    <arg name="robots" value=%s/>' % q(" ".join(r.name for r in scenario.robots.values())),
            '  </include>',
            # the map and waypoints for RViz (and anyone else)
            '  <include file=%s>' % q(WORLD_SERVER_LAUNCH),
            '    <arg name="world" value="$(arg world)"/>',
            '  </include>',
            '  <include if="$(arg rviz)" file=%s>' % q(RVIZ_LAUNCH),
            '    <arg name="world" value="$(arg world)"/>',
            '  </include>',
            '  <include if="$(arg record)" file=%s>' % q(RECORD_LAUNCH),
            '    <arg name="bag" value="$(arg bag)"/>',
            '  </include>',
            ] + _starter_lines(scenario, waits, out_dir) + ['</launch>']


def _starter_lines(scenario: Scenario, waits: str, out_dir: str) -> List[str]:
    """mission_runner, which runs the mission and ends the launch; for an order stream the
    order_feeder, which feeds the orders (ORDERS_FILE) and ends the launch once they are over."""
    q = quoteattr
    if scenario.orders is None:
        node = ['  <node if="$(arg autostart)" pkg="rosplan_multirobot" type="mission_runner" '
                'name="mission_runner" output="screen" required="true">']
    else:
        node = ['  <node if="$(arg autostart)" pkg="rosplan_multirobot" type="order_feeder" '
                'name="order_feeder" output="screen" required="true">',
                '    <param name="orders_file" value=%s/>' % q(os.path.join(out_dir, ORDERS_FILE)),
                '    <param name="robot_key" value="%s"/>' % scenario.vocabulary.robot_key,
                '    <param name="robots" value=%s/>' % q(" ".join(scenario.robots)),
                '    <param name="drain" value="$(arg order_drain)"/>']
    return node + [
        '    <param name="wait_for" value=%s/>' % q(waits),
        '    <param name="result_file" value="$(arg result_file)"/>',
        # rosbag subscribes about once a second: give it a head start when recording
        '    <param name="start_wall_delay" value="$(eval 2.0 if record else 0.0)"/>',
        '  </node>']


def orders_file_text(scenario: Scenario) -> str:
    """The order stream as order_feeder reads it: each order's item, arrival, pickup and drop."""
    spec = scenario.orders
    assert spec is not None
    return json.dumps({"item_type": spec.item_type, "item_at": spec.item_at, "duration": spec.duration, "orders": [
        {"item": spec.item_of(o), "arrival": round(o.arrival, 3), "pickup": o.pickup, "drop": o.drop,
         "crosses_door": o.crosses_door} for o in spec.orders]}, indent=1) + "\n"


def generate(scenario: Scenario, out_dir: str) -> Dict[str, str]:
    """Write every generated file into out_dir; returns {kind: path}. Texts are produced first,
    so a failure leaves out_dir untouched."""
    caps = capabilities(scenario)
    texts = {
        "problem": (PROBLEM_FILE, problem_text(scenario)),
        "waypoints": (WAYPOINT_FILE, "# Waypoints of scenario %s: name: [x, y, yaw] (m, rad)\n"
                      % scenario.name + yaml.safe_dump(waypoint_file_data(scenario),
                                                       default_flow_style=None, sort_keys=False)),
        "world": (WORLD_FILE, world_file_text(scenario)),
        "launch": (LAUNCH_FILE, launch_text(scenario, out_dir)),
        "scenario": (SCENARIO_FILE, yaml.safe_dump(scenario_to_dict(scenario),
                                                   default_flow_style=None, sort_keys=False)),
    }
    if caps.generated:
        texts["domain"] = (DOMAIN_FILE, caps.domain_text)
    if scenario.orders is not None:
        texts["orders"] = (ORDERS_FILE, orders_file_text(scenario))
    os.makedirs(out_dir, exist_ok=True)
    paths = {}
    for kind, (fname, text) in texts.items():
        path = os.path.join(out_dir, fname)
        with open(path, "w") as f:
            f.write(text)
        paths[kind] = path
    return paths
