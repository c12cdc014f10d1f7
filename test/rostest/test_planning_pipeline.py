#!/usr/bin/env python3
"""planner interface -> parsing interface on sim1, plus the failure answers of both services."""
import os
import tempfile
import unittest

import actionlib
import rospy
import rosservice
from rosplan_dispatch_msgs.msg import (
    CompletePlan,
    EsterelPlan,
    EsterelPlanEdge,
    EsterelPlanNode,
    PlanAction,
    PlanGoal,
)
from rosplan_dispatch_msgs.srv import ParsingService, PlanningService
from std_msgs.msg import String
from std_srvs.srv import Empty

import rostest
from rosplan_multirobot.pddl import load_domain
from rosplan_multirobot.ros.convert.plan_conversion import graph_from_esterel

PLANNER = "/rosplan_planner_interface"
PARSER = "/rosplan_parsing_interface"


class PlanningPipelineTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_planning_pipeline")
        rospy.wait_for_service(PLANNER + "/planning_server_params", timeout=30)
        rospy.wait_for_service(PARSER + "/parse_plan_from_file", timeout=30)
        cls.plan = rospy.ServiceProxy(PLANNER + "/planning_server_params", PlanningService)
        cls.parse = rospy.ServiceProxy(PARSER + "/parse_plan_from_file", ParsingService)
        cls.problem_pub = rospy.Publisher("/rosplan_problem_interface/problem_instance", String,
                                          queue_size=1, latch=True)

    def _plan_and_parse(self, **request):
        self.assertTrue(self.plan(**request).plan_found)
        output = rospy.wait_for_message(PLANNER + "/planner_output", String, timeout=10)
        self.assertIn("LPG-td", output.data)
        rospy.sleep(0.5)   # the parser's subscription to planner_output delivers the new text
        self.assertTrue(self.parse(plan_path="").plan_parsed)
        plan = rospy.wait_for_message(PARSER + "/complete_plan", CompletePlan, timeout=10)
        graph = rospy.wait_for_message(PARSER + "/plan_graph", EsterelPlan, timeout=10)
        return plan, graph

    def test_1_lpg_plan_of_sim1_becomes_a_complete_plan_and_a_graph(self):
        plan, graph = self._plan_and_parse()
        actions = plan.plan
        self.assertGreaterEqual(len(actions), 6)
        self.assertEqual([a.action_id for a in actions], list(range(len(actions))))
        times = [a.dispatch_time for a in actions]
        self.assertEqual(times, sorted(times))
        goto = next(a for a in actions if a.name == "goto_waypoint")
        self.assertEqual([kv.key for kv in goto.parameters], ["v", "from", "to"])
        self.assertAlmostEqual(goto.duration, 10.0, places=3)
        close = next(a for a in actions if a.name == "close_door")
        self.assertEqual([kv.key for kv in close.parameters], ["v", "d", "w", "from", "to"])

        self.assertEqual(len(graph.nodes), 2 * len(actions) + 1)
        self.assertEqual(graph.nodes[0].node_type, EsterelPlanNode.PLAN_START)
        crossing = next(a.action_id for a in actions
                        if a.name == "goto_waypoint" and [kv.value for kv in a.parameters] == ["robot2", "wp5", "wp8"])
        interference = [(e.source_ids[0], e.sink_ids[0]) for e in graph.edges
                        if e.edge_type == EsterelPlanEdge.INTERFERENCE_EDGE]
        self.assertIn((2 * crossing + 2, 2 * close.action_id + 1), interference)
        dot = rospy.wait_for_message(PARSER + "/plan_graph_dot", String, timeout=10)
        self.assertTrue(dot.data.startswith("digraph plan {"))

    def test_2_missing_planner_answers_false_and_the_node_keeps_serving(self):
        self.assertFalse(self.plan(planner_command="/no/such/planner DOMAIN PROBLEM").plan_found)
        self.assertFalse(self.plan(problem_path="/no/such/problem.pddl").plan_found)
        self.assertTrue(self.plan().plan_found)

    def test_3_popf_output_file_is_parsed_with_the_seed_dependencies(self):
        self.assertTrue(self.parse(plan_path=rospy.get_param("/popf_seed_output")).plan_parsed)
        rospy.sleep(0.3)
        plan = rospy.wait_for_message(PARSER + "/complete_plan", CompletePlan, timeout=10)
        graph = rospy.wait_for_message(PARSER + "/plan_graph", EsterelPlan, timeout=10)
        self.assertEqual(len(plan.plan), 7)
        self.assertAlmostEqual(plan.plan[6].dispatch_time, 25.003, places=3)
        edges = {(e.source_ids[0], e.sink_ids[0]): e.edge_type for e in graph.edges}
        self.assertEqual(edges[(10, 11)], EsterelPlanEdge.INTERFERENCE_EDGE)   # 5's end -> 6's start
        self.assertEqual(edges[(2, 5)], EsterelPlanEdge.CONDITION_EDGE)        # 1's end -> 3's start
        self.assertEqual(edges[(11, 12)], EsterelPlanEdge.START_END_ACTION_EDGE)
        # the dispatcher's way back: message -> PlanGraph keeps steps and order
        domain = load_domain(rospy.get_param("/doors_domain"))
        back = graph_from_esterel(domain, graph)
        self.assertEqual([s.name for s in back.steps], [a.name for a in plan.plan])
        self.assertEqual(back.steps[5].args, ("robot1", "b", "wp6", "wp5", "wp8"))
        self.assertTrue(back.ordered_before(10, 11) and not back.ordered_before(1, 3))
        self.assertAlmostEqual(back.critical_path_length(), 35.0, places=3)

    def test_4_unreadable_plan_path_answers_false(self):
        self.assertFalse(self.parse(plan_path="/no/such/plan.txt").plan_parsed)

    def test_4b_a_plan_file_outside_the_plan_roots_is_not_read(self):
        with open(rospy.get_param("/popf_seed_output")) as stream:
            text = stream.read()
        with tempfile.TemporaryDirectory() as outside:   # not a plan root of planning.launch
            path = os.path.join(outside, "plan.txt")
            with open(path, "w") as stream:
                stream.write(text)
            self.assertFalse(self.parse(plan_path=path).plan_parsed)
        self.assertTrue(self.parse(plan_path=rospy.get_param("/popf_seed_output")).plan_parsed)

    def test_5_problem_from_the_problem_topic(self):
        with open(rospy.get_param("/sim1_problem")) as stream:
            text = stream.read()
        self.problem_pub.publish(String(data=text.replace("(robot_at robot2 wp10)", "(robot_at robot2 wp8)")))
        rospy.sleep(0.5)
        self.assertTrue(self.plan(use_problem_topic=True).plan_found)
        output = rospy.wait_for_message(PLANNER + "/planner_output", String, timeout=10)
        self.assertNotIn("WP10", output.data.split("; MakeSpan")[-1])

    def test_6_bare_service_names_are_empty_services_as_on_master(self):
        names = {PLANNER + "/planning_server": "std_srvs/Empty",
                 PLANNER + "/planning_server_params": "rosplan_dispatch_msgs/PlanningService",
                 PARSER + "/parse_plan": "std_srvs/Empty",
                 PARSER + "/parse_plan_from_file": "rosplan_dispatch_msgs/ParsingService"}
        self.assertEqual({n: rosservice.get_service_type(n) for n in names}, names)
        rospy.ServiceProxy(PLANNER + "/planning_server", Empty)()
        output = rospy.wait_for_message(PLANNER + "/planner_output", String, timeout=10)
        self.assertIn("LPG-td", output.data)
        rospy.sleep(0.5)
        rospy.ServiceProxy(PARSER + "/parse_plan", Empty)()
        plan = rospy.wait_for_message(PARSER + "/complete_plan", CompletePlan, timeout=10)
        self.assertGreaterEqual(len(plan.plan), 6)

    def test_7_a_failure_behind_an_empty_service_is_an_error_answer(self):
        rospy.set_param(PLANNER + "/planner_command", "/no/such/planner DOMAIN PROBLEM")
        try:
            with self.assertRaises(rospy.ServiceException):
                rospy.ServiceProxy(PLANNER + "/planning_server", Empty)()
        finally:
            rospy.set_param(PLANNER + "/planner_command", "lpg")

    def test_8_start_planning_is_the_planning_service_as_an_action(self):
        client = actionlib.SimpleActionClient(PLANNER + "/start_planning", PlanAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(20)))
        client.send_goal(PlanGoal())
        self.assertTrue(client.wait_for_result(rospy.Duration(60)))
        self.assertEqual(client.get_state(), actionlib.GoalStatus.SUCCEEDED)
        self.assertIn("plan found for", client.get_result().result_status)
        # a goal is a request like any other: a command that is not a configured planner is refused
        client.send_goal(PlanGoal(planner_command="touch /tmp/never DOMAIN PROBLEM"))
        self.assertTrue(client.wait_for_result(rospy.Duration(30)))
        self.assertEqual(client.get_state(), actionlib.GoalStatus.ABORTED)
        self.assertIn("is not a configured planner", client.get_result().result_status)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_planning_pipeline", PlanningPipelineTest)
