"""Generated warehouses (scenario/warehouses.py, issue 26): connected, seeded, varied, one
door corridor of one cell, and scenarios the scenario tool's own validation accepts with robots
crossing the door both ways."""
import os

import pytest

from rosplan_multirobot.scenario import load_scenario
from rosplan_multirobot.scenario.__main__ import main as scenario_cli
from rosplan_multirobot.scenario.warehouses import (
    DOOR,
    DOOR_HALL,
    DOOR_ROOM,
    WarehouseError,
    connected,
    crossing_robots,
    default_crossing,
    free_cells,
    generate_warehouse,
    main,
    warehouse_scenario,
)
from rosplan_multirobot.world import load_world, world_to_data

SEEDS = range(8)
SIZES = (16, 32)


@pytest.mark.parametrize("robots", SIZES)
@pytest.mark.parametrize("seed", SEEDS)
def test_every_free_cell_is_connected_with_the_door_open(seed, robots):
    house = generate_warehouse(seed, robots)
    assert connected(house.world)
    # ... and the door is the only way between hall and rooms: closed, it splits them
    groups = house.world.regions(open_doors=[])
    assert len(groups) == 2
    assert not any({DOOR_HALL, DOOR_ROOM} <= g for g in groups)


def test_connected_sees_an_isolated_cell():
    from rosplan_multirobot.world import parse_world
    grid = ["#####", "#..##", "###.#", "#####"]
    assert not connected(parse_world({"resolution": 0.5, "grid": grid, "waypoints": {}}))
    grid[2] = "#...#"
    assert connected(parse_world({"resolution": 0.5, "grid": grid, "waypoints": {}}))


@pytest.mark.parametrize("robots", SIZES)
def test_the_same_seed_gives_the_same_world_and_scenario(robots):
    a, b = generate_warehouse(5, robots), generate_warehouse(5, robots)
    assert world_to_data(a.world) == world_to_data(b.world)
    assert warehouse_scenario(a) == warehouse_scenario(b)


@pytest.mark.parametrize("robots", SIZES)
def test_different_seeds_give_different_layouts(robots):
    grids = {tuple(world_to_data(generate_warehouse(s, robots).world)["grid"]) for s in SEEDS}
    assert len(grids) == len(SEEDS)
    houses = [generate_warehouse(s, robots) for s in SEEDS]
    # rack counts, door positions and room counts vary, not only the waypoints
    assert len({len(h.world.walls) for h in houses}) > 1
    assert len({h.door_cell for h in houses}) > 1
    assert len({len(h.rooms) for h in houses}) > 1


@pytest.mark.parametrize("robots", SIZES)
@pytest.mark.parametrize("seed", SEEDS)
def test_the_door_corridor_is_one_cell_wide(seed, robots):
    house = generate_warehouse(seed, robots)
    world = house.world
    door = world.doors[DOOR]
    assert door.cells == (house.door_cell,)
    assert house.door_cell in house.corridor and len(house.corridor) >= 2
    xs = {c[0] for c in house.corridor}
    ys = {c[1] for c in house.corridor}
    vertical = len(xs) == 1
    assert vertical and len(ys) == len(house.corridor)
    for (x, y) in house.corridor:
        # walls on both sides of every corridor cell
        assert world.is_wall((x - 1, y)) and world.is_wall((x + 1, y)), (x, y)
    free = free_cells(world)
    assert all(c in free for c in house.corridor)
    # the mouths are the cells just beyond the corridor's ends
    (hx, hy), (rx, ry) = world.waypoints[DOOR_HALL], world.waypoints[DOOR_ROOM]
    ends = sorted(y for _, y in house.corridor)
    assert hx == rx == house.corridor[0][0]
    assert {hy, ry} == {ends[0] - 1, ends[-1] + 1}
    assert set(door.between) == set(door.operated_from) == {DOOR_HALL, DOOR_ROOM}


def test_resolution_and_sizes():
    small, big = generate_warehouse(0, 16), generate_warehouse(0, 32)
    assert small.world.resolution == big.world.resolution == 0.5
    assert 17 <= small.world.width <= 22 and 13 <= small.world.height <= 16
    assert small.world.width * small.world.height < big.world.width * big.world.height


@pytest.mark.parametrize("robots", SIZES)
@pytest.mark.parametrize("seed", (0, 1, 2))
def test_scenario_validates_and_crosses_both_ways(tmp_path, seed, robots):
    out = str(tmp_path / "w")
    assert main(["--seed", str(seed), "--robots", str(robots), "--out", out]) == 0
    assert sorted(os.listdir(out)) == ["scenario.yaml", "world.yaml"]
    scenario = load_scenario(os.path.join(out, "scenario.yaml"))   # validate() runs here
    assert len(scenario.robots) == robots
    assert set(scenario.goals.robots) == set(scenario.robots)
    assert scenario.doors_open == {DOOR: False}
    door_robots = [r for r in scenario.robots.values() if "open_door" in r.capabilities]
    assert 1 <= len(door_robots) <= 3
    starts = [r.start for r in scenario.robots.values()]
    goals = list(scenario.goals.robots.values())
    assert len(set(starts)) == len(starts) and len(set(goals)) == len(goals)
    assert not set(starts) & set(goals)
    house = generate_warehouse(seed, robots)
    world = load_world(os.path.join(out, "world.yaml"))
    assert world_to_data(world)["grid"] == world_to_data(house.world)["grid"]
    ways = crossing_robots(house, warehouse_scenario(house))
    assert len(ways) >= 5 and len(ways) == default_crossing(robots)
    assert set(ways.values()) == {"in", "out"}
    # the scenario tool's own command line accepts it too
    assert scenario_cli(["validate", os.path.join(out, "scenario.yaml")]) == 0


def test_bad_arguments_are_refused():
    with pytest.raises(WarehouseError, match="robots"):
        generate_warehouse(0, 1)
    with pytest.raises(WarehouseError, match="seed"):
        generate_warehouse("0", 16)     # type: ignore[arg-type]
    house = generate_warehouse(0, 16)
    with pytest.raises(WarehouseError, match="crossing"):
        warehouse_scenario(house, crossing=17)
    assert main(["--seed", "0", "--robots", "1", "--out", "/nonexistent/x"]) == 2
