"""A fleet host's dispatch subscription: one per dispatch topic for every hosted interface on it,
handing each dispatch to the interfaces it names (actions/routing.py) and answering one that
names no hosted robot with a single ActionRefusal for the host."""
from typing import Sequence

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch

from rosplan_multirobot.actions.lifecycle import Verdict
from rosplan_multirobot.actions.routing import DispatchRoutes
from rosplan_multirobot.msg import ActionRefusal
from rosplan_multirobot.ros.adapters.action_interface import ActionInterface
from rosplan_multirobot.ros.adapters.latched_replay import LatchedReplayFilter


class DispatchRouter:
    """The subscription of one dispatch topic."""

    def __init__(self, topic: str, refusal_topic: str, interfaces: Sequence[ActionInterface]) -> None:
        self.interfaces = list(interfaces)
        self.routes = DispatchRoutes([i.addressee for i in self.interfaces])
        self.replays = LatchedReplayFilter()
        self.refusal_pub = rospy.Publisher(refusal_topic, ActionRefusal, queue_size=50)
        rospy.Subscriber(topic, ActionDispatch, self.on_dispatch, queue_size=100)

    def on_dispatch(self, msg: ActionDispatch) -> None:
        if self.replays.is_replay(msg):
            rospy.logwarn("fleet_host: action %d of plan %d ignored: the dispatch topic's latched "
                          "last message, sent before the host subscribed", msg.action_id, msg.plan_id)
            return
        try:
            route = self.routes.route(msg.name, [(kv.key, kv.value) for kv in msg.parameters])
        except Exception as e:  # a bad message must never kill the host
            rospy.logerr("fleet_host: cannot route dispatch of action %d: %s", msg.action_id, e)
            return
        for i in route.targets:
            self.interfaces[i].handle_dispatch(msg)
        if route.refusal:
            self.refusal_pub.publish(ActionRefusal(
                plan_id=msg.plan_id, action_id=msg.action_id, action_name=msg.name,
                interface=rospy.get_name(), robot="", verdict=Verdict.OTHER_ROBOT.value,
                reason=route.refusal))
