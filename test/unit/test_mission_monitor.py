"""The mission monitor (ros/adapters/mission_monitor.py) hands MissionProgress what the messages
carry: here, the planned times of an action spliced into the running plan, which only its
dispatch message gives (the parsed plan's message has the spliced plan's own ids and times)."""
from typing import Any, List

import pytest
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, CompletePlan

from rosplan_multirobot.ros.adapters import mission_monitor


class FakeSubscriber:
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def unregister(self) -> None:
        pass


def action(plan_id: int, action_id: int, robot: str, start: float, duration: float) -> ActionDispatch:
    return ActionDispatch(action_id=action_id, plan_id=plan_id, name="goto_waypoint",
                          parameters=[KeyValue(key="v", value=robot), KeyValue(key="to", value="wp2")],
                          duration=duration, dispatch_time=start)


def test_a_spliced_action_shows_at_its_shifted_planned_time(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(mission_monitor.rospy, "Subscriber", FakeSubscriber)
    clock: List[float] = [0.0]
    monkeypatch.setattr(mission_monitor.rospy, "get_time", lambda: clock[0])
    monitor = mission_monitor.MissionMonitor(["robot1", "robot2"], {"robot1": "wp2", "robot2": "wp2"})
    monitor._on_plan(CompletePlan(plan=[action(1, 0, "robot1", 0.0, 10.0)]))
    clock[0] = 100.0
    monitor._on_dispatch(action(1, 0, "robot1", 0.0, 10.0))
    # the order's plan as parsed (its own id, from 0 s), then the dispatcher's splice: action 1
    # of plan 1, its start moved to 12.5 s into plan 1
    monitor._on_plan(CompletePlan(plan=[action(2, 0, "robot2", 0.0, 5.0)]))
    clock[0] = 113.0
    monitor._on_dispatch(action(1, 1, "robot2", 12.5, 5.0))
    snap = monitor.snapshot()
    assert [p["plan_id"] for p in snap["plans"]] == [1]
    spliced = next(a for a in snap["actions"] if a["id"] == 1)
    assert (spliced["robot"], spliced["dispatched"]) == ("robot2", 113.0)
    assert (spliced["planned_start"], spliced["planned_duration"]) == (12.5, 5.0)
