#!/usr/bin/env python3
"""Node scenario_gui on a live master: the page and API answer (token, allowed roots), the mission
monitor reads door states, the dispatcher's robot key and cancellations from the topics, and the
node ends within seconds of a SIGTERM (its HTTP thread is not the one that stops it)."""
import http.client
import json
import os
import re
import signal
import time
import unittest
import xmlrpc.client

import rosgraph
import rospkg
import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from std_msgs.msg import String

import rostest


def node_pid(name):
    master = rosgraph.Master("/test_scenario_gui")
    uri = master.lookupNode(name)
    return xmlrpc.client.ServerProxy(uri).getPid("/test_scenario_gui")[2]


class ScenarioGuiNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        deadline = time.monotonic() + 30
        while not rospy.has_param("/scenario_gui/url"):
            assert time.monotonic() < deadline, "scenario_gui set no ~url"
            time.sleep(0.1)
        url = rospy.get_param("/scenario_gui/url")
        cls.host, cls.port = re.match(r"http://([^:/]+):(\d+)/", url).groups()
        cls.port = int(cls.port)

    def request(self, method, path, body=None, token=None):
        conn = http.client.HTTPConnection(self.host, self.port, timeout=10)
        headers = {"Content-Type": "application/json"}
        if token:
            headers["X-GUI-Token"] = token
        conn.request(method, path, body=None if body is None else json.dumps(body), headers=headers)
        r = conn.getresponse()
        data = r.read()
        conn.close()
        return r.status, data

    def test_1_page_api_and_roots(self):
        status, page = self.request("GET", "/")
        self.assertEqual(status, 200)
        token = re.search(rb'name="gui-token" content="([^"]+)"', page).group(1).decode()
        scenario = {"name": "sim1", "world": "worlds/doors.yaml",
                    "robots": {"robot1": {"start": "wp1"}}, "goals": {"robots": {"robot1": "wp9"}}}
        status, _ = self.request("POST", "/api/validate", {"scenario": scenario})
        self.assertEqual(status, 403)                               # no token
        status, data = self.request("POST", "/api/validate", {"scenario": scenario}, token)
        self.assertEqual(status, 200, data)
        status, data = self.request("GET", "/api/scenario?path=/etc/passwd")
        self.assertEqual((status, json.loads(data)["kind"]), (403, "outside_allowed_roots"))
        status, data = self.request("GET", "/api/catalog")
        data_dir = os.path.join(rospkg.RosPack().get_path("rosplan_multirobot"), "test", "unit", "data")
        self.assertIn(os.path.realpath(data_dir), json.loads(data)["roots"])

    def test_2_monitor_reads_doors_robot_key_and_cancellations(self):
        from rosplan_multirobot.ros.adapters.mission_monitor import MissionMonitor
        monitor = MissionMonitor(["c1"], {"c1": "lab"})
        doors = rospy.Publisher("/door_states", String, queue_size=1, latch=True)
        key = rospy.Publisher("/rosplan_plan_dispatcher/robot_param_key", String, queue_size=1, latch=True)
        dispatch = rospy.Publisher("/kcl_rosplan/action_dispatch", ActionDispatch, queue_size=10)
        feedback = rospy.Publisher("/kcl_rosplan/action_feedback", ActionFeedback, queue_size=10)
        doors.publish(String("a=open,b=closed"))
        key.publish(String("agent"))
        deadline = time.monotonic() + 10
        while dispatch.get_num_connections() == 0 or feedback.get_num_connections() == 0:
            self.assertLess(time.monotonic(), deadline)
            time.sleep(0.05)
        params = [KeyValue("p", "p3"), KeyValue("agent", "c1"), KeyValue("w", "hall")]
        dispatch.publish(ActionDispatch(action_id=0, plan_id=3, name="pick", parameters=params, duration=3.0))
        time.sleep(0.3)
        dispatch.publish(ActionDispatch(action_id=0, plan_id=3, name="cancel_action", parameters=params))
        time.sleep(0.3)
        feedback.publish(ActionFeedback(action_id=0, plan_id=3, status=ActionFeedback.ACTION_FAILED))
        deadline = time.monotonic() + 10
        while True:
            snap = monitor.snapshot()
            if snap["actions"] and snap["actions"][0]["state"] == "cancelled" and snap["doors"]:
                break
            self.assertLess(time.monotonic(), deadline, snap)
            time.sleep(0.1)
        monitor.close()
        self.assertEqual(snap["doors"], {"a": "open", "b": "closed"})
        self.assertEqual((snap["robot_key"], snap["actions"][0]["robot"]), ("agent", "c1"))

    def test_3_sigterm_stops_the_node(self):
        pid = node_pid("/scenario_gui")
        os.kill(pid, signal.SIGTERM)
        deadline = time.monotonic() + 10
        while os.path.exists("/proc/%d" % pid) and not open("/proc/%d/stat" % pid).read().split()[2] == "Z":
            self.assertLess(time.monotonic(), deadline, "scenario_gui still running 10 s after SIGTERM")
            time.sleep(0.1)
        with self.assertRaises(OSError):
            self.request("GET", "/api/catalog")


if __name__ == "__main__":
    rospy.init_node("test_scenario_gui")
    rostest.rosrun("rosplan_multirobot", "test_scenario_gui", ScenarioGuiNodeTest)
