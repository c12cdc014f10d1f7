"""Node sim3_requests: staggered goto requests (launch/sim3.launch, no task planner).

Each request {t, robot, from, to} of ~requests is published at t sim seconds after the start as
a goto_waypoint ActionDispatch (plan ~plan_id, action ids 0..n-1 in time order), so the robot's
goto_waypoint interface asks nav_multirobot for a path at that moment (from the base time of the
reservation table) and follows it with the shared path executor. The start is when every
service in ~wait_for answers and every robot's ~interface_node (default
/<robot>/goto_waypoint_interface) is connected to the dispatch topic, then ~start_delay wall
seconds (a recorder's head start). With ~exit_when_done the node exits ~settle sim seconds
after every request has ended.
"""
import threading
import time
from typing import Dict, List

import rosgraph
import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.safe_yaml import load_yaml
from rosplan_multirobot.scenario.path_requests import (
    RequestEnd,
    RequestError,
    RequestOutcome,
    due,
    parse_requests,
)
from rosplan_multirobot.textfile import TextFileError
from rosplan_multirobot.world import WorldError, load_world


class PathRequests:
    def __init__(self) -> None:
        world = load_world(rospy.get_param("~world"))
        raw = rospy.get_param("~requests")
        if isinstance(raw, str):
            raw = load_yaml(raw, "~requests")
        self.requests = parse_requests(raw, world.waypoints)
        self.plan_id = int(rospy.get_param("~plan_id", 1))
        self.duration = float(rospy.get_param("~duration", 10.0))
        self.action_name = rospy.get_param("~pddl_action_name", DEFAULT_VOCABULARY.drive)
        self.wait_for = rospy.get_param("~wait_for", "").split()
        pattern = rospy.get_param("~interface_node", "/%s/goto_waypoint_interface")
        self.interfaces = sorted({pattern % r.robot for r in self.requests})
        self.start_delay = float(rospy.get_param("~start_delay", 0.0))
        self.exit_when_done = bool(rospy.get_param("~exit_when_done", False))
        self.settle = float(rospy.get_param("~settle", 1.0))   # sim s after the last end
        self.pub = rospy.Publisher(
            rospy.get_param("~action_dispatch_topic", "/kcl_rosplan/action_dispatch"),
            ActionDispatch, queue_size=50)
        self.lock = threading.Lock()
        self.outcome: Dict[int, RequestEnd] = {}     # action id -> how its goto ended
        rospy.Subscriber(rospy.get_param("~action_feedback_topic", "/kcl_rosplan/action_feedback"),
                         ActionFeedback, self._on_feedback, queue_size=100)

    def _on_feedback(self, msg: ActionFeedback) -> None:
        if msg.plan_id != self.plan_id or not 0 <= msg.action_id < len(self.requests):
            return
        r = self.requests[msg.action_id]
        if msg.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE:
            end = RequestEnd(RequestOutcome.SUCCEEDED)
        elif msg.status == ActionFeedback.ACTION_FAILED:
            reason = [kv.value for kv in msg.information if kv.key == "reason"]
            end = RequestEnd(RequestOutcome.FAILED, reason[0] if reason else "no reason given")
        else:
            return
        with self.lock:
            self.outcome[msg.action_id] = end
            left = len(self.requests) - len(self.outcome)
        rospy.loginfo("sim3_requests: %s %s -> %s %s at t=%.2f (%d left)", r.robot, r.start,
                      r.goal, end.text(), rospy.get_time() - self.t0, left)

    def _wait_ready(self) -> None:
        for s in self.wait_for:
            rospy.loginfo("sim3_requests: waiting for %s", s)
            rospy.wait_for_service(s)
        # a dispatch published before a robot's subscription is connected would be lost: wait
        # until the master lists every interface as a subscriber and we are connected to all
        # the master's subscribers (the test node and a recorder listen too)
        master, topic = rosgraph.Master(rospy.get_name()), self.pub.resolved_name
        subs: List[str]
        while not rospy.is_shutdown():
            try:
                subs = next((nodes for t, nodes in master.getSystemState()[1] if t == topic), [])
            except Exception as e:  # the master is busy: ask again
                rospy.logdebug("sim3_requests: master: %s", e)
                subs = []
            if (subs and all(n in subs for n in self.interfaces)
                    and self.pub.get_num_connections() >= len(subs) - (rospy.get_name() in subs)):
                break
            time.sleep(0.1)
        time.sleep(self.start_delay)

    def run(self) -> None:
        self._wait_ready()
        self.t0 = rospy.get_time()
        rospy.loginfo("sim3_requests: %d requests from sim time %.2f", len(self.requests), self.t0)
        sent = 0
        rate = rospy.Rate(20)
        while not rospy.is_shutdown() and sent < len(self.requests):
            now = rospy.get_time()
            for r in due(self.requests, sent, now - self.t0):
                self.pub.publish(ActionDispatch(
                    action_id=sent, plan_id=self.plan_id, name=self.action_name,
                    parameters=[KeyValue(k, v) for k, v in r.parameters()],
                    duration=self.duration, dispatch_time=now - self.t0))
                rospy.loginfo("sim3_requests: t=%.2f %s %s -> %s (action %d)", now - self.t0,
                              r.robot, r.start, r.goal, sent)
                sent += 1
            rate.sleep()
        if not self.exit_when_done:
            rospy.spin()
            return
        # ~exit_when_done (a recorded run: required="true" ends the launch with this node)
        while not rospy.is_shutdown():
            with self.lock:
                if len(self.outcome) == len(self.requests):
                    break
            rospy.sleep(0.1)
        with self.lock:
            failed = sorted(a for a, end in self.outcome.items()
                            if end.outcome is not RequestOutcome.SUCCEEDED)
        rospy.loginfo("sim3_requests: all %d requests ended, %d failed%s", len(self.requests),
                      len(failed), (" (actions %s)" % failed) if failed else "")
        rospy.sleep(self.settle)


def main() -> None:
    rospy.init_node("sim3_requests")
    try:
        node = PathRequests()
    except (RequestError, WorldError, KeyError, TextFileError) as e:
        rospy.logfatal("sim3_requests: %s", e)
        raise SystemExit(1) from e
    node.run()
