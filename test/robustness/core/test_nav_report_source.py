"""nav_multirobot counts a robot's sub_goal_achieved only from the node that asked for its path
(issue 31, d7a1df6): before, anyone's report of a robot reaching the end of its path released
the cells it still stood on, and the next robot was planned onto them.

The node's own handlers run on a real grid navigator, with rospy's transport stood in for by
the messages' connection headers (the callerid the transport sets)."""
import threading

import pytest

from rosplan_multirobot.msg import SubGoalAchieved
from rosplan_multirobot.nav.grid.checker import find_conflicts
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.ros.adapters.log_limit import KeyedThrottle, WarningLimiter
from rosplan_multirobot.ros.adapters.nav_reports import ProgressReports
from rosplan_multirobot.ros.nodes.nav_multirobot import NavMultirobotNode
from rosplan_multirobot.srv import PlanPathRequest
from rosplan_multirobot.world import open_world

INTERFACE = "/robot1/goto_waypoint_interface"


def sent_by(msg, callerid):
    msg._connection_header = {"callerid": callerid}
    return msg


@pytest.fixture
def node():
    """(node, logged warnings) on two rows of free cells (1, 1) .. (10, 2), no speed check."""
    n = NavMultirobotNode.__new__(NavMultirobotNode)
    n.lock = threading.Lock()
    n.nav = GridNavigator.from_world(open_world(12, 4, name="two_rows"), robots=["robot1", "robot2"])
    n.reports = ProgressReports(n.nav.progress, lambda: None)
    lines = []
    n.reports.report_warnings = WarningLimiter(burst=100, log=lambda fmt, *a: lines.append(fmt % a if a else fmt))
    # what the navigator itself refuses: one line per robot and kind of refusal
    n.navigator_said = []
    n.reports.refusal_warnings = KeyedThrottle(5.0, log=lambda fmt, *a: n.navigator_said.append(
        fmt % a if a else fmt))
    n.batcher = None
    n._publish_markers = lambda: None
    n._publish_yields = lambda answer, told=None: None
    return n, lines


def plan(n, robot, start, goal, callerid):
    req = sent_by(PlanPathRequest(robot_name=robot, start_x=start[0], start_y=start[1], start_heading=0,
                                  goal_x=goal[0], goal_y=goal[1], earliest_start_step=-1), callerid)
    answer = n.on_plan_path(req)
    assert answer.success, answer.message
    return answer


def test_a_spoofed_report_for_a_robot_that_never_moved_is_refused_and_logged(node):
    n, lines = node
    first = plan(n, "robot1", (3, 1), (8, 1), INTERFACE)
    held = n.nav.reservations()
    end = first.steps[-1]
    n.on_sub_goal(sent_by(SubGoalAchieved(robot_name="robot1", x=end.x, y=end.y, step=end.step), "/spoofer"))
    assert n.nav.reservations() == held                      # (3, 1) .. (8, 1) still robot1's
    assert lines == ["nav_multirobot: refused sub_goal_achieved for robot1 (step %d) from /spoofer: "
                     "its path was asked for by %s" % (end.step, INTERFACE)]
    # robot2, asked for afterwards to a cell of robot1's path, keeps clear of that path, which
    # robot1 has yet to drive (a spoof that released it put robot2 there at step 1)
    second = plan(n, "robot2", (5, 2), (5, 1), "/robot2/goto_waypoint_interface")
    assert second.steps[0].step == first.steps[0].step          # the spoof did not move time on
    robot1_passes = next(s.step for s in first.steps if (s.x, s.y) == (5, 1))
    robot2_enters = next(s.step for s in second.steps if (s.x, s.y) == (5, 1))
    assert robot2_enters > robot1_passes                         # spoofed: robot2 entered at once
    paths = {r: [(s.x, s.y) for s in a.steps] for r, a in (("robot1", first), ("robot2", second))}
    assert find_conflicts(paths, {"robot1": first.steps[0].step, "robot2": second.steps[0].step}) == []


def test_the_same_report_from_the_requester_releases_the_cells(node):
    """The control: the report refused above is a report the navigator accepts."""
    n, lines = node
    first = plan(n, "robot1", (3, 1), (8, 1), INTERFACE)
    held = n.nav.reservations()
    end = first.steps[-1]
    n.on_sub_goal(sent_by(SubGoalAchieved(robot_name="robot1", x=end.x, y=end.y, step=end.step), INTERFACE))
    assert n.nav.reservations() != held
    assert (3, 1) not in [(x, y) for x, y, _ in n.nav.reservations()["robot1"]]
    assert lines == []


def test_the_requester_of_the_latest_path_is_the_reporter(node):
    """A robot's path asked for again by another node (an interface restarted under a new
    name) moves the right to report to that node."""
    n, lines = node
    plan(n, "robot1", (3, 1), (8, 1), INTERFACE)
    n.nav.cancel("robot1")
    again = plan(n, "robot1", (3, 1), (6, 1), "/robot1/goto_waypoint_interface_2")
    end = again.steps[-1]
    n.on_sub_goal(sent_by(SubGoalAchieved(robot_name="robot1", x=end.x, y=end.y, step=end.step), INTERFACE))
    assert len(lines) == 1 and "from %s" % INTERFACE in lines[0] and "goto_waypoint_interface_2" in lines[0]


def test_a_report_for_a_robot_nobody_asked_a_path_for_goes_to_the_navigator(node):
    """No requester known (a robot only parked at start): the navigator's own checks decide."""
    n, lines = node
    n.on_sub_goal(sent_by(SubGoalAchieved(robot_name="robot2", x=1, y=1, step=0), "/anyone"))
    assert lines == []
    assert len(n.navigator_said) == 1 and "robot2" in n.navigator_said[0]
