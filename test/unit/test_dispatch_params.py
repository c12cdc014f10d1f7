"""Dispatcher parameters: ours, and upstream ROSPlan's names mapped onto them."""
import pytest
from test_dispatch_feedback import make

from rosplan_multirobot.dispatch import RUNNING
from rosplan_multirobot.dispatch.params import resolve_dispatch_params


def test_nothing_given_is_multirobot_with_factor_two():
    p = resolve_dispatch_params({})
    assert (p.mode, p.action_timeout_factor, p.notes) == ("multirobot", 2.0, [])


@pytest.mark.parametrize("concurrent, on_completion, mode", [
    (True, True, "concurrent_on_completion"),
    (False, True, "sequential_on_completion"),
    (False, False, "sequential_timed"),
    (True, False, "concurrent_timed"),
])
def test_old_single_node_flags_select_rosplans_four_modes(concurrent, on_completion, mode):
    p = resolve_dispatch_params({"dispatch_concurrent": concurrent,
                                 "dispatch_on_completion": on_completion})
    assert p.mode == mode
    assert mode in p.notes[0]


def test_a_missing_half_of_the_old_pair_takes_the_safe_default():
    assert resolve_dispatch_params({"dispatch_concurrent": True}).mode == "concurrent_on_completion"
    assert resolve_dispatch_params({"dispatch_on_completion": False}).mode == "sequential_timed"
    assert resolve_dispatch_params({"dispatch_concurrent": "true"}).mode == "concurrent_on_completion"


def test_dispatch_mode_wins_over_the_old_flags_and_says_so():
    p = resolve_dispatch_params({"dispatch_mode": "graph", "dispatch_concurrent": True})
    assert p.mode == "graph"
    assert "ignored" in p.notes[0]


def test_action_timeout_fraction_widens_the_planned_duration():
    assert resolve_dispatch_params({"action_timeout_fraction": 0.5}).action_timeout_factor == 1.5
    both = resolve_dispatch_params({"action_timeout_fraction": 0.5, "action_timeout_factor": 3})
    assert both.action_timeout_factor == 3.0


def test_timeout_actions_false_switches_timeouts_off():
    assert resolve_dispatch_params({"timeout_actions": False}).action_timeout_factor is None
    assert resolve_dispatch_params({"timeout_actions": True,
                                    "action_timeout_fraction": 0.2}).action_timeout_factor == 1.2


@pytest.mark.parametrize("given, name", [
    ({"dispatch_concurrent": "maybe"}, "dispatch_concurrent"),
    ({"action_timeout_fraction": -1}, "action_timeout_fraction"),
    ({"action_timeout_factor": "x"}, "action_timeout_factor"),
    ({"action_timeout_factor": 0}, "action_timeout_factor"),
    ({"timeout_actions": 3}, "timeout_actions"),
])
def test_bad_values_name_the_parameter(given, name):
    with pytest.raises(ValueError, match=name):
        resolve_dispatch_params(given)


def test_without_timeouts_an_action_is_never_timed_out():
    d, sent, clock, state = make("multirobot", action_timeout_factor=None)
    d.start()
    assert len(sent) == 2 and d.next_wakeup() is None
    clock.t = 1e6
    d.tick()
    assert d.outcome == RUNNING
