"""Orders handed to a running fleet (execution/lifelong.OrderFeed through
execution/simulated.run_fleet's feed, issue 30): three robots in a small room, five orders
arriving while they work. Both policies complete every order; splice gives an order to the
nearest idle robot at once and never leaves a robot idle while an order waits; wait_for_plan
holds orders arriving during a batch until every robot of it has finished."""
import pytest

from rosplan_multirobot.execution.fleet import AgentState, FleetOptions, Mission
from rosplan_multirobot.execution.lifelong import SPLICE, WAIT_FOR_PLAN, OrderFeed
from rosplan_multirobot.execution.simulated import run_fleet
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.scenario.orders import Order
from rosplan_multirobot.world import open_world

WORLD = open_world(14, 8, waypoints={"p1": (2, 3), "p2": (11, 3), "p3": (6, 4),
                                     "q1": (2, 6), "q2": (11, 6), "q3": (7, 1)})
STARTS = {"robot1": ((1, 1), 0), "robot2": ((12, 1), 0), "robot3": ((6, 6), 0)}
ORDERS = [Order("order1", 0.2, "p2", "q1", False),    # nearest: robot2 (3 moves to p2)
          Order("order2", 0.3, "p1", "q2", False),    # robot1 (3 moves to p1)
          Order("order3", 0.4, "p3", "q3", False),    # robot3, the one left
          Order("order4", 0.5, "p1", "q3", False),    # every robot busy: it waits
          Order("order5", 5.0, "p2", "q1", False)]
# a coarse physics step and a 10 Hz loop, as test_fleet_missions: a few seconds of wall time
OPTIONS = dict(physics_step=0.04, control_period=0.1, until=300.0)


class WatchedFeed(OrderFeed):
    """The feed, checked after every tick: under splice no robot stands idle while an order
    that has arrived waits."""

    def tick(self, run, now):
        super().tick(run, now)
        idle = [r for r in run.robots() if run.state_of(r) is AgentState.IDLE
                and run.goals_left(r) == 0]
        if self.policy == SPLICE and idle:
            assert not self._waiting, "%s idle at %.1f s while %s waits" % (
                idle, now, [rec.order.name for rec in self._waiting])


def run(policy):
    nav = GridNavigator.from_world(WORLD, robots=sorted(STARTS), doors_passable=False)
    options = FleetOptions(**OPTIONS)
    feed = WatchedFeed(WORLD, ORDERS, policy, options.control_period)
    report = run_fleet(WORLD, nav, Mission(STARTS, {r: [] for r in STARTS}), options, feed=feed)
    return feed, report, {rec.order.name: rec for rec in feed.records}


@pytest.mark.parametrize("policy", [SPLICE, WAIT_FOR_PLAN])
def test_both_policies_complete_every_order_without_contact(policy):
    feed, report, recs = run(policy)
    summary = feed.summary(OPTIONS["until"], len(STARTS))
    assert summary.completed == 5 and summary.waiting == summary.in_progress == 0, recs
    assert report.robot_robot == 0 and report.robot_wall == 0
    assert report.sim_time < OPTIONS["until"]       # the run ends once every order is done
    assert 0 < summary.utilisation < 1
    for rec in recs.values():
        assert rec.order.arrival <= rec.assigned < rec.completed


def test_splice_gives_each_order_to_the_nearest_idle_robot_at_once():
    feed, _, recs = run(SPLICE)
    assert {n: recs[n].robot for n in ("order1", "order2", "order3")} == {
        "order1": "robot2", "order2": "robot1", "order3": "robot3"}
    for n in ("order1", "order2", "order3"):
        assert recs[n].assigned - recs[n].order.arrival <= OPTIONS["control_period"] + 1e-9
    # order4 waited for the first robot to finish: it went out as that one's order completed
    first_done = min(recs[n].completed for n in ("order1", "order2", "order3"))
    assert first_done <= recs["order4"].assigned <= first_done + 2 * OPTIONS["control_period"]
    assert feed.idle_while_waiting == 0 and feed.batches == 0


def test_wait_for_plan_holds_orders_until_the_running_batch_has_finished():
    feed, _, recs = run(WAIT_FOR_PLAN)
    # order1 found no batch running and went out alone; the rest waited for its robot
    assert recs["order1"].robot == "robot2"
    for n in ("order2", "order3", "order4"):
        assert recs[n].assigned >= recs["order1"].completed
    # the next batch: three orders, one per robot; order5 waited for all three
    batch2 = [recs[n] for n in ("order2", "order3", "order4")]
    assert len({rec.robot for rec in batch2}) == 3
    assert recs["order5"].assigned >= max(rec.completed for rec in batch2)
    assert feed.batches == 3
    splice_feed, _, splice_recs = run(SPLICE)
    last = max(rec.completed for rec in recs.values())
    assert max(rec.completed for rec in splice_recs.values()) < last


class BadGoals:
    """A feed handing out goals FleetRun.add_goals must refuse, each leaving the robot idle."""

    def __init__(self):
        self.refused = []

    def tick(self, run, now):
        for robot, cells in (("nobody", [(2, 3)]), ("robot1", []), ("robot1", [(0, 3)]),
                             ("robot1", [(2, 3), (40, 3)])):
            with pytest.raises(ValueError) as caught:
                run.add_goals(robot, cells, now)
            self.refused.append(str(caught.value))
            assert run.state_of("robot1") is AgentState.IDLE and run.goals_left("robot1") == 0

    def done(self, now):
        return True


def test_add_goals_refuses_an_unknown_robot_no_goal_and_a_wall_and_changes_nothing():
    nav = GridNavigator.from_world(WORLD, robots=sorted(STARTS), doors_passable=False)
    feed = BadGoals()
    report = run_fleet(WORLD, nav, Mission(STARTS, {r: [] for r in STARTS}),
                       FleetOptions(**OPTIONS), feed=feed)
    assert report.all_arrived and report.sim_time < 1.0     # nothing to do: it ends at once
    assert "unknown robot 'nobody'" in feed.refused[0]
    assert "no goal given for robot1" in feed.refused[1]
    assert "(0, 3) of robot1 are off the map or on a wall of open" in feed.refused[2]
    assert "(40, 3)" in feed.refused[3] and "(2, 3)" not in feed.refused[3]
