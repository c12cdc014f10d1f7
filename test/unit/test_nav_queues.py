"""Queues at busy waypoints (nav/queues.py) on both backends: a robot sent to a waypoint that
others hold for good is answered QUEUED with a path to a waiting place, robots get the waypoint in
the order they came, a place is given up by a path, a park, a cancel, another goal or silence; the
goto's policy waits in a queue without using up attempts; a fleet in the simulator core where two
robots want the same one-slot waypoint one after the other gets both there."""
import os

import pytest

from rosplan_multirobot.execution.fleet import FleetOptions, Mission
from rosplan_multirobot.execution.repair import DriveFailure, RepairPolicy
from rosplan_multirobot.execution.simulated import run_fleet
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import Outcome, PlanRequest
from rosplan_multirobot.nav.queues import WaypointQueues
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator
from rosplan_multirobot.nav.slots import goal_slots
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORRIDORS = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
ROBOTS = ["robot1", "robot2", "robot3"]
GOAL = (9, 4)            # waypoint wp9_4: its neighbours are waypoints or wall, one slot only
BACKENDS = ["grid", "roadmap"]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmap_cache")))


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def make(backend, cache):
    if backend == "grid":
        nav = GridNavigator.from_world(CORRIDORS, robots=ROBOTS)
    else:
        nav = RoadmapNavigator(CORRIDORS, cache=cache, safety_distance=0.46, robots=ROBOTS)
    nav.planning_clock = Clock()
    nav.queueing = True
    for robot, cell in zip(ROBOTS, [(1, 4), (1, 1), (2, 1)], strict=True):
        assert nav.park_on(robot, cell, 0).success
    return nav


def waiting_place_ok(nav, robot, cell):
    slotted = {c for cells in goal_slots(CORRIDORS).values() for c in cells}
    return cell not in slotted and not nav._used_by_other(cell, robot)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_goal_held_for_good_queues_the_robot_with_a_path_to_a_waiting_place(backend, cache):
    nav = make(backend, cache)
    assert nav.plan(PlanRequest("robot1", (1, 4), 0, GOAL)).success
    answer = nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL))
    assert answer.outcome is Outcome.QUEUED and not answer.success
    assert answer.blocking == ("robot1",)
    assert "held for good by robot1" in answer.message and "place 1" in answer.message
    end = answer.steps[-1].cell
    assert end != GOAL and waiting_place_ok(nav, "robot2", end)
    assert nav.queues.waiting() == {GOAL: ["robot2"]}


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_waypoint_goes_to_the_robots_in_the_order_they_came(backend, cache):
    nav = make(backend, cache)
    assert nav.park_on("robot1", GOAL, 0).success          # robot1 stands on the waypoint
    # robot1 stands without a path: a yield move would let robot2 in, so hold it there for good
    assert nav.plan(PlanRequest("robot1", GOAL, 0, GOAL)).success
    first = nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL))
    second = nav.plan(PlanRequest("robot3", (2, 1), 0, GOAL))
    assert (first.outcome, second.outcome) == (Outcome.QUEUED, Outcome.QUEUED)
    assert "promised to robot2 first" in second.message and "place 2" in second.message
    # robot1 drives on; the waypoint is free at the end of its path, but robot2 came first
    assert nav.plan(PlanRequest("robot1", GOAL, 0, (1, 8))).success
    early = nav.plan(PlanRequest("robot3", second.steps[-1].cell if second.steps else (2, 1), 0,
                                 GOAL))
    assert early.outcome is Outcome.QUEUED and early.blocking == ("robot2",)
    turn = nav.plan(PlanRequest("robot2", first.steps[-1].cell, 0, GOAL))
    assert turn.success and turn.steps[-1].cell == GOAL
    assert nav.queues.waiting() == {GOAL: ["robot3"]}
    last = nav.plan(PlanRequest("robot3", early.steps[-1].cell if early.steps else (2, 1), 0,
                                GOAL))
    assert last.outcome is Outcome.QUEUED and last.blocking == ("robot2",)
    assert "held for good by robot2" in last.message


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_batch_queues_in_request_order_and_plans_the_others(backend, cache):
    nav = make(backend, cache)
    assert nav.plan(PlanRequest("robot1", (1, 4), 0, GOAL)).success
    answers = nav.plan_batch([PlanRequest("robot2", (1, 1), 0, GOAL),
                              PlanRequest("robot3", (2, 1), 0, GOAL)])
    assert [a.outcome for a in answers] == [Outcome.QUEUED, Outcome.QUEUED]
    assert nav.queues.waiting() == {GOAL: ["robot2", "robot3"]}


def test_a_place_is_given_up_by_a_park_a_cancel_another_goal_or_silence():
    q = WaypointQueues(stale=10.0)
    assert q.join("a", GOAL, 0.0) == 1 and q.join("b", GOAL, 1.0) == 2
    assert q.join("a", GOAL, 2.0) == 1                    # asking again keeps the place
    assert q.ahead("b", GOAL, 3.0) == ["a"] and q.ahead("c", GOAL, 3.0) == ["a", "b"]
    q.join("a", (1, 1), 4.0)                              # another goal: a leaves GOAL's queue
    assert q.waiting() == {GOAL: ["b"], (1, 1): ["a"]}
    assert q.ahead("c", GOAL, 11.5) == []                 # b has not asked since t = 1
    assert q.waiting() == {(1, 1): ["a"]}
    nav = GridNavigator.from_world(CORRIDORS, robots=ROBOTS)
    nav.queueing = True
    nav.park_on("robot1", (1, 4), 0)
    nav.park_on("robot2", (1, 1), 0)
    assert nav.plan(PlanRequest("robot1", (1, 4), 0, GOAL)).success
    assert nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL)).outcome is Outcome.QUEUED
    nav.park_on("robot2", (1, 1), 0)
    assert nav.queues.waiting() == {}
    assert nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL)).outcome is Outcome.QUEUED
    assert nav.cancel("robot2").ok and nav.queues.waiting() == {}


def test_the_policy_waits_in_a_queue_without_using_up_attempts():
    policy = RepairPolicy(max_attempts=3, queued_delay=2.0, max_queue_wait=100.0, margin=10.0)
    d = policy.decide(DriveFailure.NO_PATH, Outcome.QUEUED, 50, 0.0, None, 90.0)
    assert d.retry and d.delay == 2.0
    assert not policy.decide(DriveFailure.NO_PATH, Outcome.BLOCKED, 3, 0.0, None).retry
    late = policy.decide(DriveFailure.NO_PATH, Outcome.QUEUED, 1, 0.0, None, 101.0)
    assert not late.retry and "101 s in the waypoint's queue" in late.reason
    budget = policy.decide(DriveFailure.NO_PATH, Outcome.QUEUED, 1, 90.0, 100.0, 5.0)
    assert not budget.retry and "time budget" in budget.reason


def test_two_robots_sent_to_a_one_slot_waypoint_both_get_there_in_turn():
    """robot1 drives to the waypoint and on; robot2, sent there at the same time, waits its
    turn near it (no failed attempt, no replan) and gets there after robot1 left."""
    nav = GridNavigator.from_world(CORRIDORS, robots=["robot1", "robot2"])
    nav.queueing = True
    mission = Mission(starts={"robot1": ((1, 4), 0), "robot2": ((1, 1), 0)},
                      goals={"robot1": [GOAL, (1, 8)], "robot2": [GOAL]})
    options = FleetOptions(physics_step=0.04, control_period=0.1, until=300.0, replans=0,
                           policy=RepairPolicy(max_attempts=2))
    report = run_fleet(CORRIDORS, nav, mission, options)
    assert report.all_arrived, report.failures
    assert report.queued >= 1 and report.replans == 0
    assert report.robot_robot == 0 and report.robot_wall == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_freed_waypoint_is_promised_to_the_queue_for_a_few_seconds_only(backend, cache):
    nav = make(backend, cache)
    assert nav.park_on("robot1", GOAL, 0).success
    assert nav.plan(PlanRequest("robot1", GOAL, 0, GOAL)).success
    assert nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL)).outcome is Outcome.QUEUED
    assert nav.plan(PlanRequest("robot1", GOAL, 0, (1, 8))).success      # robot1 leaves
    third = nav.plan(PlanRequest("robot3", (2, 1), 0, GOAL))
    assert third.outcome is Outcome.QUEUED and "promised to robot2 first" in third.message
    nav.planning_clock.now += nav.queues.promise + 1        # robot2 did not come to take it
    start = third.steps[-1].cell if third.steps else (2, 1)
    taken = nav.plan(PlanRequest("robot3", start, 0, GOAL))
    assert taken.success and taken.steps[-1].cell == GOAL


@pytest.mark.parametrize("backend", BACKENDS)
def test_no_robot_queues_behind_holders_that_are_refused_a_path_themselves(backend, cache):
    """robot1 stands on the one-slot waypoint and its own request is refused (it asks from
    where robot3 stands): robot2 sent to the waypoint is refused, not queued; once robot1's
    refusal is STUCK_SECONDS old, robot2 queues again."""
    nav = make(backend, cache)
    assert nav.park_on("robot1", GOAL, 0).success
    assert nav.plan(PlanRequest("robot1", GOAL, 0, GOAL)).success
    refused = nav.plan(PlanRequest("robot1", (2, 1), 0, (1, 8)))
    assert refused.outcome is Outcome.BLOCKED and refused.blocking == ("robot3",)
    answer = nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL))
    assert answer.outcome is Outcome.BLOCKED, answer.message
    assert "not queued: robot1 was refused a path too" in answer.message
    assert nav.queues.waiting() == {}
    nav.planning_clock.now += nav.STUCK_SECONDS + 1
    assert nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL)).outcome is Outcome.QUEUED


def test_queues_are_off_unless_asked_for():
    nav = GridNavigator.from_world(CORRIDORS, robots=ROBOTS)
    nav.park_on("robot1", (1, 4), 0)
    nav.park_on("robot2", (1, 1), 0)
    assert nav.plan(PlanRequest("robot1", (1, 4), 0, GOAL)).success
    answer = nav.plan(PlanRequest("robot2", (1, 1), 0, GOAL))
    assert answer.outcome is Outcome.BLOCKED and "held for good" in answer.message
    assert nav.queues.waiting() == {}
