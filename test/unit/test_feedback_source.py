"""Whose feedback counts (dispatch/feedback_source.py): an action's end only from the node that
accepted it; spoofed ends refused."""
from rosplan_multirobot.actions.feedback import ENABLED, FAILED, PRECONDITION_FALSE, SUCCEEDED
from rosplan_multirobot.dispatch.feedback_source import FeedbackSources

GOTO2 = "/robot2/goto_waypoint_interface"
GOTO1 = "/robot1/goto_waypoint_interface"
SPOOF = "/rostopic_4242_1700000000"


def running(action_id=3, robot="robot2", node=GOTO2):
    sources = FeedbackSources()
    assert sources.refusal(action_id, ENABLED, node, robot) == ""
    sources.accept(action_id, ENABLED, node, robot)
    return sources


def test_a_spoofed_success_of_a_running_action_is_refused():
    sources = running()
    assert sources.refusal(3, SUCCEEDED, SPOOF, "robot2") != ""
    assert sources.refusal(3, SUCCEEDED, SPOOF, "robot2") != ""      # the second one too
    assert sources.refusal(3, SUCCEEDED, GOTO2, "robot2") == ""


def test_an_enabled_from_another_node_does_not_take_the_action_over():
    sources = running()
    assert sources.refusal(3, ENABLED, SPOOF, "robot2") != ""
    sources.accept(3, ENABLED, SPOOF, "robot2")     # even if recorded, the first one stays
    assert sources.accepted_by[3] == GOTO2
    assert sources.refusal(3, FAILED, SPOOF, "robot2") != ""


def test_an_end_without_enabled_from_another_robots_interface_is_refused():
    sources = FeedbackSources()
    sources.note_interface("robot1", GOTO1)       # learnt from its ActionRefusals
    assert sources.refusal(5, PRECONDITION_FALSE, GOTO1, "robot2") != ""
    # a node nobody knows may be the robot's own (upstream interfaces answer without ENABLED)
    assert sources.refusal(5, PRECONDITION_FALSE, GOTO2, "robot2") == ""


def test_a_host_of_many_robots_serves_each_of_them():
    sources = FeedbackSources()
    for robot in ("robot1", "robot2"):
        sources.note_interface(robot, "/fleet_host")
    assert sources.refusal(5, SUCCEEDED, "/fleet_host", "robot2") == ""


def test_a_new_plan_forgets_who_ran_the_old_ones_actions():
    sources = running()
    sources.new_plan()
    assert sources.refusal(3, SUCCEEDED, GOTO1, None) == ""
    assert sources.refusal(3, ENABLED, GOTO2, "robot2") == ""


def test_feedback_with_no_known_sender_or_garbage_status_is_left_to_the_core():
    sources = running()
    assert sources.refusal(3, SUCCEEDED, None, "robot2") == ""
    assert sources.refusal(3, None, SPOOF, "robot2") == ""
