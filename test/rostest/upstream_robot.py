#!/usr/bin/env python3
"""A robot written the way ROSPlan master's own action interfaces behave, for the compatibility
rostest: it serves ~pddl_action_names whatever robot they name (upstream does not filter by
robot), answers with plan_id 0 (RPActionInterface never sets it), publishes ACTION_ENABLED
before applying the at-start effects, writes effects through update_array with KeyValue keys
that are not the predicates' parameter names (ActionInterfaceManager's "TODO THE LABEL": the
values are positional), waits the planned duration x ~duration_scale, applies the at-end effects
and publishes ACTION_SUCCEEDED_TO_GOAL_STATE. A dispatch missing a parameter is dropped silently,
as upstream does."""
import threading

import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from rosplan_knowledge_msgs.msg import KnowledgeItem
from rosplan_knowledge_msgs.srv import (
    GetDomainOperatorDetailsService,
    KnowledgeUpdateServiceArray,
    KnowledgeUpdateServiceArrayRequest,
)

UPSTREAM_KEY = "TODO THE LABEL"


class UpstreamRobot:
    def __init__(self):
        self.names = rospy.get_param("~pddl_action_names", "").split()
        self.scale = float(rospy.get_param("~duration_scale", 0.1))
        kb = "/" + rospy.get_param("~knowledge_base", "rosplan_knowledge_base").strip("/")
        rospy.wait_for_service(kb + "/domain/operator_details", timeout=30)
        details = rospy.ServiceProxy(kb + "/domain/operator_details", GetDomainOperatorDetailsService)
        self.ops = {name: details(name).op for name in self.names}
        self.update = rospy.ServiceProxy(kb + "/update_array", KnowledgeUpdateServiceArray)
        self.pub = rospy.Publisher(rospy.get_param("~action_feedback_topic"), ActionFeedback,
                                   queue_size=100)
        rospy.Subscriber(rospy.get_param("~action_dispatch_topic"), ActionDispatch,
                         self.on_dispatch, queue_size=100)

    def on_dispatch(self, msg):
        if msg.name not in self.ops:
            return
        op = self.ops[msg.name]
        given = {kv.key: kv.value for kv in msg.parameters}
        if any(p.key not in given for p in op.formula.typed_parameters):
            return
        threading.Thread(target=self.run, args=(msg, op, given), daemon=True).start()

    def feedback(self, msg, status):
        self.pub.publish(ActionFeedback(action_id=msg.action_id, status=status))   # plan_id 0

    def effects(self, adds, dels, given):
        req = KnowledgeUpdateServiceArrayRequest()
        types, items = [], []
        for formulas, kind in ((adds, req.ADD_KNOWLEDGE), (dels, req.REMOVE_KNOWLEDGE)):
            for f in formulas:
                items.append(KnowledgeItem(
                    knowledge_type=KnowledgeItem.FACT, attribute_name=f.name,
                    values=[KeyValue(UPSTREAM_KEY, given.get(p.key, p.key)) for p in f.typed_parameters]))
                types.append(kind)
        req.update_type, req.knowledge = types, items
        if items and not self.update(req).success:
            rospy.logerr("upstream robot: the knowledge base refused the effects")

    def run(self, msg, op, given):
        self.feedback(msg, ActionFeedback.ACTION_ENABLED)
        self.effects(op.at_start_add_effects, op.at_start_del_effects, given)
        rospy.sleep(msg.duration * self.scale)
        self.effects(op.at_end_add_effects, op.at_end_del_effects, given)
        self.feedback(msg, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE)


if __name__ == "__main__":
    rospy.init_node("upstream_robot")
    UpstreamRobot()
    rospy.spin()
