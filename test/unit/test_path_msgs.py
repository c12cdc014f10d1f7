"""Path steps keep every field from the navigator through the message to the path executor."""
from rosplan_multirobot.execution.sync import Step
from rosplan_multirobot.nav.navigator import PathStep
from rosplan_multirobot.ros.convert.path_msgs import path_step_msg, steps_from_msg


def test_a_planned_step_reaches_the_executor_unchanged():
    planned = [PathStep(step=7, x=3, y=4, heading=1, move=2, pose=(3.5, 4.5, 1.25), time=6.0),
               PathStep(step=8, x=3, y=5, heading=1, move=0, pose=(3.5, 5.5, 1.5), time=8.0)]
    msgs = [path_step_msg(s) for s in planned]
    assert msgs[0].pose.theta == 1.25 and msgs[1].time == 8.0
    assert steps_from_msg(msgs) == [Step(7, 3, 4, 1, 2, 6.0, (3.5, 4.5, 1.25)),
                                    Step(8, 3, 5, 1, 0, 8.0, (3.5, 5.5, 1.5))]


def test_every_outcome_has_its_own_code_and_reads_back():
    from rosplan_multirobot.nav.navigator import Outcome
    from rosplan_multirobot.ros.convert.path_msgs import OUTCOME_CODES, OUTCOMES
    assert set(OUTCOME_CODES) == set(Outcome)
    assert {OUTCOMES[code] for code in OUTCOME_CODES.values()} == set(Outcome)
