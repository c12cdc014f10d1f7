"""Simulated actions (the blocks2 manipulators, the rover domain's rovers): succeed after the planned duration times a
random factor (~duration_noise), in ROS time, so dispatch modes meet late and early actions.

~fail_count makes the first N accepted actions fail halfway (the failure-and-replan tests)."""
import threading
from typing import List, Optional, Tuple

import rospy

from rosplan_multirobot.actions.durations import DurationModel
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.ros.adapters.action_interface import ActionGoal, ActionInterface
from rosplan_multirobot.ros.adapters.node_context import NodeContext


class FailureBudget:
    """~fail_count failures shared by every action one node serves (not N per action name)."""

    def __init__(self, count: int):
        self.left = count
        self.lock = threading.Lock()

    def take(self) -> bool:
        with self.lock:
            if self.left > 0:
                self.left -= 1
                return True
            return False


class SimulatedAction(ActionInterface):
    def __init__(self, name: Optional[str] = None, failures: Optional[FailureBudget] = None,
                 node: Optional[NodeContext] = None) -> None:
        super().__init__(name, fixed_name=name is not None, node=node)
        seed = int(self.node.get_param("seed", 0)) + sum(map(ord, self.robot_name + self.pddl_action_name))
        self.durations = DurationModel(float(self.node.get_param("duration_noise", 0.0)), seed=seed)
        self.failures = failures or FailureBudget(int(self.node.get_param("fail_count", 0)))

    def execute(self, goal: ActionGoal) -> Tuple[bool, str]:
        duration = self.durations.sample(goal.duration)
        if self.failures.take():
            if not goal.wait(duration / 2):
                return False, "cancelled"
            return False, "simulated failure (~fail_count)"
        if not goal.wait(duration):
            return False, "cancelled"
        return True, ""


def actions_from_domain(node: Optional[NodeContext] = None) -> List[str]:
    """~actions auto: the operators of ~domain_path whose robot parameter (~robot_param_key) a
    robot of PDDL type ~robot_type may fill, less ~exclude_actions (served by other nodes)."""
    from rosplan_multirobot.dispatch.plan import operators_for_robot
    from rosplan_multirobot.pddl import PddlError, load_domain
    node = node if node is not None else NodeContext.of_this_process()
    path = node.get_param("domain_path", "")
    robot_type = node.get_param("robot_type", DEFAULT_VOCABULARY.robot_type)
    key = node.get_param("robot_param_key", DEFAULT_VOCABULARY.robot_key)
    try:
        domain = load_domain(path)
    except (OSError, PddlError) as e:
        raise ValueError("~actions auto needs a readable ~domain_path: %s" % e) from e
    excluded = set(str(node.get_param("exclude_actions", "")).split())
    names = [n for n in operators_for_robot(domain, robot_type, key) if n not in excluded]
    if not names:
        raise ValueError("~actions auto: no operator of %s has a parameter ?%s a %s may fill "
                         "(besides %s)" % (path, key, robot_type, " ".join(sorted(excluded)) or "none"))
    return names


def simulated_interfaces(node: Optional[NodeContext] = None) -> List[SimulatedAction]:
    """The interfaces one simulated_action_interface node serves. ~actions: space-separated
    action names (one interface each, sharing the node: a rover's five actions need not be five
    processes); `auto` = every operator of the domain this robot's type can run
    (actions_from_domain); empty = the single ~pddl_action_name. The names served are set as
    ~served_actions. ValueError on a configuration error."""
    node = node if node is not None else NodeContext.of_this_process()
    names = str(node.get_param("actions", "")).split()
    if names == ["auto"]:
        names = actions_from_domain(node)
        rospy.loginfo("%s: %s serves %s (from the domain)", node.name,
                      node.get_param("robot_name", ""), " ".join(names))
    failures = FailureBudget(int(node.get_param("fail_count", 0)))
    interfaces = ([SimulatedAction(n, failures, node) for n in names] if names
                  else [SimulatedAction(None, failures, node)])
    node.set_param("served_actions", " ".join(i.pddl_action_name for i in interfaces))
    return interfaces


def main() -> None:
    """Node simulated_action_interface: simulated_interfaces() of this node, started."""
    rospy.init_node("simulated_action_interface")
    try:
        interfaces = simulated_interfaces()
    except ValueError as e:
        rospy.logfatal("simulated_action_interface: %s", e)
        raise SystemExit(1) from e
    for i in interfaces:
        i.start()
    rospy.spin()
