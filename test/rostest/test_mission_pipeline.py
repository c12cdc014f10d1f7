#!/usr/bin/env python3
"""sim1 through the real nodes: problem generation -> LPG -> parsing -> multirobot dispatch to a
fake robot, by hand and through rosplan_mission's ~run_mission (a failed action replans; an
unreachable goal ends the mission with a reported failure).

Every test starts from sim1's initial state and goal (the KB is put back through update_array).
"""
import sys
import threading
import unittest

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, CompletePlan
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService, PlanningService, ProblemService
from rosplan_knowledge_msgs.srv import (
    GetAttributeService,
    KnowledgeUpdateServiceArray,
    KnowledgeUpdateServiceArrayRequest,
)

import rostest
from rosplan_multirobot.msg import MissionStatus
from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.ros.convert.knowledge_msgs import fact_item, parameter_names
from rosplan_multirobot.srv import RunMission

KB = "/rosplan_knowledge_base"
SCALE = 0.1          # fake robot time_scale: a 10 s goto takes 1 s
SLACK = 0.05         # two topics from two nodes: receipt order may differ by a few ms
UNREACHABLE = ("lock", "a", "wp0", "wp1", "wp2")   # static predicate: no action can add it
LPG_SIM1 = {
    ("goto_waypoint", "robot1", "wp1", "wp6"), ("goto_waypoint", "robot2", "wp0", "wp5"),
    ("open_door", "robot1", "b", "wp6", "wp5", "wp8"), ("goto_waypoint", "robot2", "wp5", "wp8"),
    ("goto_waypoint", "robot2", "wp8", "wp10"), ("close_door", "robot1", "b", "wp6", "wp5", "wp8"),
}


def atoms(items):
    return {(k.attribute_name,) + tuple(v.value for v in k.values) for k in items}


class Recorder:
    """Receipt times of dispatches and feedback, keyed (plan_id, action_id)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.dispatched, self.succeeded, self.messages = {}, {}, {}
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, self.on_dispatch, queue_size=100)
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, self.on_feedback, queue_size=100)

    def on_dispatch(self, m):
        with self.lock:
            key = (m.plan_id, m.action_id)
            self.dispatched[key] = rospy.get_time()
            self.messages[key] = (m.name,) + tuple(kv.value for kv in m.parameters)

    def on_feedback(self, m):
        if m.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE:
            with self.lock:
                self.succeeded[(m.plan_id, m.action_id)] = rospy.get_time()

    def of_plan(self, plan_id):
        """{action tuple: (dispatch time, success time or None)} of one plan."""
        with self.lock:
            return {self.messages[k]: (t, self.succeeded.get(k)) for k, t in self.dispatched.items()
                    if k[0] == plan_id}


class MissionPipeline(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_mission_pipeline")
        cls.domain = load_domain(rospy.get_param("/sim1_domain"))
        cls.problem = load_problem(rospy.get_param("/sim1_problem"), cls.domain)
        for name in (KB + "/update_array", "/rosplan_problem_interface/problem_generation_server_params",
                     "/rosplan_planner_interface/planning_server_params",
                     "/rosplan_parsing_interface/parse_plan_from_file",
                     "/rosplan_plan_dispatcher/dispatch_plan", "/rosplan_mission/run_mission"):
            rospy.wait_for_service(name, timeout=30)
        cls.update = rospy.ServiceProxy(KB + "/update_array", KnowledgeUpdateServiceArray)
        cls.propositions = rospy.ServiceProxy(KB + "/state/propositions", GetAttributeService)
        cls.goals = rospy.ServiceProxy(KB + "/state/goals", GetAttributeService)
        cls.recorder = Recorder()
        cls.statuses = []
        rospy.Subscriber("/rosplan_mission/status", MissionStatus, cls.statuses.append, queue_size=20)
        rospy.sleep(0.5)

    def facts(self):
        return atoms(self.propositions("").attributes)

    def change(self, pairs):
        req = KnowledgeUpdateServiceArrayRequest()
        req.update_type = [t for t, _ in pairs]
        req.knowledge = [fact_item(a, parameter_names(self.domain.predicates[a[0]])) for _, a in pairs]
        if pairs:
            self.assertTrue(self.update(req).success)

    def reset_to_sim1(self):
        R = KnowledgeUpdateServiceArrayRequest
        now, want = self.facts(), set(self.problem.init.facts)
        goals_now = atoms(self.goals("").attributes)
        goals_want = {atom for _, atom in self.problem.goal.literals()}   # sim1's are positive
        self.change([(R.REMOVE_KNOWLEDGE, a) for a in sorted(now - want)]
                    + [(R.ADD_KNOWLEDGE, a) for a in sorted(want - now)]
                    + [(R.REMOVE_GOAL, a) for a in sorted(goals_now - goals_want)]
                    + [(R.ADD_GOAL, a) for a in sorted(goals_want - goals_now)])
        self.assertEqual(self.facts(), want)
        self.assertEqual(atoms(self.goals("").attributes), goals_want)

    def latest_plan(self):
        return rospy.wait_for_message("/rosplan_parsing_interface/complete_plan", CompletePlan, timeout=10)

    def assert_sim1_lpg_orderings(self, plan_id):
        run = self.recorder.of_plan(plan_id)
        self.assertEqual(set(run), LPG_SIM1)
        for action, (_, done) in run.items():
            self.assertIsNotNone(done, "%s never succeeded" % (action,))
        d = {a: t for a, (t, _) in run.items()}
        s = {a: t for a, (_, t) in run.items()}
        r1_first, r2_first = ("goto_waypoint", "robot1", "wp1", "wp6"), ("goto_waypoint", "robot2", "wp0", "wp5")
        opening = ("open_door", "robot1", "b", "wp6", "wp5", "wp8")
        crossing = ("goto_waypoint", "robot2", "wp5", "wp8")
        leaving = ("goto_waypoint", "robot2", "wp8", "wp10")
        closing = ("close_door", "robot1", "b", "wp6", "wp5", "wp8")
        self.assertLess(abs(d[r1_first] - d[r2_first]), 2 * SCALE)      # both first gotos together
        self.assertGreaterEqual(d[opening], s[r1_first] - SLACK)         # at wp6 before opening
        self.assertGreaterEqual(d[crossing], s[opening] - SLACK)         # door open before crossing
        self.assertGreaterEqual(d[crossing], s[r2_first] - SLACK)
        # the interference: closing removes connected(wp5, wp8), which crossing needs over all
        self.assertGreaterEqual(d[closing], s[crossing] - SLACK)
        self.assertGreater(d[closing] - d[crossing], 0.9 * 10 * SCALE)
        self.assertGreaterEqual(d[leaving], s[crossing] - SLACK)
        self.assertLess(abs(d[leaving] - d[closing]), 2 * SCALE)        # then both at once

    def test_1_by_hand_problem_plan_parse_dispatch(self):
        self.reset_to_sim1()
        problem = rospy.ServiceProxy("/rosplan_problem_interface/problem_generation_server_params", ProblemService)
        self.assertTrue(problem(problem_path="", problem_string_response=False).problem_generated)
        plan = rospy.ServiceProxy("/rosplan_planner_interface/planning_server_params", PlanningService)
        t0 = rospy.get_time()
        self.assertTrue(plan().plan_found)
        rospy.loginfo("LPG planned sim1 in %.2f s (service round trip)", rospy.get_time() - t0)
        rospy.sleep(0.3)   # the parser's subscription to planner_output delivers the new text
        self.assertTrue(rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan_from_file", ParsingService)("").plan_parsed)
        rospy.sleep(0.3)   # the dispatcher's subscription to complete_plan delivers the new plan
        message = self.latest_plan()
        self.assertEqual({(a.name,) + tuple(kv.value for kv in a.parameters) for a in message.plan}, LPG_SIM1)
        result = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", DispatchService)()
        self.assertTrue(result.success)
        self.assertTrue(result.goal_achieved)
        self.assert_sim1_lpg_orderings(message.plan[0].plan_id)
        facts = self.facts()
        self.assertIn(("robot_at", "robot2", "wp10"), facts)
        self.assertIn(("close", "b"), facts)

    def test_2_failed_action_replans_and_reaches_the_goal(self):
        self.reset_to_sim1()
        del self.statuses[:]
        rospy.set_param("/fake_robot/fail_once", "goto_waypoint robot2 wp5 wp8")
        result = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
        self.assertTrue(result.success, result.detail)
        self.assertTrue(result.goal_achieved)
        self.assertEqual(result.replans, 1)
        self.assertEqual(rospy.get_param("/fake_robot/fail_once"), "")   # the failure did happen
        rospy.sleep(0.3)
        attempts = [(s.attempt, s.stage, s.ok, s.goal_achieved, s.final) for s in self.statuses]
        self.assertEqual(attempts, [(0, "dispatch", False, False, False), (1, "dispatch", True, True, True)])
        # the failed attempt's status carries the dispatcher's reason (its ~dispatch_report)
        self.assertIn("(goto_waypoint robot2 wp5 wp8): ACTION_FAILED", self.statuses[0].detail)
        # the replan starts where the failure left the robots: robot2 at wp5, door b open
        second = self.latest_plan()
        self.assertEqual({(a.name,) + tuple(kv.value for kv in a.parameters) for a in second.plan}, {
            ("goto_waypoint", "robot2", "wp5", "wp8"), ("goto_waypoint", "robot2", "wp8", "wp10"),
            ("close_door", "robot1", "b", "wp6", "wp5", "wp8")})
        facts = self.facts()
        self.assertIn(("robot_at", "robot2", "wp10"), facts)
        self.assertIn(("close", "b"), facts)

    def test_3_unreachable_goal_ends_the_mission_with_a_reported_failure(self):
        self.reset_to_sim1()
        del self.statuses[:]
        R = KnowledgeUpdateServiceArrayRequest
        self.change([(R.ADD_GOAL, UNREACHABLE)])
        dispatched_before = len(self.recorder.dispatched)
        try:
            t0 = rospy.get_time()
            result = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
            took = rospy.get_time() - t0
        finally:
            self.change([(R.REMOVE_GOAL, UNREACHABLE)])
        self.assertFalse(result.success)
        self.assertFalse(result.goal_achieved)
        self.assertEqual(result.replans, 0)
        self.assertIn("planning", result.detail)
        self.assertLess(took, 25.0)    # the planner's timeout is 20 s; LPG gives up at once here
        rospy.sleep(0.3)
        self.assertEqual([(s.attempt, s.stage, s.ok, s.final) for s in self.statuses],
                         [(0, "planning", False, True)])
        self.assertEqual(len(self.recorder.dispatched), dispatched_before)   # nothing dispatched
        self.assertIn(("robot_at", "robot2", "wp0"), self.facts())          # nobody moved


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "mission_pipeline", MissionPipeline, sys.argv)
