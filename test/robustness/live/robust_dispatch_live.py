#!/usr/bin/env python3
"""The planning and dispatch nodes under bad requests and trouble, live (dispatch.test):

1. requests to the planner, problem and parsing interfaces: commands and paths outside the
   configured ones refused (accepted by a node with ~trust_requests), plans over the parser's
   bounds refused, nothing written or published (dispatch_cases.py);
2. a mission whose goal already holds succeeds without the planner being asked;
3. an action interface supersedes its running action only for a newer plan's dispatch that is
   its own (its action name and its robot), never for another robot's or another action's;
   3b. a plan whose duration overflows the float32 of the messages is refused, the next valid
   plan is the one a new subscriber gets and the one dispatched, and the plan before it,
   published again, is refused by the dispatcher as older than the last one parsed;
4. a node of the dispatcher's ~required_nodes killed mid-plan ends the plan with the reason, and
   while it is dead no plan is dispatched;
5. the knowledge base killed mid-plan ends the plan with the reason, no traceback.

The knowledge base is restored to seed simulation 1 between the cases that change it; the last
case kills it."""
import os
import signal
import subprocess
import sys
import threading
import time
import unittest

import rospy
from diagnostic_msgs.msg import KeyValue
from std_msgs.msg import String
from std_srvs.srv import Empty

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dispatch_cases import (  # noqa: E402
    PARSER,
    PLANNER,
    ROOT,
    SEED_PLAN,
    PlanningClient,
    planning_targets,
)
from kb_cases import KnowledgeBaseClient, U  # noqa: E402
from param_cases import param_target, problem_file_target  # noqa: E402
from probe import Outcome, RosoutWatch, call_with_deadline, run_case, serialised  # noqa: E402
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, CompletePlan  # noqa: E402
from rosplan_dispatch_msgs.srv import DispatchService  # noqa: E402

import rostest  # noqa: E402
from rosplan_multirobot.pddl import load_domain, load_problem  # noqa: E402
from rosplan_multirobot.planning.readers import read_plan_output  # noqa: E402
from rosplan_multirobot.planning.steps import to_plan_steps  # noqa: E402
from rosplan_multirobot.ros.convert.plan_conversion import complete_plan  # noqa: E402
from rosplan_multirobot.srv import DispatchReport, RunMission  # noqa: E402

DISPATCHER = "/rosplan_plan_dispatcher/"
F = ActionFeedback
ENDS = (F.ACTION_SUCCEEDED_TO_GOAL_STATE, F.ACTION_FAILED, F.ACTION_PRECONDITION_FALSE)


def key(item):
    return (item.attribute_name,) + tuple(v.value for v in item.values)


def sim1_plan(plan_id: int) -> CompletePlan:
    domain = load_domain(os.path.join(ROOT, "domains/doors/domain.pddl"))
    problem = load_problem(os.path.join(ROOT, "domains/doors/sim1.pddl"), domain)
    with open(os.path.join(ROOT, "test/unit/data/plans/doors_sim1_popf.plan")) as f:
        steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
    return complete_plan(domain, steps, plan_id=plan_id)


def goto(plan_id: int, action_id: int, robot: str, origin: str, to: str) -> ActionDispatch:
    return ActionDispatch(plan_id=plan_id, action_id=action_id, name="goto_waypoint", duration=30.0,
                          parameters=[KeyValue("v", robot), KeyValue("from", origin), KeyValue("to", to)])


def wait_until(test, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if test():
            return True
        time.sleep(0.05)
    return test()


class Feedback:
    """Every ActionFeedback on one topic, by (plan_id, action_id)."""

    def __init__(self, topic: str) -> None:
        self.lock = threading.Lock()
        self.got = []
        rospy.Subscriber(topic, F, self._got, queue_size=200)

    def _got(self, msg: F) -> None:
        with self.lock:
            self.got.append((msg.plan_id, msg.action_id, msg.status))

    def statuses(self, plan_id: int, action_id=None):
        with self.lock:
            return [s for p, a, s in self.got if p == plan_id and action_id in (None, a)]

    def wait(self, test, timeout: float) -> bool:
        return wait_until(test, timeout)


class DispatchRobustness(unittest.TestCase):
    revived = None      # the required node started again by this test (it stops it)

    @classmethod
    def setUpClass(cls):
        rospy.init_node("robust_dispatch_live")
        cls.watch = RosoutWatch()
        cls.client = PlanningClient(rospy.get_param("~run_dir"))
        cls.kb = KnowledgeBaseClient()
        cls.initial = {key(k): k for k in cls.kb.props("").attributes}
        cls.feedback = Feedback("/kcl_rosplan/action_feedback")
        cls.robust_feedback = Feedback("/robust/action_feedback")
        cls.dispatches = []
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, cls.dispatches.append)
        cls.plan_pub = rospy.Publisher("/rosplan_parsing_interface/complete_plan", CompletePlan,
                                       queue_size=1, latch=True)
        cls.robust_pub = rospy.Publisher("/robust/action_dispatch", ActionDispatch, queue_size=10)
        for name in ("dispatch_plan", "dispatch_report"):
            rospy.wait_for_service(DISPATCHER + name, timeout=30)
        rospy.wait_for_service("/rosplan_mission/run_mission", timeout=30)
        cls.report = rospy.ServiceProxy(DISPATCHER + "dispatch_report", DispatchReport)
        rospy.sleep(0.5)

    @classmethod
    def tearDownClass(cls):
        if cls.revived is not None:
            os.killpg(cls.revived.pid, signal.SIGTERM)
            cls.revived.wait(10)

    def restore_seed_state(self):
        now = {key(k): k for k in self.kb.props("").attributes}
        remove = [k for n, k in now.items() if n not in self.initial]
        add = [k for n, k in self.initial.items() if n not in now]
        if remove or add:
            self.assertTrue(self.kb.update_array([U.REMOVE_KNOWLEDGE] * len(remove)
                                                 + [U.ADD_KNOWLEDGE] * len(add), remove + add).success)

    def test_1_planning_requests(self):
        results = []
        for target in planning_targets(self.client):
            results += [run_case(target, c, self.watch) for c in target.cases]
        wrong = ["%s: %s (%s)" % (r.case.name, r.outcome.value, r.detail) for r in results
                 if r.outcome is not (Outcome.ACCEPTED if r.case.accept else Outcome.CLEAR_ERROR)]
        self.assertEqual(wrong, [], "\n".join(wrong))
        self.assertEqual(len(results), 28)

    def test_1b_planner_parameters_and_foreign_files(self):
        results = []
        for target in (param_target(self.client), problem_file_target(self.client)):
            results += [run_case(target, c, self.watch) for c in target.cases]
        wrong = ["%s: %s (%s)" % (r.case.name, r.outcome.value, r.detail) for r in results
                 if r.outcome is not (Outcome.ACCEPTED if r.case.accept else Outcome.CLEAR_ERROR)]
        self.assertEqual(wrong, [], "\n".join(wrong))
        self.assertEqual(len(results), 24)
        self.assertFalse(os.path.exists(os.path.join(self.client.outside, "written_by_a_parameter")))

    def test_2_a_goal_that_already_holds_succeeds_without_the_planner(self):
        goals = list(self.kb.goals("").attributes)
        report = self.client.report
        held = self.initial[("robot_at", "robot1", "wp1")]
        self.assertTrue(self.kb.update_array([U.REMOVE_GOAL] * len(goals) + [U.ADD_GOAL],
                                             goals + [held]).success)
        try:
            before_report, before_plans = serialised(report()), self.client.published()
            dispatched = len(self.dispatches)
            answer, error, hung = call_with_deadline(
                rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission), 30.0)
            self.assertFalse(hung, "run_mission did not answer within 30 s")
            self.assertIsNone(error)
            self.assertTrue(answer.success and answer.goal_achieved, answer)
            self.assertEqual(answer.replans, 0)
            self.assertEqual(serialised(report()), before_report, "the planner was asked")
            self.assertEqual(self.client.published(), before_plans, "a plan was parsed")
            self.assertEqual(len(self.dispatches), dispatched)
        finally:
            self.assertTrue(self.kb.update_array([U.REMOVE_GOAL, *([U.ADD_GOAL] * len(goals))],
                                                 [held] + goals).success)

    def test_3_supersede_only_for_a_dispatch_the_interface_serves(self):
        fb = self.robust_feedback
        self.assertTrue(fb.wait(lambda: self.robust_pub.get_num_connections() > 0, 20.0))
        self.robust_pub.publish(goto(5, 0, "robot1", "wp1", "wp3"))
        self.assertTrue(fb.wait(lambda: F.ACTION_ENABLED in fb.statuses(5, 0), 10.0),
                        "robot1's interface did not take plan 5's action")
        # a newer plan's dispatches for another robot and for an action it does not serve
        self.robust_pub.publish(goto(6, 0, "robot2", "wp0", "wp5"))
        self.robust_pub.publish(ActionDispatch(plan_id=6, action_id=1, name="open_door", duration=5.0,
                                               parameters=[KeyValue("v", "robot1"), KeyValue("d", "b")]))
        rospy.sleep(1.5)
        self.assertEqual(fb.statuses(5, 0), [F.ACTION_ENABLED], "plan 5's action was superseded")
        # a newer plan's dispatch for this robot and action: that one supersedes
        self.robust_pub.publish(goto(7, 0, "robot1", "wp3", "wp4"))
        self.assertTrue(fb.wait(lambda: F.ACTION_FAILED in fb.statuses(5, 0), 5.0),
                        "plan 7's own dispatch did not supersede plan 5's action")
        cancel = goto(7, 0, "robot1", "wp3", "wp4")
        cancel.name = "cancel_action"
        self.robust_pub.publish(cancel)

    def test_3b_a_plan_the_wire_cannot_carry_is_refused_and_the_next_one_dispatched(self):
        # issue 31: after plan A, a plan with duration [1e308] failed inside rospy's publish and
        # left the latched publisher broken: plan B was "parsed" but never sent, and
        # dispatch_plan ran A. Now the bad plans are error answers, B is the plan on the topic
        # and the one dispatched, and A (published again by hand) is refused as older than B.
        c, last_id = self.client, PARSER + "last_plan_id"
        self.assertTrue(c.parse(plan_path=SEED_PLAN).plan_parsed)
        a_id = rospy.get_param(last_id)
        for name, duration in (("float32_overflow.plan", "1e308"), ("float32_just_over.plan", "1e39")):
            bad = c.plan_file(name, "0.000: (goto_waypoint robot1 wp1 wp3) [%s]\n" % duration)
            self.assertFalse(c.parse(plan_path=bad).plan_parsed, name)
        # the reproduction: the line as planner output, then ~parse_plan
        output = rospy.Publisher(PLANNER + "planner_output", String, queue_size=1)
        self.assertTrue(wait_until(lambda: output.get_num_connections() > 0, 10.0))
        output.publish(String(data="0.000: (move rover1 waypoint6 waypoint7) [1e39]\n"
                                   "0.000: (goto_waypoint robot1 wp1 wp3) [1e39]\n"))
        with self.assertRaises(rospy.ServiceException):
            rospy.ServiceProxy(PARSER + "parse_plan", Empty)()
        self.assertEqual(rospy.get_param(last_id), a_id, "a refused plan took an id")
        good = c.plan_file("after_the_overflow.plan", "0.000: (goto_waypoint robot1 wp1 wp3) [10.000]\n")
        self.assertTrue(c.parse(plan_path=good).plan_parsed)
        b_id = rospy.get_param(last_id)
        self.assertGreater(b_id, a_id)
        # a subscriber arriving now gets B from the latched publisher
        fresh = []
        sub = rospy.Subscriber(PARSER + "complete_plan", CompletePlan, fresh.append)
        self.assertTrue(wait_until(lambda: bool(fresh), 10.0), "no plan for a new subscriber")
        sub.unregister()
        self.assertEqual([(d.plan_id, d.name) for d in fresh[-1].plan], [(b_id, "goto_waypoint")])
        self.restore_seed_state()
        try:
            answer, error, hung = call_with_deadline(
                rospy.ServiceProxy(DISPATCHER + "dispatch_plan", DispatchService), 40.0)
            self.assertFalse(hung or error, error)
            report = self.report()
            self.assertEqual((report.plan_id, report.outcome), (b_id, "succeeded"), report)
            self.assertTrue(answer.success)
            self.assertEqual([(d.action_id, d.name) for d in self.dispatches if d.plan_id == b_id],
                             [(0, "goto_waypoint")])
            self.assertEqual([d for d in self.dispatches if d.plan_id == a_id], [])
            # the dispatcher side: plan A again on the topic is older than B, the last parsed
            self.restore_seed_state()
            self.plan_pub.publish(sim1_plan(a_id))
            rospy.sleep(0.5)
            answer, error, hung = call_with_deadline(
                rospy.ServiceProxy(DISPATCHER + "dispatch_plan", DispatchService), 20.0)
            self.assertFalse(hung or error or answer.success)
            report = self.report()
            self.assertEqual((report.outcome, report.failure_kind), ("failed", "configuration"))
            self.assertIn("id %d) is older than plan %d, the last one" % (a_id, b_id), report.reason)
            self.assertEqual([d for d in self.dispatches if d.plan_id == a_id], [])
        finally:
            self.restore_seed_state()

    def dispatch_and_kill(self, plan_id: int, node: str):
        """Dispatch sim1's plan, kill `node` once an action runs: (answer, seconds from the kill,
        report)."""
        self.restore_seed_state()
        self.plan_pub.publish(sim1_plan(plan_id))
        rospy.sleep(0.5)
        box = {}
        worker = threading.Thread(target=lambda: box.setdefault(
            "answer", rospy.ServiceProxy(DISPATCHER + "dispatch_plan", DispatchService)()), daemon=True)
        worker.start()
        self.assertTrue(self.feedback.wait(lambda: F.ACTION_ENABLED in self.feedback.statuses(plan_id), 15.0),
                        "no action of plan %d started" % plan_id)
        subprocess.run(["rosnode", "kill", node], check=False, timeout=20,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        killed = time.monotonic()
        worker.join(30.0)
        self.assertFalse(worker.is_alive(), "dispatch_plan still running 30 s after %s died" % node)
        return box["answer"], time.monotonic() - killed

    def test_4_a_dead_required_node_ends_the_plan_with_the_reason(self):
        answer, seconds = self.dispatch_and_kill(41, "/doomed_node")
        self.assertFalse(answer.success)
        self.assertLess(seconds, 15.0)
        report = self.report()
        self.assertEqual((report.plan_id, report.outcome, report.failure_kind), (41, "failed", "node_lost"))
        self.assertIn("required node /doomed_node is dead", report.reason)
        # the robot's late answers to the cancelled actions, before the state is restored
        enabled = lambda: self.feedback.statuses(41).count(F.ACTION_ENABLED)  # noqa: E731
        ended = lambda: sum(self.feedback.statuses(41).count(s) for s in ENDS)  # noqa: E731
        self.feedback.wait(lambda: ended() >= enabled(), 15.0)
        # while it is dead no plan is dispatched at all
        self.restore_seed_state()
        self.plan_pub.publish(sim1_plan(43))
        rospy.sleep(0.5)
        answer, error, hung = call_with_deadline(
            rospy.ServiceProxy(DISPATCHER + "dispatch_plan", DispatchService), 20.0)
        self.assertFalse(hung or error or answer.success)
        report = self.report()
        self.assertEqual((report.plan_id, report.outcome, report.failure_kind), (43, "failed", "node_lost"))
        self.assertIn("required node /doomed_node is dead", report.reason)
        self.assertEqual([d.action_id for d in self.dispatches if d.plan_id == 43], [])
        # back up, plans dispatch again (the next case needs it)
        self.__class__.revived = subprocess.Popen(
            ["rosrun", "rosplan_multirobot", "world_server", "__name:=doomed_node",
             "_world:=" + os.path.join(ROOT, "worlds", "doors.yaml")],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        rospy.wait_for_service("/doomed_node/get_waypoints", timeout=30)
        rospy.sleep(3.0)    # the dispatcher's watch pings it alive (every ~liveness_period)

    def test_5_a_dead_knowledge_base_ends_the_plan_with_the_reason(self):
        mark = self.watch.mark()
        answer, seconds = self.dispatch_and_kill(42, "/rosplan_knowledge_base")
        self.assertFalse(answer.success)
        self.assertLess(seconds, 20.0)
        report = self.report()
        self.assertEqual((report.plan_id, report.outcome, report.failure_kind),
                         (42, "failed", "knowledge_base"))
        self.assertIn("unreadable for", report.reason)
        tracebacks = [m.msg[:300] for m in self.watch.since(mark)
                      if "Traceback" in m.msg and m.name == "/rosplan_plan_dispatcher"]
        self.assertEqual(tracebacks, [])


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "robust_dispatch_live", DispatchRobustness)
