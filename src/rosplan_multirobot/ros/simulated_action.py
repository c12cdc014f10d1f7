"""Simulated actions (the blocks2 manipulators, the rover domain's rovers): succeed after the planned duration times a
random factor (~duration_noise), in ROS time, so dispatch modes meet late and early actions.

~fail_count makes the first N accepted actions fail halfway (the failure-and-replan tests)."""
import threading

import rospy

from rosplan_multirobot.actions.durations import DurationModel
from rosplan_multirobot.ros.action_interface import ActionInterface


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
    def __init__(self, name=None, failures=None):
        super().__init__(name, fixed_name=name is not None)
        seed = int(rospy.get_param("~seed", 0)) + sum(map(ord, self.robot_name + self.pddl_action_name))
        self.durations = DurationModel(float(rospy.get_param("~duration_noise", 0.0)), seed=seed)
        self.failures = failures or FailureBudget(int(rospy.get_param("~fail_count", 0)))

    def execute(self, goal):
        duration = self.durations.sample(goal.duration)
        if self.failures.take():
            if not goal.wait(duration / 2):
                return False, "cancelled"
            return False, "simulated failure (~fail_count)"
        if not goal.wait(duration):
            return False, "cancelled"
        return True, ""


def actions_from_domain() -> list:
    """~actions auto: the operators of ~domain_path whose robot parameter (~robot_param_key) a
    robot of PDDL type ~robot_type may fill, less ~exclude_actions (served by other nodes)."""
    from rosplan_multirobot.dispatch.plan import operators_for_robot
    from rosplan_multirobot.pddl import PddlError, load_domain
    path = rospy.get_param("~domain_path", "")
    robot_type = rospy.get_param("~robot_type", "robot")
    key = rospy.get_param("~robot_param_key", "v")
    try:
        domain = load_domain(path)
    except (OSError, PddlError) as e:
        raise ValueError("~actions auto needs a readable ~domain_path: %s" % e) from e
    excluded = set(str(rospy.get_param("~exclude_actions", "")).split())
    names = [n for n in operators_for_robot(domain, robot_type, key) if n not in excluded]
    if not names:
        raise ValueError("~actions auto: no operator of %s has a parameter ?%s a %s may fill "
                         "(besides %s)" % (path, key, robot_type, " ".join(sorted(excluded)) or "none"))
    return names


def main():
    """~actions: space-separated action names served by this one node (one interface each,
    sharing the process: a rover's five actions need not be five processes); `auto` = every
    operator of the domain this robot's type can run (actions_from_domain); empty = the single
    ~pddl_action_name. The names served are set as ~served_actions."""
    rospy.init_node("simulated_action_interface")
    names = rospy.get_param("~actions", "").split()
    try:
        if names == ["auto"]:
            names = actions_from_domain()
            rospy.loginfo("simulated_action_interface: %s serves %s (from the domain)",
                          rospy.get_param("~robot_name", ""), " ".join(names))
        failures = FailureBudget(int(rospy.get_param("~fail_count", 0)))
        nodes = ([SimulatedAction(n, failures) for n in names] if names
                 else [SimulatedAction(None, failures)])
    except ValueError as e:
        rospy.logfatal("simulated_action_interface: %s", e)
        raise SystemExit(1) from e
    rospy.set_param("~served_actions", " ".join(n.pddl_action_name for n in nodes))
    for n in nodes:
        n.start()
    rospy.spin()
