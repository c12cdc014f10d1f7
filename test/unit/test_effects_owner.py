"""Exactly one owner of effects per run: the interfaces or the dispatcher, refused when both."""
from types import SimpleNamespace

import pytest

from rosplan_multirobot.ros.adapters.action_interface import ActionInterface
from rosplan_multirobot.ros.adapters.node_context import DictParams, NodeContext


def owner(monkeypatch, params):
    # the interface's own parameters are those of its node (here /robot1/interface)
    params = {k.replace("~", "/robot1/interface/"): v for k, v in params.items()}
    node = NodeContext("/robot1/interface", DictParams(params))
    return ActionInterface._effects_owner(SimpleNamespace(dispatcher="/rosplan_plan_dispatcher",
                                                          node=node))


def test_an_interface_applies_the_effects_unless_the_dispatcher_does(monkeypatch):
    assert owner(monkeypatch, {}) is True
    assert owner(monkeypatch, {"/rosplan_plan_dispatcher/apply_effects": True}) is False
    assert owner(monkeypatch, {"~apply_effects": False}) is False


def test_both_owners_configured_is_refused_at_start_up(monkeypatch):
    with pytest.raises(ValueError, match="both this interface .* and the dispatcher"):
        owner(monkeypatch, {"~apply_effects": True, "/rosplan_plan_dispatcher/apply_effects": True})
