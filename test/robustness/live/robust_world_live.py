#!/usr/bin/env python3
"""world_server under bad input: unknown, huge and many waypoint names are refused with a short
message naming them, and the server keeps answering good look-ups."""
import os
import sys
import unittest

import rospy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from probe import Case, Outcome, RosoutWatch, Target, run_case, serialised  # noqa: E402

import rostest  # noqa: E402
from rosplan_multirobot.srv import GetWaypoints  # noqa: E402

SERVICE = "/world_server/get_waypoints"


def world_target(get) -> Target:
    t = Target(node="world_server", snapshot=lambda: serialised(get(names=[])),
               alive=lambda: get(names=["wp5"]).success)

    def bad(name, names, reason, longest=600):
        def check_length(r):
            return r.message if len(r.message) <= longest else ""
        t.cases.append(Case(name, "world_server", lambda: get(names=names), lambda r: not r.success, reason,
                            reason_in=check_length))

    bad("unknown waypoint", ["wp99"], "unknown waypoint(s): wp99")
    bad("one unknown among known", ["wp1", "wp2", "nowhere"], "unknown waypoint(s): nowhere")
    bad("a megabyte name", ["w" * 1_000_000], "(1000000 characters)")
    bad("100,000 unknown names", ["x%d" % i for i in range(100_000)], "and 99995 more")
    bad("empty name", [""], "unknown waypoint(s): ")
    bad("upper case", ["WP1"], "unknown waypoint(s): WP1")
    # issue 31: names that would repaint a terminal or forge a line, shown escaped in the
    # answer (rosservice prints it) and in the log
    bad("a name clearing the screen", ["wp\x1b[2J"], "unknown waypoint(s): wp\\x1b[2J")
    bad("a name with CR and a forged line", ["wp\r[ INFO] all waypoints known"],
        "unknown waypoint(s): wp\\x0d[ INFO] all waypoints known")
    bad("a name with a right-to-left override", ["wp\u202e1"], "unknown waypoint(s): wp\\u202e1")
    bad("a name with a one-byte CSI", ["wp\x9b2J"], "unknown waypoint(s): wp\\x9b2J")
    t.cases.append(Case("every waypoint", "world_server", lambda: get(names=[]), lambda r: not r.success,
                        accept=True, check=lambda r: "" if len(r.names) == 11 else "%d names" % len(r.names)))
    t.cases.append(Case("50,000 repeats of a known name", "world_server", lambda: get(names=["wp1"] * 50_000),
                        lambda r: not r.success, accept=True,
                        check=lambda r: "" if len(r.positions) == 50_000 else "wrong answer"))
    return t


class WorldServerRobustness(unittest.TestCase):
    def test_corpus(self):
        rospy.init_node("robust_world_live")
        rospy.wait_for_service(SERVICE, timeout=30)
        get = rospy.ServiceProxy(SERVICE, GetWaypoints)
        watch = RosoutWatch()
        rospy.sleep(0.5)
        t = world_target(get)
        results = [run_case(t, c, watch) for c in t.cases]
        wrong = ["%s: %s (%s)" % (r.case.name, r.outcome.value, r.detail) for r in results
                 if r.outcome is not (Outcome.ACCEPTED if r.case.accept else Outcome.CLEAR_ERROR)]
        self.assertEqual(wrong, [])


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "robust_world_live", WorldServerRobustness)
