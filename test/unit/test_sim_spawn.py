"""The ~robots parameter: pose, waypoint and cell forms, and errors naming the entry and key."""
import math

import pytest

from rosplan_multirobot.sim import SpawnError, parse_robots
from rosplan_multirobot.world import load_world


@pytest.fixture(scope="module")
def world():
    return load_world("worlds/doors.yaml")


def test_three_forms(world):
    specs = parse_robots(world, [
        {"name": "robot1", "waypoint": "wp1"},
        {"name": "robot2", "x": 0.75, "y": 1.25, "yaw": 1.0},
        {"name": "robot3", "cell": [13, 3], "heading": "north"},
    ])
    assert [(s.name, s.x, s.y) for s in specs] == [
        ("robot1", 2.25, 2.75), ("robot2", 0.75, 1.25), ("robot3", 6.75, 1.75)]
    assert [s.yaw for s in specs] == [0.0, 1.0, pytest.approx(math.pi / 2)]


def test_yaml_text(world):
    specs = parse_robots(world, "[{name: robot1, waypoint: wp0, heading: west}]")
    assert specs[0].yaw == pytest.approx(math.pi)
    assert parse_robots(world, "") == []


@pytest.mark.parametrize("robots, message", [
    ({"name": "robot1"}, "robots: expected a list of {name, x, y, yaw} / {name, waypoint} / "
                         "{name, cell} entries, got dict"),
    ([{"waypoint": "wp1"}], "robots[0].name: expected a ROS name like robot1, got None"),
    ([{"name": "robot1"}], "robots[0] (robot1): give exactly one of x and y, waypoint, or cell"),
    ([{"name": "robot1", "x": 1.0}], "robots[0] (robot1): missing key 'y'"),
    ([{"name": "robot1", "waypoint": "wp99"}],
     "robots[0] (robot1).waypoint: unknown waypoint 'wp99' in world doors"),
    ([{"name": "robot1", "cell": [0, 0]}],
     "robots[0] (robot1): start (0.25, 0.25) is in cell [0, 0], which is a wall"),
    ([{"name": "robot1", "waypoint": "wp1", "heading": "up"}],
     "robots[0] (robot1).heading: unknown heading 'up' (use radians or east/north/west/south)"),
    ([{"name": "robot1", "waypoint": "wp1", "speed": 2}], "robots[0] (robot1): unknown key(s) speed"),
    ([{"name": "robot1", "x": 0.6, "y": 1.0}],
     "robots[0] (robot1): a robot of radius 0.18 m at (0.60, 1.00) overlaps wall cell [0, 1]"),
    ([{"name": "robot1", "cell": [9, 2]}],
     "robots[0] (robot1): a robot of radius 0.18 m at (4.75, 1.25) overlaps closed door b"),
    ([{"name": "robot1", "waypoint": "wp1"}, {"name": "robot1", "waypoint": "wp0"}],
     "robots[1] (robot1): duplicate robot name"),
    ([{"name": "robot1", "waypoint": "wp1"}, {"name": "robot2", "x": 2.4, "y": 2.75}],
     "robots[1] (robot2): start overlaps robot1 (centres 0.15 m apart, need 0.36)"),
])
def test_errors(world, robots, message):
    with pytest.raises(SpawnError) as err:
        parse_robots(world, robots)
    assert str(err.value) == message
