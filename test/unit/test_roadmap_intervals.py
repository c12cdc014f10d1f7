"""The roadmap search by safe intervals (RoadmapPlanner._by_intervals) against the tick-by-tick
search it replaces: on the same reservations both find a path or both fail, the interval
search's trajectories keep the safety distance and reserve cleanly, and it arrives no later
than the tick search but for the heading approximation both share."""
import os
import random

import pytest
from seed_sims import SIM2

from rosplan_multirobot.execution.fleet import random_mission
from rosplan_multirobot.nav.navigator import PlanRequest
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator, check_trajectories
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAFETY = 0.46


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmap_cache")))


def last_request_both_ways(world, cache, starts, goals, last):
    """Every robot but `last` planned (tick search) into the table; then `last` planned on
    that same table by each search."""
    nav = RoadmapNavigator(world, cache=cache, safety_distance=SAFETY, robots=sorted(starts),
                           open_doors=list(world.doors))
    nav.complete.enabled = False
    nav.planner.safe_intervals = False
    for r, (cell, h) in starts.items():
        assert nav.park_on(r, cell, h).success
    others = [PlanRequest(r, starts[r][0], starts[r][1], goals[r]) for r in sorted(starts) if r != last]
    nav.plan_batch(others)
    out = {}
    for sipp in (False, True):
        table = nav.table.copy()
        nav.planner.safe_intervals = sipp
        start = world.cell_center(starts[last][0])
        plan = nav.planner.plan(table, last, start, starts[last][1] * 1.5707963267948966,
                                world.cell_center(goals[last]), table.base_time, (),
                                nav.disabled_edges())
        out[sipp] = (plan, table)
    return out


def check(out, last):
    ticks, intervals = out[False][0], out[True][0]
    assert ticks.success == intervals.success, (ticks.reason, intervals.reason)
    if not intervals.success:
        return 0
    table = out[True][1]
    assert table.first_conflict(last, intervals.trajectory) is None
    trajectories = {r: table.trajectory(r) for r in table.robots if r != last}
    trajectories[last] = intervals.trajectory
    assert check_trajectories(trajectories, SAFETY, sample_step=0.05).ok
    # the same moves and checks: never much later (the heading approximation both share)
    assert intervals.trajectory.end_time <= ticks.trajectory.end_time + 2.0
    return intervals.expansions - ticks.expansions


def test_simulation_2_robots_planned_last(cache):
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    starts = {r: (s, 0 if s[0] == 1 else 2) for r, (s, _) in SIM2.items()}
    goals = {r: g for r, (_, g) in SIM2.items()}
    fewer = [check(last_request_both_ways(world, cache, starts, goals, last), last)
             for last in sorted(SIM2)[::3]]
    assert sum(fewer) < 0             # fewer states in all: no state per tick of waiting


@pytest.mark.parametrize("seed", [0, 1])
def test_random_warehouse_missions(cache, seed):
    world = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
    mission = random_mission(world, 8, random.Random(seed))
    goals = {r: g[0] for r, g in mission.goals.items()}
    for last in sorted(mission.starts)[:2]:
        check(last_request_both_ways(world, cache, mission.starts, goals, last), last)
