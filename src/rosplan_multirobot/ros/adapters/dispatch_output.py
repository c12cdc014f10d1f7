"""What the plan dispatcher publishes: ActionDispatch messages (and ROSPlan's "cancel_action"
for an action it cancels, same plan_id and action_id), the DOT graph of the plan in progress on
~plan_graph (latched: ROSPlan's rqt plan viewer), and its ~robot_param_key (latched, so recorders
and monitors attribute actions to robots by the same rule)."""
import time
from typing import Any, Callable, Optional

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch
from std_msgs.msg import String

from rosplan_multirobot.dispatch import PlanItem
from rosplan_multirobot.dispatch.dot import plan_dot
from rosplan_multirobot.dispatch.ledger import CANCEL_ACTION
from rosplan_multirobot.pddl import Domain
from rosplan_multirobot.ros.adapters.topics import private_name
from rosplan_multirobot.ros.convert.plan_conversion import action_dispatch

# the DOT graph is published at most this often (wall seconds), and at the end of a plan
DOT_PERIOD = 0.2


class DispatchOutput:
    def __init__(self, dispatch_topic: str, robot_key: str, domain: Callable[[], Optional[Domain]],
                 latch: bool = False) -> None:
        self.domain = domain      # the running plan's domain
        self.robot_key_pub = rospy.Publisher("~robot_param_key", String, queue_size=1, latch=True)
        self.robot_key_pub.publish(String(robot_key))
        self.pub = rospy.Publisher(dispatch_topic, ActionDispatch, queue_size=100, latch=latch)
        self.dot_pub = rospy.Publisher(private_name("plan_graph_topic", "plan_graph"), String,
                                       queue_size=1, latch=True)
        self.last_dot: Optional[str] = None
        self.last_dot_time = 0.0

    def dispatch(self, item: PlanItem, plan_id: int) -> None:
        self.pub.publish(action_dispatch(self.domain(), item.step, item.action_id, plan_id))

    def cancel(self, item: PlanItem, plan_id: int) -> None:
        msg = action_dispatch(self.domain(), item.step, item.action_id, plan_id)
        msg.name = CANCEL_ACTION
        self.pub.publish(msg)

    def parameters_text(self, item: PlanItem) -> str:
        """The action's dispatch parameters, key=value, for the diagnosis."""
        return " ".join("%s=%s" % (kv.key, kv.value) for kv in
                        action_dispatch(self.domain(), item.step, item.action_id).parameters)

    def dot(self, core: Any, force: bool = False) -> None:
        """The plan's DOT graph when it changed, at most every DOT_PERIOD (force: now)."""
        now = time.monotonic()
        if core is None or (not force and now - self.last_dot_time < DOT_PERIOD):
            return
        text = plan_dot(core.items, core.records, core.graph)
        if text != self.last_dot:
            self.dot_pub.publish(String(data=text))
            self.last_dot, self.last_dot_time = text, now
