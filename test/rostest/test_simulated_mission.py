#!/usr/bin/env python3
"""A simulated-action mission (D2 blocks, D3 rovers) end to end, with optional trouble.

Params: ~min_replans / ~max_replans (bounds on the mission's replans), ~expect_goal (false: a
clean reported failure is the expected outcome), ~kill_node (a node killed once ~kill_after
actions have been dispatched, with SIGKILL when ~kill_signal is KILL: the dispatcher must time
out and the mission must end, not hang; ~expect_detail: text the mission's detail must hold;
~alive_after: services that must still be up after the mission),
~foreign_action / ~foreign_params / ~served_by / ~ignored_by: after the mission, an ActionDispatch
addressed to one robot must be executed by that robot only. Always: when a plan is given up,
every action of it still running gets a cancel_action, and every cancelled action of a live robot
answers ACTION_FAILED (or a late success) before the next plan is dispatched; ~min_cancels: how
many cancel_action messages at least; ~expect_excluded: a robot (the killed node's) the mission
must leave out of the replanned problems, and that no later plan gives work to."""
import os
import signal
import subprocess
import threading
import unittest
import xmlrpc.client
from itertools import pairwise

import rosgraph
import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

import rostest
from rosplan_multirobot.srv import RunMission


class SimulatedMission(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.dispatches, cls.feedback = [], []
        cls.events = []          # ("dispatch" | "feedback", msg) in order of arrival
        cls.killed = False
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, cls.on_dispatch)
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, cls.on(cls.feedback))
        cls.pub = rospy.Publisher("/kcl_rosplan/action_dispatch", ActionDispatch, queue_size=5)
        rospy.wait_for_service("/rosplan_mission/run_mission", timeout=60)
        for s in rospy.get_param("~wait_for", "").split():
            rospy.wait_for_service(s, timeout=60)
        rospy.sleep(1.0)
        cls.result = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()

    @classmethod
    def on(cls, store):
        def cb(msg):
            with cls.lock:
                store.append(msg)
                cls.events.append(("feedback", msg))
        return cb

    @classmethod
    def on_dispatch(cls, msg):
        with cls.lock:
            cls.dispatches.append(msg)
            cls.events.append(("dispatch", msg))
            n = len(cls.dispatches)
        node = rospy.get_param("~kill_node", "")
        if node and not cls.killed and n >= rospy.get_param("~kill_after", 1):
            cls.killed = True
            if rospy.get_param("~kill_signal", "") == "KILL":
                # a crash, not a shutdown: the node stays registered at the master
                uri = rosgraph.Master(rospy.get_name()).lookupNode(node)
                os.kill(int(xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())[2]), signal.SIGKILL)
            else:
                subprocess.Popen(["rosnode", "kill", node])

    def test_outcome(self):
        expect = str(rospy.get_param("~expect_goal", "true")).lower()
        if expect == "any":
            # a clean outcome either way: reached after a replan, or a failure that says why
            if self.result.goal_achieved:
                self.assertGreaterEqual(self.result.replans, 1)
            else:
                self.assertTrue(self.result.detail)
        elif expect == "true":
            self.assertTrue(self.result.success, self.result.detail)
            self.assertTrue(self.result.goal_achieved)
        else:
            self.assertFalse(self.result.goal_achieved)
            self.assertTrue(self.result.detail, "a failed mission must say why")
        self.assertGreaterEqual(self.result.replans, rospy.get_param("~min_replans", 0))
        self.assertLessEqual(self.result.replans, rospy.get_param("~max_replans", 0))
        if rospy.get_param("~kill_node", ""):
            self.assertTrue(self.killed)
        expect_detail = rospy.get_param("~expect_detail", "")
        if expect_detail:
            self.assertIn(expect_detail, self.result.detail)
        # nodes that must have outlived the killed one: each answers a service call
        for service in rospy.get_param("~alive_after", "").split():
            rospy.wait_for_service(service, timeout=5.0)

    def test_every_action_of_the_final_plan_succeeded(self):
        if str(rospy.get_param("~expect_goal", "true")).lower() != "true":
            return
        plan = self.dispatches[-1].plan_id
        ids = {m.action_id for m in self.dispatches if m.plan_id == plan}
        done = {f.action_id for f in self.feedback if f.plan_id == plan
                and f.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE}
        self.assertGreaterEqual(len(ids), rospy.get_param("~min_actions", 1))
        self.assertEqual(done, ids)

    def test_running_actions_of_a_given_up_plan_are_cancelled_and_answer_before_the_replan(self):
        dead = rospy.get_param("~kill_node", "").strip("/").split("/")[0]
        with self.lock:
            events = list(self.events)
        cancels = [m for kind, m in events if kind == "dispatch" and m.name == "cancel_action"]
        self.assertGreaterEqual(len(cancels), rospy.get_param("~min_cancels", 0))
        plans = []
        for kind, m in events:
            if kind == "dispatch" and m.plan_id not in plans and m.plan_id != 4242:
                plans.append(m.plan_id)
        for old, new in pairwise(plans):
            first_new = next(i for i, (k, m) in enumerate(events)
                             if k == "dispatch" and m.plan_id == new)
            before = events[:first_new]
            robot_of = {m.action_id: m.parameters[0].value for k, m in before
                        if k == "dispatch" and m.plan_id == old and m.name != "cancel_action"}
            ended = {m.action_id for k, m in before if k == "feedback" and m.plan_id == old
                     and m.status in (ActionFeedback.ACTION_FAILED,
                                      ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE,
                                      ActionFeedback.ACTION_PRECONDITION_FALSE)}
            cancelled = {m.action_id for k, m in before if k == "dispatch" and m.plan_id == old
                         and m.name == "cancel_action"}
            # nothing of the old plan is left running unannounced when the new one starts
            self.assertEqual(set(robot_of) - ended - cancelled, set(), "plan %d" % old)
            live = {a for a in cancelled if robot_of.get(a) != dead}
            self.assertEqual(live - ended, set(), "plan %d: cancelled, no answer" % old)

    def test_the_robot_of_a_dead_interface_gets_no_more_work(self):
        robot = rospy.get_param("~expect_excluded", "")
        if not robot:
            return
        excluded = rospy.get_param("/rosplan_problem_interface/excluded_objects", [])
        self.assertIn(robot, excluded)
        with self.lock:
            first_plan = min(m.plan_id for m in self.dispatches)
            later = [m for m in self.dispatches if m.plan_id > first_plan
                     and robot in [kv.value for kv in m.parameters]]
        self.assertEqual(later, [])

    def test_zz_an_action_for_one_robot_is_ignored_by_the_others(self):
        name = rospy.get_param("~foreign_action", "")
        if not name:
            return
        params = rospy.get_param("~foreign_params")          # "key=value key=value"
        msg = ActionDispatch(action_id=4242, plan_id=4242, name=name, duration=0.1,
                             parameters=[KeyValue(*kv.split("=")) for kv in params.split()])
        self.pub.publish(msg)
        deadline = rospy.get_time() + 5.0
        while rospy.get_time() < deadline:
            with self.lock:
                answered = [f for f in self.feedback if f.plan_id == 4242]
            if answered:
                break
            rospy.sleep(0.1)
        rospy.sleep(1.0)                 # room for a wrong second taker
        # the robot it is addressed to takes it (and, the mission being over, may find its
        # preconditions false); no other robot answers at all
        with self.lock:
            robots = sorted({{kv.key: kv.value for kv in f.information}.get("robot")
                             for f in self.feedback if f.plan_id == 4242})
        self.assertEqual(robots, [rospy.get_param("~served_by")])


if __name__ == "__main__":
    rospy.init_node("test_simulated_mission")
    rostest.rosrun("rosplan_multirobot", "simulated_mission", SimulatedMission)
