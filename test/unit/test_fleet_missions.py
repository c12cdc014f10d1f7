"""Thirty random warehouse missions (seeded) of 20 to 30 robots, each driven through the simulator
core without ROS (execution/simulated.run_fleet): nav's grid backend, the robots' path followers,
local repair and yield moves, contacts counted by the physics. Every robot arrives at every goal
and no two robots touch."""
import os
import random

import pytest

from rosplan_multirobot.execution.fleet import FleetOptions, random_mission
from rosplan_multirobot.execution.simulated import run_fleet
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WAREHOUSE = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
# a coarser physics step and a 10 Hz loop than the ROS runs: thirty missions in well under a
# minute; speeds +-30 % around nominal
OPTIONS = dict(physics_step=0.04, control_period=0.1, until=400.0)


def speed_factors(robots, rng):
    return {r: 1.0 + 0.3 * rng.uniform(-1, 1) for r in robots}


@pytest.mark.parametrize("seed", range(30))
def test_a_random_warehouse_mission_every_robot_arrives_without_contact(seed):
    rng = random.Random(seed)
    robots = rng.randint(20, 30)
    mission = random_mission(WAREHOUSE, robots, rng)
    nav = GridNavigator.from_world(WAREHOUSE, robots=list(mission.starts), doors_passable=False,
                                   open_doors=list(WAREHOUSE.doors))
    options = FleetOptions(speed_factors=speed_factors(mission.starts, rng), **OPTIONS)
    report = run_fleet(WAREHOUSE, nav, mission, options)
    assert report.all_arrived, report.failures
    assert report.robot_robot == 0, report.contacts
