#!/usr/bin/env python3
"""A scenario run with robot_host:=fleet: the checks of test_scenario_run (goal, every action
succeeded, no robot-robot contact), and that one fleet_host process serves each robot's nodes
under the names they have alone: their parameters, their get_loggers services, the robot's
cmd_vel and odom topics, and no per-robot node process; the host hands a dispatch only to its
robot's interfaces (no refusal from the others) and answers one for a robot it does not host
once. Params: those of test_scenario_run and
~robots (space-separated robot names)."""
import time

import rosgraph
import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from test_scenario_run import ScenarioRun

import rostest
from rosplan_multirobot.msg import ActionRefusal

HOST = "/fleet_host"


class FleetHostRun(ScenarioRun):
    @classmethod
    def setUpClass(cls):
        cls.refusals = []
        cls.refusal_sub = rospy.Subscriber("/kcl_rosplan/action_refusals", ActionRefusal,
                                           cls.refusals.append, queue_size=1000)
        super().setUpClass()
        cls.robots = rospy.get_param("~robots").split()
        master = rosgraph.Master(rospy.get_name())
        cls.publishers, cls.subscribers, cls.services = master.getSystemState()
        cls.nodes = set(rosgraph.names.ns_join("/", n) for n in
                        sum((nodes for _, nodes in cls.publishers + cls.subscribers), []))
        cls.service_nodes = {name: nodes for name, nodes in cls.services}

    def test_each_robots_nodes_are_served_by_the_host_under_their_own_names(self):
        for robot in self.robots:
            node = "/%s/goto_waypoint_interface" % robot
            self.assertEqual(rospy.get_param(node + "/robot_name"), robot)
            self.assertEqual(self.service_nodes.get(node + "/get_loggers"), [HOST], node)
            self.assertEqual(self.service_nodes.get(node + "/set_logger_level"), [HOST], node)
            self.assertNotIn(node, self.nodes)
        publishers = {t: n for t, n in self.publishers}
        subscribers = {t: n for t, n in self.subscribers}
        for robot in self.robots:
            self.assertIn(HOST, publishers.get("/%s/cmd_vel" % robot, []), robot)
            self.assertIn(HOST, subscribers.get("/%s/odom" % robot, []), robot)
        self.assertIn(HOST, publishers.get("/kcl_rosplan/action_feedback", []))
        self.assertIn(HOST, subscribers.get("/kcl_rosplan/action_dispatch", []))
        self.assertEqual(sorted(rospy.get_param(HOST + "/served")),
                         sorted("/%s/goto_waypoint_interface" % r for r in self.robots))
        self.assertEqual(rospy.get_param(HOST + "/failed"), {})

    def test_every_robot_executed_its_actions_in_the_host(self):
        enabled = [f for f in self.feedback if f.status == ActionFeedback.ACTION_ENABLED]
        robots = {kv.value for f in enabled for kv in f.information if kv.key == "robot"}
        interfaces = {kv.value for f in enabled for kv in f.information if kv.key == "interface"}
        self.assertEqual(robots, set(self.robots))
        self.assertEqual(interfaces, {HOST})

    def test_the_host_refuses_nothing_addressed_to_its_robots_and_once_what_is_not(self):
        # every dispatch of the mission named a hosted robot: the other robots' interfaces
        # never saw it, so nothing was refused
        self.assertEqual([r for r in self.refusals if r.interface == HOST], [])
        pub = rospy.Publisher("/kcl_rosplan/action_dispatch", ActionDispatch, queue_size=10)
        deadline = time.monotonic() + 10.0
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.5)     # past the host's latched-replay window for this connection
        pub.publish(ActionDispatch(plan_id=9999, action_id=0, name="goto_waypoint",
                                   parameters=[KeyValue("v", "robot99"), KeyValue("from", "wp0"),
                                               KeyValue("to", "wp1")]))
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not any(r.plan_id == 9999 for r in self.refusals):
            time.sleep(0.05)
        time.sleep(0.5)
        mine = [r for r in self.refusals if r.plan_id == 9999]
        self.assertEqual(len(mine), 1, mine)
        self.assertEqual((mine[0].interface, mine[0].verdict), (HOST, "other robot"))
        self.assertIn("addressed to robot 'robot99'; 'goto_waypoint' is served here for robot1, "
                      "robot2", mine[0].reason)


if __name__ == "__main__":
    rospy.init_node("test_fleet_host_run")
    rostest.rosrun("rosplan_multirobot", "fleet_host_run", FleetHostRun)
