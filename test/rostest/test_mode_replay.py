#!/usr/bin/env python3
"""A ROSPlan dispatch mode live on the rover domain with duration noise: record the run's
dispatches and feedback to a bag with rosbag record, then replay the bag on the PDDL semantics
(rosplan_multirobot.dispatch.replay): no action may ever start while one of its conditions is
false, and a mission that reports the goal achieved must have reached it in the replayed state.

Params: ~domain, ~problem (the initial state the knowledge base was loaded with), ~bag (where to
record), ~min_starts (actions that must have started)."""
import os
import signal
import subprocess
import time
import unittest

import rosgraph
import rospy

import rostest
from rosplan_multirobot.analysis.bag import read_bag
from rosplan_multirobot.dispatch.replay import events_of, replay
from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.srv import RunMission

TOPICS = ["/kcl_rosplan/action_dispatch", "/kcl_rosplan/action_feedback"]


def recorder_subscribed(seconds: float) -> bool:
    """Whether /mode_recorder subscribes to every topic of TOPICS within seconds (wall time: a
    loaded machine may take several seconds to start rosbag record)."""
    master = rosgraph.Master("/test_mode_replay")
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        _, subscribers, _ = master.getSystemState()
        subscribed = {topic for topic, nodes in subscribers if "/mode_recorder" in nodes}
        if subscribed.issuperset(TOPICS):
            return True
        time.sleep(0.1)
    return False


def bag_closed(path: str, seconds: float) -> bool:
    """Whether the bag at path is closed (written, no `.active` left) within seconds: `rosbag
    record` forwards SIGINT to its recorder process and exits at once, so the recorder may still
    be closing the bag (renaming path.active to path) when the wrapper has ended."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if os.path.exists(path) and not os.path.exists(path + ".active"):
            return True
        time.sleep(0.1)
    return False


class ModeReplay(unittest.TestCase):
    def test_no_action_starts_with_a_false_condition(self):
        rospy.init_node("test_mode_replay")
        bag = rospy.get_param("~bag")
        if os.path.exists(bag):
            os.remove(bag)
        recorder = subprocess.Popen(["rosbag", "record", "-O", bag, "__name:=mode_recorder"] + TOPICS,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            for s in rospy.get_param("~wait_for", "").split() + ["/rosplan_mission/run_mission"]:
                rospy.wait_for_service(s, timeout=60)
            self.assertTrue(recorder_subscribed(30.0), "rosbag record did not subscribe")
            time.sleep(0.5)            # the publishers connect to the new subscriber
            result = rospy.ServiceProxy("/rosplan_mission/run_mission", RunMission)()
            time.sleep(1.0)            # the last feedback reaches the recorder
        finally:
            recorder.send_signal(signal.SIGINT)
            recorder.wait(timeout=20)
        self.assertTrue(bag_closed(bag, 20.0), "rosbag record left no closed bag at %s" % bag)
        run = read_bag(bag)
        domain = load_domain(rospy.get_param("~domain"))
        problem = load_problem(rospy.get_param("~problem"), domain)
        replayed = replay(domain, problem, events_of(run.dispatches, run.feedback))
        self.assertEqual(replayed.violations, [], "actions started with false conditions")
        self.assertGreaterEqual(replayed.starts, int(rospy.get_param("~min_starts", 1)))
        if result.goal_achieved:
            self.assertTrue(problem.goal.holds(replayed.state), result.detail)
        rospy.loginfo("mode replay: %d starts, %d successes, mission %s (%s)", replayed.starts,
                      replayed.successes, "achieved" if result.goal_achieved else "not achieved",
                      result.detail)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_mode_replay", ModeReplay)
