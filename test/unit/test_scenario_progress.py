"""MissionProgress: what `run` prints and the GUI's timeline shows."""
from rosplan_multirobot.scenario.progress import (
    ACTION_ENABLED,
    ACTION_FAILED,
    ACTION_SUCCEEDED,
    MissionProgress,
)

PLAN = [
    {"action_id": 0, "name": "goto_waypoint", "params": {"v": "robot1", "from": "wp1", "to": "wp3"}},
    {"action_id": 1, "name": "goto_waypoint", "params": {"v": "robot2", "from": "wp0", "to": "wp5"}},
    {"action_id": 2, "name": "goto_waypoint", "params": {"v": "robot2", "from": "wp5", "to": "wp10"}},
]


def test_counts_and_arrivals():
    p = MissionProgress({"robot2": "wp10"})
    p.on_plan(0, PLAN)
    p.on_dispatch(0, 0, "goto_waypoint", PLAN[0]["params"], 1.0)
    p.on_dispatch(0, 1, "goto_waypoint", PLAN[1]["params"], 1.0)
    p.on_feedback(0, 0, ACTION_ENABLED, 1.1)
    p.on_feedback(0, 0, ACTION_SUCCEEDED, 11.0)
    assert p.line() == "actions 1/3 done, 1 running, 0 failed | robots arrived 0/1 | dispatching plan 0"
    p.on_feedback(0, 1, ACTION_SUCCEEDED, 11.0)
    p.on_feedback(0, 2, ACTION_SUCCEEDED, 21.0)
    assert p.arrived == {"robot2": 21.0}
    p.on_status("dispatch", True, True, True, "plan executed")
    assert p.finished and p.goal_achieved
    assert p.line() == ("actions 3/3 done, 0 running, 0 failed | robots arrived 1/1 (robot2) "
                        "| dispatch ok")


def test_replan_resets_counts_and_ignores_the_old_plan():
    p = MissionProgress({"robot2": "wp10"})
    p.on_plan(0, PLAN)
    p.on_feedback(0, 0, ACTION_FAILED, 3.0)
    assert p.counts()["failed"] == 1
    p.on_plan(1, PLAN[1:])
    p.on_feedback(0, 1, ACTION_SUCCEEDED, 4.0)   # late message of plan 0
    assert p.counts() == {"total": 2, "done": 0, "running": 0, "failed": 0}
    assert p.line().endswith("| plan 2")
    snap = p.snapshot()
    assert [a["text"] for a in snap["actions"] if a["plan"] == 2] == [
        "(goto_waypoint robot2 wp0 wp5)", "(goto_waypoint robot2 wp5 wp10)"]


def test_every_plan_stays_on_the_timeline_and_cancelled_is_not_failed():
    p = MissionProgress({"robot2": "wp10"})
    p.on_plan(0, PLAN)
    p.on_dispatch(0, 0, "goto_waypoint", PLAN[0]["params"], 1.0)
    p.on_dispatch(0, 1, "goto_waypoint", PLAN[1]["params"], 1.0)
    p.on_feedback(0, 0, ACTION_FAILED, 3.0)
    p.on_dispatch(0, 1, "cancel_action", PLAN[1]["params"], 3.0)
    p.on_feedback(0, 1, ACTION_FAILED, 3.5)
    p.on_plan(0, PLAN[1:])                      # ROSPlan's plan ids may restart at 0
    p.on_dispatch(0, 1, "goto_waypoint", PLAN[1]["params"], 6.0)
    snap = p.snapshot()
    assert [(pl["plan"], pl["first_dispatch"]) for pl in snap["plans"]] == [(1, 1.0), (2, 6.0)]
    states = [(a["plan"], a["id"], a["state"]) for a in snap["actions"]]
    assert states == [(1, 0, "failed"), (1, 1, "cancelled"), (1, 2, "planned"),
                      (2, 1, "dispatched"), (2, 2, "planned")]


def test_robot_from_the_robot_key_and_live_door_states():
    p = MissionProgress({"c1": "lab"}, robot_key="agent")
    p.on_plan(0, [{"action_id": 0, "name": "goto_waypoint",
                   "params": {"d": "door1", "agent": "c1", "from": "dock", "to": "lab"}}])
    p.on_dispatch(0, 0, "goto_waypoint", {"d": "door1", "agent": "c1", "from": "dock", "to": "lab"}, 0.0)
    p.on_feedback(0, 0, ACTION_SUCCEEDED, 5.0)
    assert p.snapshot()["actions"][0]["robot"] == "c1" and p.arrived == {"c1": 5.0}
    p.on_doors("a=closed,b=open")
    p.on_doors("a=open,junk")
    assert p.snapshot()["doors"] == {"a": "open", "b": "open"}
