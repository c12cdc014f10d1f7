"""The plaza worlds of bench/fleet_live.py: bench/plaza_world.py makes the shipped plaza50 and
plaza100 worlds, and the bench runs each size on the smallest plaza with a bay per robot."""
import importlib.util
import os

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "bench", name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


plaza_world = load("plaza_world")
fleet_live = load("fleet_live")


@pytest.mark.parametrize("columns, rows, world", [(10, 5, "plaza50.yaml"),
                                                  (10, 10, "plaza100.yaml")])
def test_the_generator_makes_the_shipped_world(columns, rows, world):
    with open(os.path.join(ROOT, "worlds", world)) as f:
        shipped = yaml.safe_load(f)
    made = yaml.safe_load(plaza_world.plaza_yaml(columns, rows, shipped["name"], "x"))
    assert made == shipped


def test_plaza100_keeps_plaza50s_lanes_and_gaps():
    grid, places = plaza_world.plaza_cells(10, 10)
    assert len(grid) == 46 and {len(row) for row in grid} == {34}
    at = {name: (x, y) for name, x, y in places}
    assert len(at) == 200
    # front row of bays, pillar rows and nearest stations two, four and five cells apart as in
    # plaza50 (front bays at y = 10, pillars at 12-13, stations from 15)
    assert at["d0_0"] == (3, 20) and at["d0_9"] == (3, 2)
    assert at["s0_9"] == (3, 25) and at["s0_0"] == (3, 43)
    assert grid[len(grid) - 1 - 22][7:9] == "##" and grid[len(grid) - 1 - 21][7:9] == ".."
    for x, y in at.values():
        assert grid[len(grid) - 1 - y][x] == "."


def test_sizes_up_to_50_stay_on_plaza50_and_larger_ones_go_to_plaza100():
    assert os.path.basename(fleet_live.plaza_for(50)[0]) == "plaza50.yaml"
    assert os.path.basename(fleet_live.plaza_for(8)[0]) == "plaza50.yaml"
    assert os.path.basename(fleet_live.plaza_for(51)[0]) == "plaza100.yaml"
    assert os.path.basename(fleet_live.plaza_for(100)[0]) == "plaza100.yaml"
    with pytest.raises(ValueError, match="plaza100.yaml.*100 bays, asked for 101"):
        fleet_live.plaza_for(101)


def test_the_100_robots_have_a_bay_and_a_station_each_on_plaza100():
    places = fleet_live.robot_places(100)
    with open(os.path.join(ROOT, "worlds", "plaza100.yaml")) as f:
        waypoints = yaml.safe_load(f)["waypoints"]
    bays = [bay for _, bay, _ in places]
    stations = [station for _, _, station in places]
    assert len(set(bays)) == len(set(stations)) == 100
    assert set(bays) | set(stations) <= set(waypoints)
    # the first 50 are the plaza50 mission's robots on the same bays and stations
    assert places[:50] == fleet_live.robot_places(50)
