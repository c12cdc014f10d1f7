"""World files: the two seed worlds load with their agreed contents; bad files get errors that
name the file and the key or row at fault."""
import os
import textwrap

import pytest

from rosplan_multirobot.world import WorldError, load_world, parse_world

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def world_path(name):
    return os.path.join(ROOT, "worlds", name)


def test_doors_world_matches_simulation_1():
    w = load_world(world_path("doors.yaml"))
    assert (w.name, w.width, w.height, w.resolution) == ("doors", 16, 11, 0.5)
    assert sorted(w.waypoints, key=lambda n: int(n[2:])) == ["wp%d" % i for i in range(11)]
    assert w.waypoints["wp1"] == (4, 5) and w.waypoints["wp0"] == (1, 2)
    assert w.doors["a"].cells == ((9, 8),) and w.doors["b"].cells == ((9, 2),)
    assert w.doors["b"].between == ("wp5", "wp8")
    assert w.doors["b"].operated_from == ("wp3", "wp6")
    assert not w.doors["a"].initially_open and not w.doors["b"].initially_open
    assert w.waypoint_position("wp1") == (2.25, 2.75)


def test_doors_world_connectivity_follows_doors():
    w = load_world(world_path("doors.yaml"))
    assert ("wp5", "wp8") not in w.connections()
    assert ("wp5", "wp8") in w.connections(open_doors=["b"])
    assert ("wp4", "wp7") not in w.connections(open_doors=["b"])
    assert ("wp0", "wp6") in w.connections()
    assert not w.is_free((9, 2)) and w.is_free((9, 2), open_doors=["b"])


def test_corridors_world_matches_simulations_2_and_3():
    w = load_world(world_path("corridors.yaml"))
    assert (w.width, w.height) == (11, 10)
    assert w.doors == {}
    # the open cells the thesis' printed paths use
    for y in (1, 2, 4, 5):
        assert all(w.is_free((x, y)) for x in range(1, 10))
    assert [x for x in range(11) if w.is_free((x, 3))] == [1, 2, 8, 9]
    assert [x for x in range(11) if w.is_free((x, 6))] == [1, 2, 8, 9]
    assert [x for x in range(11) if w.is_free((x, 7))] == [1, 2, 3, 4, 5, 8, 9]
    assert [x for x in range(11) if w.is_free((x, 8))] == [1, 8, 9]
    assert len(w.regions()) == 1


def test_cell_of_inverts_cell_center():
    w = load_world(world_path("corridors.yaml"))
    for cell in [(0, 0), (3, 5), (10, 9)]:
        assert w.cell_of(*w.cell_center(cell)) == cell
    assert w.waypoint_at((9, 8)) == "wp9_8" and w.waypoint_at((0, 0)) is None


GOOD = """\
name: tiny
resolution: 0.5
grid:
  - "#####"
  - "#.D.#"
  - "#####"
waypoints: {w1: [1, 1], w2: [3, 1]}
doors:
  d: {cells: [[2, 1]], between: [w1, w2], initially: open}
"""


def write(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def test_small_good_file(tmp_path):
    w = load_world(write(tmp_path, GOOD))
    assert w.name == "tiny" and w.origin == (0.0, 0.0)
    assert w.doors["d"].initially_open and w.doors["d"].operated_from == ("w1", "w2")
    assert ("w1", "w2") in w.connections()


@pytest.mark.parametrize("change, message", [
    (("resolution: 0.5", "resolution: -1"),
     "key 'resolution': expected metres per cell, a number from 0.001 to 1000, got -1"),
    (("resolution: 0.5\n", ""), "missing key 'resolution'"),
    (('  - "#.D.#"', '  - "#.D.##"'),
     "grid row 2 (from the top): 6 cells, expected 5 like the first row"),
    (('  - "#.D.#"', '  - "#.DX#"'),
     "grid row 2 (from the top), column 4: unknown cell 'X' (use '#' wall, '.' free, 'D' door)"),
    (("w2: [3, 1]", "w2: [4, 1]"), "waypoints.w2: cell [4, 1] is a wall"),
    (("w2: [3, 1]", "w2: [9, 1]"), "waypoints.w2: cell [9, 1] is off the 5x3 grid"),
    (("w2: [3, 1]", "w2: [3]"), "waypoints.w2: expected a cell [x, y] of integers, got [3]"),
    (("between: [w1, w2]", "between: [w1, w9]"), "doors.d: unknown waypoint 'w9'"),
    (("initially: open", "initially: ajar"),
     "doors.d.initially: expected 'open' or 'closed', got 'ajar'"),
    (("cells: [[2, 1]]", "cells: [[1, 1]]"),
     "doors.d.cells: cell [1, 1] is not marked 'D' in the grid"),
    (("name: tiny", "name: tiny\ncolour: red"), "unknown key(s): colour"),
    (("resolution: 0.5", "resolution: 0.5\norigin: [1.0]"),
     "key 'origin': expected [x, y] in metres, finite and within 1e+07, got [1.0]"),
    (("w2: [3, 1]", "w2: [2, 1]"), "waypoints.w2: cell [2, 1] is a door cell"),
    (("cells: [[2, 1]], ", ""), "doors.d: missing key 'cells'"),
    (("between: [w1, w2]", "between: w1"), "doors.d.between: expected two different waypoint names"),
])
def test_bad_file_names_key_or_row(tmp_path, change, message):
    old, new = change
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(WorldError) as err:
        load_world(path)
    assert str(err.value) == "%s: %s" % (path, message)


def test_door_cell_without_door(tmp_path):
    path = write(tmp_path, GOOD.split("doors:")[0])
    with pytest.raises(WorldError) as err:
        load_world(path)
    assert str(err.value) == "%s: grid: door cell(s) [[2, 1]] belong to no door in 'doors'" % path


def test_unreadable_and_invalid_yaml(tmp_path):
    missing = str(tmp_path / "none.yaml")
    with pytest.raises(WorldError, match="none.yaml: cannot read world file: No such file"):
        load_world(missing)
    with pytest.raises(WorldError, match=r"bad.yaml:2:1: not valid YAML"):
        load_world(write(tmp_path, "grid: [unclosed\n"))


def test_parse_world_rejects_non_mapping():
    with pytest.raises(WorldError, match="^<memory>: expected a mapping"):
        parse_world(["not", "a", "mapping"])


def test_save_and_load_round_trip(tmp_path):
    from rosplan_multirobot.world import open_world, save_world
    for world in (load_world(world_path("doors.yaml")), open_world(6, 4, waypoints={"w": (2, 2)})):
        path = str(tmp_path / ("%s.yaml" % world.name))
        save_world(world, path)
        again = load_world(path)
        assert (again.name, again.width, again.height, again.walls, again.waypoints,
                again.doors) == (world.name, world.width, world.height, world.walls,
                                 world.waypoints, world.doors)


def test_open_world_is_walled_all_round():
    from rosplan_multirobot.world import open_world
    w = open_world(5, 4)
    assert len(w.walls) == 2 * 5 + 2 * 2
    assert w.is_free((1, 1)) and w.is_free((3, 2)) and not w.is_free((4, 2))
    with pytest.raises(WorldError, match="at least 3x3 cells, got 2x9"):
        open_world(2, 9)
