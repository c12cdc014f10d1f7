#!/usr/bin/env python3
"""A fake robot for the dispatch rostests: answers every dispatched action like an action interface.

On a dispatch: ACTION_ENABLED, then after duration x ~time_scale ACTION_SUCCEEDED_TO_GOAL_STATE.
~apply_effects (default true): like ROSPlan's RPActionInterface, at-start effects go to the KB
through update_array before ENABLED and at-end effects before SUCCEEDED; false: only feedback (the
dispatcher's ~apply_effects must then do it). ~fail_once: "name arg..." prefix of an action to
fail once with ACTION_FAILED (no effect applied, so the KB still says where every robot is); the
param is cleared when used, and read at every dispatch so a test can arm it between missions.
~refuse_robot: the actions of that robot (key ~robot_param_key, default v) are not taken; an
ActionRefusal says so, as the action interfaces do.
"""
import threading

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

from rosplan_multirobot.actions.effects import domain_keys, effect_change
from rosplan_multirobot.actions.lifecycle import KnowledgeStore, StoreError
from rosplan_multirobot.dispatch.plan_objects import PlanObjects
from rosplan_multirobot.msg import ActionRefusal
from rosplan_multirobot.pddl import PlanStep, ground_action, load_domain
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient


class FakeRobot:
    def __init__(self):
        self.domain = load_domain(rospy.get_param("~domain_path"))
        self.scale = float(rospy.get_param("~time_scale", 0.05))
        kb = "/" + rospy.get_param("~knowledge_base", "rosplan_knowledge_base").strip("/")
        self.kb = KnowledgeBaseClient(kb)
        self.store = KnowledgeStore(self.kb, domain_keys(self.domain))
        self.lock = threading.Lock()
        self.pub = rospy.Publisher("/kcl_rosplan/action_feedback", ActionFeedback, queue_size=100)
        self.refusals = rospy.Publisher("/kcl_rosplan/action_refusals", ActionRefusal, queue_size=100)
        self.refuse_robot = rospy.get_param("~refuse_robot", "")
        self.robot_key = rospy.get_param("~robot_param_key", "v")
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, self.on_dispatch, queue_size=100)

    def effects(self, action, when, duration):
        with self.lock:
            try:
                self.store.apply(effect_change(action, when, self.kb.state(), duration))
            except StoreError as e:
                rospy.logerr("fake robot: KB refused %s effects of %s: %s", when, action, e)

    def feedback(self, msg, status):
        self.pub.publish(ActionFeedback(action_id=msg.action_id, plan_id=msg.plan_id, status=status))

    def should_fail(self, text):
        with self.lock:
            prefix = str(rospy.get_param("~fail_once", "")).strip()
            if prefix and text.startswith(prefix):
                rospy.set_param("~fail_once", "")
                return True
        return False

    def on_dispatch(self, msg):
        robot = {kv.key: kv.value for kv in msg.parameters}.get(self.robot_key)
        if self.refuse_robot and robot == self.refuse_robot and msg.name != "cancel_action":
            self.refusals.publish(ActionRefusal(
                plan_id=msg.plan_id, action_id=msg.action_id, action_name=msg.name,
                interface=rospy.get_name(), robot="fleet", verdict="other robot",
                reason="addressed to robot '%s', this node does not serve it" % robot))
            return
        if msg.name == "cancel_action":
            return
        step = PlanStep(msg.dispatch_time, msg.name, tuple(kv.value for kv in msg.parameters), msg.duration)
        text = " ".join((step.name,) + step.args)
        if self.should_fail(text):
            rospy.loginfo("fake robot: failing %s (plan %d action %d) as ~fail_once asks",
                          text, msg.plan_id, msg.action_id)
            self.feedback(msg, ActionFeedback.ACTION_FAILED)
            return
        apply_effects = bool(rospy.get_param("~apply_effects", True))
        action = ground_action(self.domain, PlanObjects(self.domain, [step]), step.name, step.args)
        if apply_effects:
            self.effects(action, "at_start", step.duration)
        self.feedback(msg, ActionFeedback.ACTION_ENABLED)

        def finish(_event):
            if apply_effects:
                self.effects(action, "at_end", step.duration)
            self.feedback(msg, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE)
        rospy.Timer(rospy.Duration(max(step.duration * self.scale, 0.01)), finish, oneshot=True)


if __name__ == "__main__":
    rospy.init_node("fake_robot")
    FakeRobot()
    rospy.spin()
