"""Exactly one owner of effects per run: the interfaces or the dispatcher, refused when both."""
from types import SimpleNamespace

import pytest
import rospy

from rosplan_multirobot.ros.action_interface import ActionInterface


def owner(monkeypatch, params):
    monkeypatch.setattr(rospy, "get_param", lambda name, default=None: params.get(name, default))
    monkeypatch.setattr(rospy, "has_param", lambda name: name in params)
    return ActionInterface._effects_owner(SimpleNamespace(dispatcher="/rosplan_plan_dispatcher"))


def test_an_interface_applies_the_effects_unless_the_dispatcher_does(monkeypatch):
    assert owner(monkeypatch, {}) is True
    assert owner(monkeypatch, {"/rosplan_plan_dispatcher/apply_effects": True}) is False
    assert owner(monkeypatch, {"~apply_effects": False}) is False


def test_both_owners_configured_is_refused_at_start_up(monkeypatch):
    with pytest.raises(ValueError, match="both this interface .* and the dispatcher"):
        owner(monkeypatch, {"~apply_effects": True, "/rosplan_plan_dispatcher/apply_effects": True})
