"""open_door / close_door: operate a door through the simulator's /set_door (SetDoor) and take
the planned duration (times ~duration_noise). The door opens at the start of open_door (the
robot pushes it open, then the action's time passes) and closes at the end of close_door, so no
robot meets a closing door mid-way. ~nav_door_service, when set, tells nav_multirobot too.
A domain of its own names its door operators otherwise (the scenario's vocabulary): ~opens (true
for the opening operator) then says which one ~pddl_action_name is, ~door_param_key its door
parameter."""
from typing import Optional, Tuple

import rospy

from rosplan_multirobot.actions.durations import DurationModel
from rosplan_multirobot.pddl.vocabulary import DEFAULT
from rosplan_multirobot.ros.adapters.action_interface import ActionGoal, ActionInterface, serve
from rosplan_multirobot.ros.adapters.node_context import NodeContext
from rosplan_multirobot.srv import SetDoor


class DoorInterface(ActionInterface):
    def __init__(self, node: Optional[NodeContext] = None) -> None:
        super().__init__(node=node)
        if self.node.has_param("opens"):
            self.opens = bool(self.node.get_param("opens"))
        elif self.pddl_action_name in (DEFAULT.open_door, DEFAULT.close_door):
            self.opens = self.pddl_action_name == DEFAULT.open_door
        else:
            raise ValueError("~pddl_action_name %r is neither %s nor %s: set ~opens (true for the "
                             "operator that opens the door)" % (self.pddl_action_name,
                                                                DEFAULT.open_door, DEFAULT.close_door))
        self.door_key = self.node.get_param("door_param_key", DEFAULT.door_key)
        self.services = [self.node.resolve(s) for s in (
            self.node.get_param("door_service", "/set_door"),
            self.node.get_param("nav_door_service", "")) if s]
        self.durations = DurationModel(float(self.node.get_param("duration_noise", 0.0)),
                                       seed=int(self.node.get_param("seed", 0)))
        self.simulate_duration = bool(self.node.get_param("simulate_duration", True))

    def _set(self, door: str) -> Tuple[bool, str]:
        for name in self.services:
            try:
                rospy.wait_for_service(name, timeout=10.0)
                res = rospy.ServiceProxy(name, SetDoor)(door=door, open=self.opens)
            except (rospy.ROSException, rospy.ServiceException) as e:
                return False, "%s unavailable: %s" % (name, e)
            if not res.success:
                return False, "%s refused door '%s': %s" % (name, door, res.message)
        return True, ""

    def execute(self, goal: ActionGoal) -> Tuple[bool, str]:
        door = goal.bindings.get(self.door_key)
        if not door:
            return False, "no door parameter '%s'" % self.door_key
        wait = self.durations.sample(goal.duration) if self.simulate_duration else 0.0
        if self.opens:
            ok, why = self._set(door)
            if not ok:
                return ok, why
            return (True, "") if goal.wait(wait) else (False, "cancelled")
        if not goal.wait(wait):
            return False, "cancelled"
        return self._set(door)


def main() -> None:
    rospy.init_node("door_interface")
    serve(DoorInterface, "door_interface")
