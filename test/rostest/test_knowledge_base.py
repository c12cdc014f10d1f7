#!/usr/bin/env python3
"""Drives every rosplan_knowledge_base service (and the problem interface) through rospy clients."""
import os
import unittest

import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.srv import ProblemService
from rosplan_knowledge_msgs.msg import ExprBase, KnowledgeItem, StatusUpdate
from rosplan_knowledge_msgs.srv import (
    GetAttributeService,
    GetDomainAttributeService,
    GetDomainNameService,
    GetDomainOperatorDetailsService,
    GetDomainOperatorService,
    GetDomainPredicateDetailsService,
    GetDomainTypeService,
    GetInstanceService,
    GetMetricService,
    KnowledgeQueryService,
    KnowledgeUpdateService,
    KnowledgeUpdateServiceArray,
    SetNamedBool,
)
from std_msgs.msg import String
from std_srvs.srv import Empty

import rostest
from rosplan_multirobot.pddl import load_domain, parse_problem

KB = "/rosplan_knowledge_base/"
U = KnowledgeUpdateService._request_class


def fact(name, negative=False, **values):
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=name, is_negative=negative,
                         values=[KeyValue(key=k, value=v) for k, v in values.items()])


def srv(name, kind):
    rospy.wait_for_service(KB + name, timeout=30)
    return rospy.ServiceProxy(KB + name, kind)


class KnowledgeBaseTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_knowledge_base")

    def setUp(self):
        self.update = srv("update", KnowledgeUpdateService)
        self.update_array = srv("update_array", KnowledgeUpdateServiceArray)
        self.query = srv("query_state", KnowledgeQueryService)
        self.props = srv("state/propositions", GetAttributeService)

    def robot_at(self):
        return sorted((i.values[0].value, i.values[1].value) for i in self.props("robot_at").attributes)

    def test_01_domain_services(self):
        self.assertEqual(srv("domain/name", GetDomainNameService)().domain_name, "turtlebot_doors")
        types = srv("domain/types", GetDomainTypeService)()
        self.assertEqual(types.types, ["waypoint", "robot", "door"])       # declaration order
        self.assertEqual(set(types.super_types), {"object"})
        preds = {f.name: [(kv.key, kv.value) for kv in f.typed_parameters]
                 for f in srv("domain/predicates", GetDomainAttributeService)().items}
        self.assertEqual(preds["robot_at"], [("v", "robot"), ("wp", "waypoint")])
        funcs = srv("domain/functions", GetDomainAttributeService)().items
        self.assertEqual([f.name for f in funcs], ["distance"])
        ops = srv("domain/operators", GetDomainOperatorService)().operators
        self.assertEqual([o.name for o in ops], ["goto_waypoint", "open_door", "close_door"])
        names = [f.name for f in srv("domain/predicates", GetDomainAttributeService)().items]
        self.assertEqual(names, sorted(names))                        # by name, as upstream's map
        op = srv("domain/operator_details", GetDomainOperatorDetailsService)("close_door").op
        self.assertEqual(op.formula.name, "close_door")
        self.assertEqual([kv.key for kv in op.formula.typed_parameters], ["v", "d", "w", "from", "to"])
        self.assertEqual(sorted(f.name for f in op.at_start_del_effects), ["connected", "connected", "open"])
        self.assertEqual([f.name for f in op.at_end_add_effects], ["close"])
        self.assertEqual(sorted(f.name for f in op.at_start_simple_condition), ["lock", "open", "robot_at"])
        goto = srv("domain/operator_details", GetDomainOperatorDetailsService)("goto_waypoint").op
        self.assertEqual([f.name for f in goto.over_all_simple_condition], ["connected"])
        unknown = srv("domain/operator_details", GetDomainOperatorDetailsService)("fly").op
        self.assertEqual(unknown.formula.name, "")
        pd = srv("domain/predicate_details", GetDomainPredicateDetailsService)("unlock").predicate
        self.assertEqual([kv.value for kv in pd.typed_parameters], ["door", "waypoint", "waypoint", "waypoint"])

    def test_02_state_services(self):
        proxy = srv("state/instances", GetInstanceService)

        def inst(type_name, include_constants=False, include_subtypes=False):
            return proxy(type_name, include_constants, include_subtypes)
        self.assertEqual(inst("robot").instances, ["robot1", "robot2"])
        # declaration order (wp10 after wp9), as upstream's
        self.assertEqual(inst("waypoint").instances, ["wp%d" % i for i in range(11)])
        self.assertEqual(len(inst("").instances), 15)
        self.assertEqual(inst("no_such_type").instances, [])
        self.assertEqual(inst("object").instances, [])           # master: the type itself only
        self.assertEqual(len(inst("object", include_subtypes=True).instances), 15)
        self.assertEqual(self.robot_at(), [("robot1", "wp1"), ("robot2", "wp0")])
        self.assertEqual(len(self.props("").attributes), 56)
        funcs = srv("state/functions", GetAttributeService)("distance").attributes
        self.assertEqual(len(funcs), 50)      # 46 connected pairs + both ways across doors a, b
        self.assertEqual(srv("state/timed_knowledge", GetAttributeService)("").attributes, [])
        goals = srv("state/goals", GetAttributeService)("").attributes
        self.assertEqual(sorted(g.attribute_name for g in goals), ["close", "robot_at"])
        self.assertEqual(srv("state/metric", GetMetricService)().metric.optimization, "")

    def test_03_query_state(self):
        res = self.query([fact("robot_at", v="robot1", wp="wp1"), fact("robot_at", v="robot1", wp="wp2"),
                          fact("open", True, d="a")])
        self.assertEqual(list(res.results), [True, False, True])
        self.assertFalse(res.all_true)
        self.assertEqual(len(res.false_knowledge), 1)
        self.assertEqual(res.false_knowledge[0].values[1].value, "wp2")
        bad = self.query([fact("robot-at", v="robot1", wp="wp1")])
        self.assertFalse(bad.all_true)

    def test_04_good_update_and_status(self):
        got = []
        sub = rospy.Subscriber(KB + "status/update", StatusUpdate, lambda m: got.append(m.last_update_client))
        rospy.sleep(0.5)
        self.assertTrue(self.update(U.ADD_KNOWLEDGE, fact("visited", wp="wp3")).success)
        self.assertTrue(self.query([fact("visited", wp="wp3")]).all_true)
        self.assertTrue(self.update(U.REMOVE_KNOWLEDGE, fact("visited", wp="wp3")).success)
        self.assertFalse(self.query([fact("visited", wp="wp3")]).all_true)
        deadline = rospy.Time.now() + rospy.Duration(5)
        while "update" not in got and rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        sub.unregister()
        self.assertIn("update", got)

    def test_05_bad_updates_change_nothing(self):
        before = len(self.props("").attributes)
        for item in (fact("robot-at", v="robot1", wp="wp3"),          # unknown predicate
                     fact("robot_at", v="robot1"),                     # missing parameter
                     fact("robot_at", v="wp1", wp="wp3"),              # wrong type
                     fact("robot_at", v="robot9", wp="wp3"),           # unknown object
                     fact("robot_at", v="robot1", wp="wp3", x="a")):   # unknown key
            self.assertFalse(self.update(U.ADD_KNOWLEDGE, item).success, item)
        self.assertFalse(self.update(9, fact("visited", wp="wp3")).success)
        self.assertEqual(len(self.props("").attributes), before)

    def test_06_update_array_all_or_nothing(self):
        move = [fact("robot_at", v="robot1", wp="wp1"), fact("robot_at", v="robot1", wp="wp3"),
                fact("robot_at", v="robot1", wp="nowhere")]
        res = self.update_array([U.REMOVE_KNOWLEDGE, U.ADD_KNOWLEDGE, U.ADD_KNOWLEDGE], move)
        self.assertFalse(res.success)
        self.assertEqual(self.robot_at(), [("robot1", "wp1"), ("robot2", "wp0")])
        self.assertFalse(self.update_array([U.REMOVE_KNOWLEDGE], move[:2]).success)  # length mismatch
        res = self.update_array([U.REMOVE_KNOWLEDGE, U.ADD_KNOWLEDGE], move[:2])
        self.assertTrue(res.success)
        self.assertEqual(self.robot_at(), [("robot1", "wp3"), ("robot2", "wp0")])
        self.assertTrue(self.update_array([U.REMOVE_KNOWLEDGE, U.ADD_KNOWLEDGE],
                                          [move[1], move[0]]).success)

    def test_07_instances_functions_goals_metric(self):
        inst = KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_type="robot", instance_name="robot3")
        self.assertTrue(self.update(U.ADD_KNOWLEDGE, inst).success)
        bad = KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_type="drone", instance_name="d1")
        self.assertFalse(self.update(U.ADD_KNOWLEDGE, bad).success)
        self.assertIn("robot3", srv("state/instances", GetInstanceService)("robot", False, False).instances)
        dist = KnowledgeItem(knowledge_type=KnowledgeItem.FUNCTION, attribute_name="distance", function_value=9.5,
                             values=[KeyValue(key="from", value="wp0"), KeyValue(key="to", value="wp1")])
        self.assertTrue(self.update(U.ADD_KNOWLEDGE, dist).success)
        values = {tuple(kv.value for kv in i.values): i.function_value
                  for i in srv("state/functions", GetAttributeService)("distance").attributes}
        self.assertEqual(values[("wp0", "wp1")], 9.5)
        self.assertTrue(self.update(U.ADD_GOAL, fact("visited", wp="wp9")).success)
        self.assertFalse(self.update(U.ADD_GOAL, fact("visited", wp="wp99")).success)
        metric = KnowledgeItem(knowledge_type=KnowledgeItem.EXPRESSION, optimization="minimize")
        metric.expr.tokens = [ExprBase(expr_type=ExprBase.SPECIAL, special_type=ExprBase.TOTAL_TIME)]
        self.assertTrue(self.update(U.ADD_METRIC, metric).success)
        self.assertEqual(srv("state/metric", GetMetricService)().metric.optimization, "minimize")

        gen = rospy.ServiceProxy("/rosplan_problem_interface/problem_generation_server_params", ProblemService)
        rospy.wait_for_service("/rosplan_problem_interface/problem_generation_server_params", timeout=30)
        res = gen("", True)
        self.assertTrue(res.problem_generated)
        domain = load_domain(os.path.join(os.path.dirname(__file__), "..", "..", "domains", "doors", "domain.pddl"))
        problem = parse_problem(res.problem_string, domain)
        self.assertIn(("visited", "wp9"), {a for _, a in problem.goal.literals()})
        self.assertEqual(problem.init.fluents[("distance", "wp0", "wp1")], 9.5)
        self.assertEqual(problem.objects["robot3"], "robot")
        self.assertEqual(problem.metric, ("minimize", "(total-time)"))
        published = rospy.wait_for_message("/rosplan_problem_interface/problem_instance", String, timeout=10)
        self.assertEqual(published.data, res.problem_string)
        path = os.path.join(os.environ["ROS_HOME"], "test_generated_problem_file.pddl")
        if os.path.exists(path):     # an earlier run's: the node overwrites only files it wrote
            os.remove(path)
        self.assertTrue(gen(path, False).problem_generated)
        with open(path) as f:
            self.assertEqual(parse_problem(f.read(), domain).init, problem.init)

    def test_07b_sensed_predicates_and_one_of_constraints(self):
        sensed = srv("update_sensed_predicates", SetNamedBool)
        details = srv("domain/predicate_details", GetDomainPredicateDetailsService)
        self.assertFalse(details("robot_at").is_sensed)
        self.assertTrue(sensed("robot_at", True).success)
        self.assertTrue(details("robot_at").is_sensed)
        self.assertFalse(sensed("no_such_predicate", True).success)
        one_of = srv("update_constraints_oneof", KnowledgeUpdateServiceArray)
        at = [fact("robot_at", v="robot1", wp=w) for w in ("wp1", "wp2")]
        self.assertTrue(one_of([0, 0], at).success)
        self.assertFalse(one_of([0], [fact("robot_at", v="robot1")]).success)   # not ground
        self.assertTrue(sensed("robot_at", False).success)

    def test_08_remove_instance_and_clear(self):
        inst = KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_name="robot2")
        self.assertTrue(self.update(U.REMOVE_KNOWLEDGE, inst).success)
        self.assertNotIn("robot2", [r for r, _ in self.robot_at()])
        srv("clear", Empty)()
        self.assertEqual(self.props("").attributes, [])
        self.assertEqual(srv("state/instances", GetInstanceService)("", False, False).instances, [])


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_knowledge_base", KnowledgeBaseTest)
