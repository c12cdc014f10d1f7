#!/usr/bin/env python3
"""ROSPlan's package and node type names in front of this project's nodes (upstream_packages.test):
the four upstream packages are found, each node was started by its upstream node type and runs
the project's node in the type's mode, every ROSPlan topic and service carries the upstream type
name (rostopic type / rosservice type: rosplan_dispatch_msgs/ActionDispatch, not this project's
name), upstream's service sequence runs the plan to the goal on upstream-style interfaces, the
EsterelPlan on plan_topic is master's construction (its names and edges), and a subscriber joining
after the plan gets its last dispatch (latched, as upstream's)."""
import os
import threading
import unittest
from xmlrpc.client import ServerProxy

import rosgraph
import rospkg
import rospy
import rosservice
import rostopic
from rosplan_dispatch_msgs.msg import (
    ActionDispatch,
    ActionFeedback,
    EsterelPlan,
    EsterelPlanEdge,
    EsterelPlanNode,
)
from rosplan_dispatch_msgs.srv import DispatchService
from std_srvs.srv import Empty

import rostest

DISPATCH = "/rosplan_plan_dispatcher/action_dispatch"
FEEDBACK = "/rosplan_plan_dispatcher/action_feedback"
PROBLEM = "/rosplan_problem_interface/problem_generation_server"
PLANNING = "/rosplan_planner_interface/planning_server"
PARSING = "/rosplan_parsing_interface/parse_plan"
DISPATCHER = "/rosplan_plan_dispatcher/dispatch_plan"

# node -> (this project's script its upstream node type runs, arguments the type adds)
NODE_PROCESSES = {
    "/rosplan_knowledge_base": ("rosplan_knowledge_base", ()),
    "/rosplan_problem_interface": ("rosplan_problem_interface", ()),
    "/rosplan_planner_interface": ("rosplan_planner_interface", ()),
    "/rosplan_parsing_interface": ("rosplan_parsing_interface", ("_plan_topic_type:=esterel",)),
    "/rosplan_plan_dispatcher": ("rosplan_plan_dispatcher", ("_dispatch_mode:=graph", "_plan_topic_type:=esterel",
                                                      "_latch_action_dispatch:=true")),
}
# topic -> the type name ROSPlan master's nodes use for it
TOPIC_TYPES = {
    DISPATCH: "rosplan_dispatch_msgs/ActionDispatch",
    FEEDBACK: "rosplan_dispatch_msgs/ActionFeedback",
    # pddl_esterel_plan_parser: the EsterelPlan on plan_topic, as upstream's (its ParsingInterfaceTests
    # Test6 subscribes so), and the esterel dispatcher reads it there
    "/rosplan_parsing_interface/complete_plan": "rosplan_dispatch_msgs/EsterelPlan",
    "/rosplan_knowledge_base/status/update": "rosplan_knowledge_msgs/StatusUpdate",
    "/rosplan_problem_interface/problem_instance": "std_msgs/String",
    "/rosplan_planner_interface/planner_output": "std_msgs/String",
}
SERVICE_TYPES = {
    "/rosplan_knowledge_base/domain/name": "rosplan_knowledge_msgs/GetDomainNameService",
    "/rosplan_knowledge_base/domain/operator_details": "rosplan_knowledge_msgs/GetDomainOperatorDetailsService",
    "/rosplan_knowledge_base/update": "rosplan_knowledge_msgs/KnowledgeUpdateService",
    "/rosplan_knowledge_base/update_array": "rosplan_knowledge_msgs/KnowledgeUpdateServiceArray",
    "/rosplan_knowledge_base/query_state": "rosplan_knowledge_msgs/KnowledgeQueryService",
    "/rosplan_knowledge_base/state/instances": "rosplan_knowledge_msgs/GetInstanceService",
    "/rosplan_knowledge_base/state/propositions": "rosplan_knowledge_msgs/GetAttributeService",
    "/rosplan_problem_interface/problem_generation_server_params": "rosplan_dispatch_msgs/ProblemService",
    "/rosplan_planner_interface/planning_server_params": "rosplan_dispatch_msgs/PlanningService",
    "/rosplan_parsing_interface/parse_plan_from_file": "rosplan_dispatch_msgs/ParsingService",
    DISPATCHER: "rosplan_dispatch_msgs/DispatchService",
    PROBLEM: "std_srvs/Empty",
}


class UpstreamPackages(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_upstream_packages")
        cls.lock = threading.Lock()
        cls.dispatches, cls.feedback = [], []
        rospy.Subscriber(DISPATCH, ActionDispatch, cls.keep(cls.dispatches), queue_size=100)
        rospy.Subscriber(FEEDBACK, ActionFeedback, cls.keep(cls.feedback), queue_size=100)
        for name in (PROBLEM, PLANNING, PARSING, DISPATCHER):
            rospy.wait_for_service(name, timeout=60)

    @classmethod
    def keep(cls, store):
        def cb(msg):
            with cls.lock:
                store.append(msg)
        return cb

    def test_0_the_four_upstream_packages_are_found_in_this_workspace(self):
        rp = rospkg.RosPack()
        project = os.path.realpath(rp.get_path("rosplan_multirobot"))
        for pkg in ("rosplan_knowledge_base", "rosplan_planning_system", "rosplan_dispatch_msgs",
                    "rosplan_knowledge_msgs"):
            self.assertEqual(os.path.realpath(rp.get_path(pkg)), os.path.join(project, "upstream", pkg))

    def test_1_each_node_runs_the_project_node_in_its_types_mode(self):
        """The process behind each upstream node type is the project's node (the wrapper exec'd
        it), with the type's mode on its command line."""
        master = rosgraph.Master("/test_upstream_packages")
        for node, (script, mode_args) in NODE_PROCESSES.items():
            code, _, pid = ServerProxy(master.lookupNode(node)).getPid("/test_upstream_packages")
            self.assertEqual(code, 1, node)
            with open("/proc/%d/cmdline" % pid, "rb") as f:
                argv = f.read().decode().split("\0")
            self.assertTrue(any(a.endswith("/scripts/" + script) for a in argv), (node, argv))
            self.assertTrue(all(a in argv for a in mode_args), (node, argv))
        # upstream's simulatedAction nodes (upstream_plan_dispatch.test) are the project's too
        for node in rospy.get_param("~simulated_action_nodes", []):
            code, _, pid = ServerProxy(master.lookupNode(node)).getPid("/test_upstream_packages")
            with open("/proc/%d/cmdline" % pid, "rb") as f:
                argv = f.read().decode().split("\0")
            self.assertTrue(any(a.endswith("/scripts/upstream_simulated_action") for a in argv), (node, argv))
        # the dispatcher's mode comes from its executable (pddl_esterel_plan_dispatcher), as upstream's
        self.assertEqual(rospy.get_param("/rosplan_plan_dispatcher/dispatch_mode"), "graph")

    def test_2_topics_and_services_carry_the_upstream_type_names(self):
        deadline = rospy.get_time() + 10.0
        master = rosgraph.Master("/test_upstream_packages")
        while True:
            published = dict(master.getTopicTypes())
            if all(t in published for t in TOPIC_TYPES) or rospy.get_time() > deadline:
                break
            rospy.sleep(0.2)
        self.assertEqual({t: published.get(t) for t in TOPIC_TYPES}, TOPIC_TYPES)
        self.assertEqual({s: rosservice.get_service_type(s) for s in SERVICE_TYPES}, SERVICE_TYPES)
        # what `rostopic echo` and `rosservice call` do: load the class by the name on the wire
        for topic, name in TOPIC_TYPES.items():
            cls, _, _ = rostopic.get_topic_class(topic)
            self.assertEqual(cls._type, name)
        for service, name in SERVICE_TYPES.items():
            self.assertEqual(rosservice.get_service_class_by_name(service)._type, name)
        answer = rosservice.get_service_class_by_name("/rosplan_knowledge_base/domain/name")
        self.assertEqual(rospy.ServiceProxy("/rosplan_knowledge_base/domain/name", answer)().domain_name,
                         "turtlebot_doors")

    def test_3_upstreams_service_sequence_runs_the_plan_to_the_goal(self):
        for name in (PROBLEM, PLANNING, PARSING):      # PlanDispatchTests' sequence
            rospy.ServiceProxy(name, Empty)()
            rospy.sleep(0.8)
        res = rospy.ServiceProxy(DISPATCHER, DispatchService)()
        self.assertTrue(res.success)
        self.assertTrue(res.goal_achieved)
        with self.lock:
            ids = sorted({m.action_id for m in self.dispatches if m.name != "cancel_action"})
            statuses = [f.status for f in self.feedback]
        self.assertGreaterEqual(len(ids), 6)
        self.assertEqual(statuses.count(ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE), len(ids))
        self.assertNotIn(ActionFeedback.ACTION_FAILED, statuses)

    def test_3b_the_esterel_plan_on_plan_topic_is_built_by_masters_rules(self):
        """pddl_esterel_plan_parser's EsterelPlan is master's construction (its ParsingInterfaceTests
        Test6 counts master's edges): master's node and edge names, a start_end edge bounded by the
        action's duration, an edge into every action node; ~plan_graph keeps this project's graph."""
        plan = rospy.wait_for_message("/rosplan_parsing_interface/complete_plan", EsterelPlan, timeout=10)
        own = rospy.wait_for_message("/rosplan_parsing_interface/plan_graph", EsterelPlan, timeout=10)
        self.assertGreater(len(plan.nodes), 1, "test_3 parsed no plan")
        self.assertEqual([n.node_id for n in plan.nodes], list(range(len(plan.nodes))))
        self.assertEqual([n.node_id for n in own.nodes], [n.node_id for n in plan.nodes])
        for node in plan.nodes[1:]:
            suffix = "_start" if node.node_type == EsterelPlanNode.ACTION_START else "_end"
            self.assertEqual(node.name, node.action.name + suffix)
            self.assertTrue(node.edges_in, "node %d (%s) has no edge in" % (node.node_id, node.name))
        self.assertEqual([e.edge_name for e in plan.edges], ["edge_%d" % i for i in range(len(plan.edges))])
        for edge in plan.edges:
            if edge.edge_type == EsterelPlanEdge.START_END_ACTION_EDGE:
                duration = plan.nodes[edge.sink_ids[0]].action.duration or 0.001
                self.assertAlmostEqual(edge.duration_upper_bound, duration, places=6)
        self.assertNotEqual([e.edge_name for e in own.edges], [e.edge_name for e in plan.edges])

    def test_4_a_subscriber_joining_after_the_plan_gets_the_last_dispatch(self):
        """action_dispatch is latched, as upstream's (its PlanDispatchTests Test2 subscribes
        after a plan whose goal already held and expects the previous plan's last dispatch)."""
        with self.lock:
            last = self.dispatches[-1] if self.dispatches else None
        self.assertIsNotNone(last, "test_3 dispatched nothing")
        late = rospy.wait_for_message(DISPATCH, ActionDispatch, timeout=10)
        self.assertEqual((late.plan_id, late.action_id, late.name), (last.plan_id, last.action_id, last.name))
        self.assertEqual(late._connection_header.get("latching"), "1")

    def test_5_each_simulated_action_latches_its_last_feedback(self):
        """upstream's RPActionInterface latches its feedback: its PlanDispatchTests Test3 counts one
        message per interface from a subscriber that joins after the plan."""
        nodes = rospy.get_param("~simulated_action_nodes", [])
        if not nodes:
            self.skipTest("no simulatedAction node in this launch")
        senders = {}

        def first_of_each(msg):
            senders.setdefault(msg._connection_header["callerid"], msg)
        sub = rospy.Subscriber(FEEDBACK, ActionFeedback, first_of_each)
        deadline = rospy.get_time() + 10.0
        while rospy.get_time() < deadline and set(senders) != set(nodes):
            rospy.sleep(0.1)
        sub.unregister()
        self.assertEqual(set(senders), set(nodes))
        self.assertTrue(all(m.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE for m in senders.values()))


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_upstream_packages", UpstreamPackages)
