"""World files: non-finite or absurd resolution and origin, oversized grids, names that cannot be
PDDL objects, doors far from their waypoints and bad poses are refused with the file and the key,
in world.py, so every node that loads a world (simulator, nav, world_server, scenario tool) gets
the same clear error."""
import importlib
import os
import textwrap
import time

import pytest

from rosplan_multirobot import world as world_module
from rosplan_multirobot.world import MAX_CELLS, WorldError, load_world, parse_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
ROOMS = """\
name: rooms
resolution: 0.5
grid:
  - "#########"
  - "#...#...#"
  - "#...D...#"
  - "#...#####"
  - "#...#...#"
  - "#########"
waypoints: {w1: [1, 3], w2: [3, 3], w3: [5, 3], w4: [6, 1], w5: [1, 1]}
doors:
  d: {cells: [[4, 3]], between: [w2, w3], operated_from: [w2], initially: closed}
"""


def load_text(tmp_path, text):
    path = tmp_path / "world.yaml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def refused(tmp_path, old, new, message):
    assert old in ROOMS
    path = load_text(tmp_path, ROOMS.replace(old, new))
    with pytest.raises(WorldError) as err:
        load_world(path)
    text = str(err.value)
    assert text.startswith(path + ": ")
    assert message in text
    return text


def test_the_rooms_world_itself_loads(tmp_path):
    world = load_world(load_text(tmp_path, ROOMS))
    assert world.doors["d"].between == ("w2", "w3")


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "0", "1e-9", "1e9", "true", "'0.5'", "[0.5]"])
def test_a_bad_resolution_names_the_key(tmp_path, value):
    refused(tmp_path, "resolution: 0.5", "resolution: %s" % value, "key 'resolution'")


@pytest.mark.parametrize("value", ["[.nan, 0]", "[0, .inf]", "[-.inf, 0]", "[1e300, 0]", "[0, 1e8]", "[true, 0]",
                                   "[0, '1']", "[0, 0, 0]", "{x: 0}"])
def test_a_bad_origin_names_the_key(tmp_path, value):
    refused(tmp_path, "resolution: 0.5", "resolution: 0.5\norigin: %s" % value, "key 'origin'")


def test_a_grid_wider_than_the_limit_is_refused_before_it_is_read():
    rows = ["." * 10_000_000]
    with pytest.raises(WorldError, match="key 'grid': 10000000 x 1 = 10000000 cells, more than the %d" % MAX_CELLS):
        parse_world({"resolution": 0.5, "grid": rows, "waypoints": {}}, "wide.yaml")


@pytest.mark.parametrize("name", ["WP1", "1wp", "wp 1", "wp;1", "wp(1", "wp.1", "_w", "w" * 101, "?w", "-"])
def test_waypoint_names_must_be_pddl_objects(tmp_path, name):
    refused(tmp_path, "w5: [1, 1]", "'%s': [1, 1]" % name, "is not a usable name")


def test_a_numeric_waypoint_name_is_refused(tmp_path):
    refused(tmp_path, "w5: [1, 1]", "5: [1, 1]", "waypoints.5: '5' is not a usable name")


def test_a_door_named_like_a_waypoint_is_refused(tmp_path):
    text = ROOMS.replace("  d: {", "  w1: {")
    path = load_text(tmp_path, text)
    with pytest.raises(WorldError, match="doors.w1: a waypoint has this name too"):
        load_world(path)


@pytest.mark.parametrize("old,new,key", [
    ("between: [w2, w3]", "between: [w2, w4]", "doors.d.between: waypoint w4 is not beside the door"),
    ("between: [w2, w3]", "between: [w5, w3]", ""),   # w5 shares w2's room: the room borders the door
    ("operated_from: [w2]", "operated_from: [w4]", "doors.d.operated_from: waypoint w4 is not beside the door"),
    ("between: [w2, w3]", "between: [w2, w2]", "doors.d.between: expected two different waypoint names"),
    ("operated_from: [w2]", "operated_from: []", "doors.d.operated_from: expected a non-empty list"),
    ("operated_from: [w2]", "operated_from: [[w2]]", "doors.d: unknown waypoint ['w2']"),
])
def test_a_door_far_from_its_waypoints_is_refused(tmp_path, old, new, key):
    if not key:
        load_world(load_text(tmp_path, ROOMS.replace(old, new)))
        return
    refused(tmp_path, old, new, key)


@pytest.mark.parametrize("pose,message", [
    ([float("nan"), 1.0], "robots.r1[0]: expected a finite number, got nan"),
    ([1.0, float("inf")], "robots.r1[1]: expected a finite number, got inf"),
    ([1.0, 1.0, float("nan")], "robots.r1[2]: expected a finite number"),
    ([1.0, True], "robots.r1[1]: expected a finite number, got True"),
    ([1.0], "robots.r1: expected [x, y] or [x, y, yaw]"),
    ("1, 1", "robots.r1: expected [x, y] or [x, y, yaw]"),
    ([100.0, 0.7], "robots.r1: (100, 0.7) is off the 9x6 map"),
    ([0.2, 0.2], "robots.r1: (0.2, 0.2) is on a wall (cell [0, 0])"),
    ([1e308, 1e308], "off the 9x6 map"),
])
def test_bad_poses_name_the_world_and_the_key(tmp_path, pose, message):
    world = load_world(load_text(tmp_path, ROOMS))
    with pytest.raises(WorldError) as err:
        world.check_pose(pose, "robots.r1")
    assert message in str(err.value)
    assert str(err.value).startswith(world.path)


def test_cell_of_a_non_finite_position_is_a_world_error(tmp_path):
    world = load_world(load_text(tmp_path, ROOMS))
    with pytest.raises(WorldError, match="position \\(nan, 1.0\\) is not a pair of finite numbers"):
        world.cell_of(float("nan"), 1.0)
    assert world.check_pose([0.75, 0.75, 0.0], "robots.r1") == (1, 1)


def test_every_shipped_world_passes_the_checks():
    worlds = os.path.join(ROOT, "worlds")
    for name in sorted(os.listdir(worlds)):
        if name.endswith(".yaml"):
            load_world(os.path.join(worlds, name))


# ---- issue 31: the file itself (encoding, YAML aliases, odd files), in every reader ------------
DATA = os.path.join(ROOT, "test", "robustness", "data")


def refused_file(path, where, message):
    """The WorldError of load_world(path): '<path>:<line>:<column>: ...', short, no traceback text."""
    with pytest.raises(WorldError) as err:
        load_world(path)
    text = str(err.value)
    assert text.startswith(path + where), text
    assert message in text and len(text) < 400, text
    return text


@pytest.mark.parametrize("name,where,message", [
    ("alias_bomb_world.yaml", ":7:8: ", "YAML alias *a refused"),
    ("not_utf8_world.yaml", ":1:41: ", "not valid UTF-8 (byte 0xe9); save the file as UTF-8"),
])
def test_a_hostile_world_file_is_refused_naming_file_and_line(name, where, message):
    refused_file(os.path.join(DATA, name), where, message)


@pytest.mark.parametrize("old,new,where,message", [
    ('  - "#...#...#"\n  - "#...D', '  - "#...#...#"\n  - "#.\x00.D', ":6:8: ", "character #x0000 is not allowed in YAML"),
    ("name: rooms", "name: ro\x1b[2Joms", ":1:9: ", "character #x001b is not allowed in YAML"),
    ("resolution: 0.5", "resolution: &r 0.5", "", ""),   # an anchor nothing refers to is harmless
    ("operated_from: [w2], initially: closed}", "operated_from: [w2], <<: *b}", ":13:68: ", "YAML alias *b refused"),
    ("waypoints: {w1: [1, 3]", "waypoints: {w1: " + "[" * 100 + "1" + "]" * 100, ":10:79: ",
     "nested deeper than 64 levels"),
])
def test_characters_aliases_and_nesting_yaml_must_not_have_name_the_line(tmp_path, old, new, where, message):
    assert old in ROOMS
    text = ROOMS.replace(old, new)
    if "<<" in new:       # the anchor (refused is the alias, before any key is looked at)
        text = "base: &b {initially: closed}\n" + text
    path = tmp_path / "world.yaml"
    path.write_bytes(text.encode("utf-8"))
    if not message:
        load_world(str(path))
        return
    refused_file(str(path), where, message)


@pytest.mark.parametrize("data,where", [
    (b"name: rooms\ngrid: ['#\xff#']\n", ":2:10: "),
    (b"\xef\xbb\xbfname: r\xc3\xa9\xc3\xa9\xc3\n", ":1:11: "),      # a BOM, then a cut-off sequence
])
def test_invalid_utf8_names_line_and_column(tmp_path, data, where):
    path = tmp_path / "world.yaml"
    path.write_bytes(data)
    refused_file(str(path), where, "not valid UTF-8")


def test_a_fifo_a_directory_and_a_device_are_refused_without_blocking(tmp_path):
    fifo = str(tmp_path / "fifo.yaml")
    os.mkfifo(fifo)       # no writer: open() would wait for one
    start = time.monotonic()
    for path in (fifo, str(tmp_path), "/dev/zero"):
        assert refused_file(path, ": ", "world file is not a regular file")
    assert time.monotonic() - start < 5.0


def test_a_world_file_past_the_size_bound_is_refused_unread(tmp_path, monkeypatch):
    monkeypatch.setattr(world_module, "MAX_FILE_BYTES", len(ROOMS) - 1)
    refused_file(load_text(tmp_path, ROOMS), ": ", "%d bytes: a world file may have at most %d"
                 % (len(ROOMS), len(ROOMS) - 1))


NODES = [   # (module, parameters beyond ~world)
    ("rosplan_multirobot.ros.nodes.world_server", {}),
    ("rosplan_multirobot.ros.nodes.nav_multirobot", {}),
    ("rosplan_multirobot.ros.nodes.bullet_sim", {"~robots": "[]"}),
]


@pytest.mark.parametrize("module,params", NODES, ids=[n[0].rsplit(".", 1)[1] for n in NODES])
@pytest.mark.parametrize("name,where", [("not_utf8_world.yaml", ":1:41: not valid UTF-8"),
                                        ("alias_bomb_world.yaml", ":7:8: YAML alias *a refused")])
def test_nodes_given_a_hostile_world_exit_with_a_fatal_naming_file_and_line(monkeypatch, module, params, name, where):
    rospy = pytest.importorskip("rospy")
    try:
        node = importlib.import_module(module)
    except ImportError as e:              # no devel space (generated messages) or no pybullet
        pytest.skip("cannot import %s: %s" % (module, e))
    path = os.path.join(DATA, name)
    values = dict(params, **{"~world": path})
    fatal = []
    monkeypatch.setattr(rospy, "init_node", lambda *a, **k: None)
    monkeypatch.setattr(rospy, "has_param", lambda key: key in values)
    monkeypatch.setattr(rospy, "get_param", lambda key, *default: values[key] if key in values else default[0])
    monkeypatch.setattr(rospy, "logfatal", lambda fmt, *args: fatal.append(fmt % args if args else fmt))
    with pytest.raises(SystemExit) as info:
        node.main()
    assert info.value.code == 1
    assert len(fatal) == 1 and path + where in fatal[0] and len(fatal[0]) < 400, fatal
