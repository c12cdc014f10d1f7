"""The parsing interface serialises both plan messages before it publishes (issue 31: rospy
serialises inside publish(), and a field that did not fit left the latched publisher broken)."""
import pytest

pytest.importorskip("rosplan_dispatch_msgs.msg", reason="generated messages need `make build`")

from dispatch_helpers import ROOT  # noqa: E402

from rosplan_multirobot.pddl import PlanStep, load_domain  # noqa: E402
from rosplan_multirobot.planning import PlanReadError  # noqa: E402
from rosplan_multirobot.ros.adapters.topics import plan_id_param  # noqa: E402
from rosplan_multirobot.ros.convert.plan_conversion import (
    complete_plan,  # noqa: E402
    serialised,  # noqa: E402
)


def _plan(duration, plan_id=1):
    domain = load_domain(ROOT + "/domains/doors/domain.pddl")
    return complete_plan(domain, [PlanStep(0.0, "goto_waypoint", ("robot1", "wp0", "wp1"), duration)], plan_id)


def test_a_plan_that_fits_the_wire_serialises():
    assert len(serialised(_plan(10.0))) > 0


@pytest.mark.parametrize("duration", [1e39, 1e308])
def test_a_duration_beyond_float32_is_a_plan_read_error_not_a_half_sent_message(duration):
    with pytest.raises(PlanReadError, match="the CompletePlan message cannot be sent"):
        serialised(_plan(duration))


def test_an_id_beyond_int32_is_a_plan_read_error():
    with pytest.raises(PlanReadError, match="cannot be sent"):
        serialised(_plan(1.0, plan_id=2**31))


def test_the_plan_id_parameter_sits_beside_the_plan_topic():
    assert plan_id_param("/rosplan_parsing_interface/complete_plan") == "/rosplan_parsing_interface/last_plan_id"
