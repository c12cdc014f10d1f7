#!/usr/bin/env python3
"""A fake robot for the dispatch rostest: executes every dispatched action like an action interface
(at-start effects to the KB on accept + ACTION_ENABLED, at-end effects after duration x ~time_scale
+ ACTION_SUCCEEDED_TO_GOAL_STATE), through the KB's update_array."""
import threading

import rospy

from rosplan_multirobot.msg import ActionDispatch, ActionFeedback
from rosplan_multirobot.pddl import PlanStep, ground_action, load_domain
from rosplan_multirobot.ros.dispatcher import KnowledgeBaseView, PlanObjects, effect_updates
from rosplan_multirobot.srv import KnowledgeUpdateServiceArray


class FakeRobot:
    def __init__(self):
        self.domain = load_domain(rospy.get_param("~domain_path"))
        self.scale = float(rospy.get_param("~time_scale", 0.05))
        kb = "/" + rospy.get_param("~knowledge_base", "rosplan_knowledge_base").strip("/")
        self.kb = KnowledgeBaseView(kb)
        self.update = rospy.ServiceProxy(kb + "/update_array", KnowledgeUpdateServiceArray)
        self.lock = threading.Lock()
        self.pub = rospy.Publisher("/kcl_rosplan/action_feedback", ActionFeedback, queue_size=100)
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, self.on_dispatch, queue_size=100)

    def effects(self, action, when, duration):
        with self.lock:
            self.kb.invalidate()
            req = effect_updates(self.domain, action, when, self.kb.state(), duration)
            if req.knowledge and not self.update(req).success:
                rospy.logerr("fake robot: KB refused %s effects of %s", when, action)

    def feedback(self, msg, status):
        self.pub.publish(ActionFeedback(action_id=msg.action_id, plan_id=msg.plan_id, status=status))

    def on_dispatch(self, msg):
        step = PlanStep(msg.dispatch_time, msg.name, tuple(kv.value for kv in msg.parameters), msg.duration)
        action = ground_action(self.domain, PlanObjects(self.domain, [step]), step.name, step.args)
        self.effects(action, "at_start", step.duration)
        self.feedback(msg, ActionFeedback.ACTION_ENABLED)

        def finish(_event):
            self.effects(action, "at_end", step.duration)
            self.feedback(msg, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE)
        rospy.Timer(rospy.Duration(max(step.duration * self.scale, 0.01)), finish, oneshot=True)


if __name__ == "__main__":
    rospy.init_node("fake_robot")
    FakeRobot()
    rospy.spin()
