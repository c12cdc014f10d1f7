"""The scenario GUI with a user's own files, in headless chromium (as test_gui_browser.py): a
world outside the package opened by path, a scenario whose world is relative to it round-tripped
with every field, broken files that leave the page usable, uploads, the first paint, and a live
run with a door and a replan (a scripted live source)."""
import os
import subprocess
import tempfile
import time
import xml.etree.ElementTree as ET

import matplotlib.image
import numpy as np
import pytest
import yaml
from test_gui_browser import CHROMIUM, IMAGES, FakeLauncher, chromium_page

from rosplan_multirobot.gui.server import GuiServer
from rosplan_multirobot.scenario import load_scenario, scenario_to_dict
from rosplan_multirobot.scenario.progress import (
    ACTION_ENABLED,
    ACTION_FAILED,
    ACTION_SUCCEEDED,
    MissionProgress,
)

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# the README's example of a user's own world (docs/examples/my_mission), copied outside the package
WAREHOUSE = open(os.path.join(ROOT, "docs", "examples", "my_mission", "warehouse.yaml")).read()
MISSION = """\
name: own_mission
world: maps/warehouse.yaml
domain: domains/doors/domain.pddl
robots:
  carrier1: {start: dock1, yaw: north, capabilities: [goto_waypoint]}
  carrier2: {pose: [0.75, 3.75, 1.5708], capabilities: [goto_waypoint]}
  opener: {start: aisle1, type: robot}
waypoints:
  extra1: {cell: [12, 6]}
  extra2: {position: [5.25, 0.75]}
doors: {d1: closed}
goals:
  robots: {carrier1: pack1, carrier2: pack2}
  doors: {d1: closed}
  visit: [extra1]
launch: {dispatch_mode: graph, real_time_factor: 4.0, duration_noise: 0.2, record: true,
         nav_backend: grid, action_timeout_factor: 6.0, path_timeout: 45.0, planner: lpg_first}
vocabulary: {robot_key: v, drive: goto_waypoint}
"""


@pytest.fixture
def own(tmp_path):
    mine = tmp_path / "mine"
    (mine / "maps").mkdir(parents=True)
    (mine / "maps" / "warehouse.yaml").write_text(WAREHOUSE)
    (mine / "mission.yaml").write_text(MISSION)
    (mine / "broken.yaml").write_text("name: x\nrobots: {r1: [unclosed\n")
    (mine / "lost.yaml").write_text(MISSION.replace("maps/warehouse.yaml", "maps/gone.yaml"))
    return mine


@pytest.fixture
def gui(tmp_path, own):
    live, launcher = DoorReplay(), FakeLauncher()
    server = GuiServer("127.0.0.1", 0, str(tmp_path / "out"), live=live, launcher=launcher,
                       allowed_roots=[str(own)])
    server.start_background()
    yield server, launcher, tmp_path / "out"
    server.shutdown()


def status_of(tools):
    return tools.js("[document.getElementById('status').className, "
                    "document.getElementById('status').textContent]")


def test_a_world_outside_the_package_opens_by_path(gui, own):
    server, launcher, out = gui
    with chromium_page(server.url) as tools:
        tools.js("document.getElementById('open-path').value = %r" % str(own / "maps" / "warehouse.yaml"))
        tools.click_element("open")
        tools.wait_for("gui.S.world.name === 'my_warehouse'")
        assert status_of(tools) == ["ok", "opened world %s" % (own / "maps" / "warehouse.yaml")]
        assert tools.js("[document.getElementById('map').width, gui.S.world.width]") == [14 * 45, 14]
        tools.click_cell(1, 1)                 # dock1 -> robot1
        tools.choose("end-robot1", "pack2")
        tools.click_cell(4, 4)                 # aisle1 -> robot2: it can open d1
        tools.js("document.getElementById('name').value = 'mine'")
        tools.click_element("generate")
        tools.wait_for("document.getElementById('status').textContent.startsWith('generated')")
        assert tools.js("window.pageErrors") == []
    world = yaml.safe_load((out / "mine" / "world.yaml").read_text())
    assert world["name"] == "my_warehouse" and world["doors"]["d1"]["cells"] == [[8, 4]]
    assert "(robot_at robot1 pack2)" in (out / "mine" / "problem.pddl").read_text()


def test_a_scenario_with_a_relative_world_round_trips_every_field(gui, own):
    server, launcher, out = gui
    source = str(own / "mission.yaml")
    with chromium_page(server.url) as tools:
        assert source in tools.js("[...document.getElementById('load').options].map(o => o.value)")
        tools.choose("load", source)
        tools.wait_for("gui.S.world.name === 'my_warehouse' && gui.S.robots.length === 3")
        assert tools.js("gui.scenario()") == yaml.safe_load(MISSION)
        assert tools.js("new Set(gui.S.colours).size") >= 24          # the plots' 32 colours
        assert tools.js("document.getElementById('arg-real_time_factor').value") == "4"
        assert tools.js("document.getElementById('arg-record').checked") is True
        tools.choose("arg-nav_backend", "roadmap")            # an edit reaches the file too
        tools.click_element("generate")
        tools.wait_for("document.getElementById('status').textContent.startsWith('generated')")
        tools.screenshot(os.path.join(IMAGES, "gui_own_world.png"))
    original, saved = load_scenario(source), load_scenario(str(out / "own_mission" / "scenario.yaml"))
    want = scenario_to_dict(original)
    want["launch"]["nav_backend"] = "roadmap"
    assert scenario_to_dict(saved) == want
    assert saved.world_path == original.world_path == str(own / "maps" / "warehouse.yaml")
    root = ET.parse(str(out / "own_mission" / "mission.launch")).getroot()
    defaults = {a.get("name"): a.get("default") for a in root.findall("arg")}
    assert (defaults["real_time_factor"], defaults["record"], defaults["dispatch_mode"],
            defaults["nav_backend"], defaults["path_timeout"]) == ("4.0", "true", "graph", "roadmap", "45.0")
    robots = {}
    for inc in root.findall("include"):
        if inc.get("file").endswith("/robot.launch"):
            args = {a.get("name"): a.get("value") for a in inc.findall("arg")}
            robots[args["robot_name"]] = args
    assert robots["carrier1"]["doors"] == "false" and robots["opener"]["doors"] == "true"
    assert robots["carrier1"]["initial_yaw"] == "1.5708" and robots["carrier2"]["initial_waypoint"] == "dock2"


def test_broken_files_show_the_error_and_keep_the_page(gui, own):
    server, launcher, out = gui
    with chromium_page(server.url) as tools:
        tools.click_cell(4, 5)                  # robot1 on wp1 of the default world
        before = tools.js("JSON.stringify(gui.scenario())")
        for path, words in ((own / "broken.yaml", "not valid YAML"),
                            (own / "lost.yaml", "no such world file"),
                            (own / "nothing.yaml", "no such scenario file"),
                            ("/etc/passwd", "outside the GUI's allowed roots"),
                            (own, "is not a regular file")):
            tools.js("document.getElementById('open-path').value = %r" % str(path))
            tools.click_element("open")
            tools.wait_for("document.getElementById('status').className === 'error'")
            kind, text = status_of(tools)
            assert words in text, text
            assert tools.js("JSON.stringify(gui.scenario())") == before
            tools.js("document.getElementById('status').className = 'idle'")
        tools.choose("load", "scenarios/sim2.yaml")             # still usable
        tools.wait_for("gui.S.robots.length === 8")
        tools.click_cell(5, 5)
        assert tools.js("gui.S.robots.length") in (8, 9)
        assert tools.js("window.pageErrors") == []


def test_uploaded_world_and_scenario_open(gui, own, tmp_path):
    server, launcher, out = gui
    up = tmp_path / "to_upload"
    up.mkdir()
    (up / "warehouse.yaml").write_text(WAREHOUSE)
    (up / "upmission.yaml").write_text(MISSION.replace("maps/warehouse.yaml", "warehouse.yaml")
                                       .replace("own_mission", "uploaded"))
    with chromium_page(server.url) as tools:
        node = tools.call("Runtime.evaluate", expression="document.getElementById('upload')")
        tools.call("DOM.setFileInputFiles", objectId=node["result"]["objectId"],
                   files=[str(up / "upmission.yaml"), str(up / "warehouse.yaml")])
        tools.wait_for("gui.S.world && gui.S.world.name === 'my_warehouse' && gui.S.robots.length === 3")
        assert tools.js("document.getElementById('name').value") == "uploaded"
        assert tools.js("gui.S.base") == str(out / "uploads" / "upmission.yaml")
    assert (out / "uploads" / "warehouse.yaml").read_text() == WAREHOUSE


def test_the_first_paint_already_shows_the_map(gui, own, tmp_path):
    server, launcher, out = gui
    shot = tmp_path / "first.png"
    profile = tempfile.mkdtemp(prefix="gui-first-paint-")
    url = "%s?scenario=%s" % (server.url, own / "mission.yaml")
    subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                    "--user-data-dir=" + profile, "--window-size=1300,1000",
                    "--screenshot=%s" % shot, url], timeout=60, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    pixels = (matplotlib.image.imread(str(shot))[:, :, :3] * 255).round().astype(int)
    wall = np.all(np.abs(pixels - [0x38, 0x42, 0x4c]) <= 2, axis=2)
    closed_door = np.all(np.abs(pixels - [0xc0, 0x39, 0x2b]) <= 2, axis=2)
    # the warehouse's 60 wall cells of 45 x 45 px, and its closed door, are on the first screenshot
    assert wall.sum() > 40 * 40 * 40 and closed_door.sum() > 30 * 30


# ---- a live run with a door and a replan ------------------------------------------------------
PLAN1 = [  # start, action, params, duration
    (0.0, "goto_waypoint", {"v": "opener", "from": "aisle1", "to": "switch"}, 6),
    (0.0, "goto_waypoint", {"v": "carrier1", "from": "dock1", "to": "gate_w"}, 10),
    (6.0, "open_door", {"v": "opener", "d": "d1", "w": "switch", "from": "gate_w", "to": "gate_e"}, 5),
]
PLAN2 = [
    (0.0, "open_door", {"v": "opener", "d": "d1", "w": "switch", "from": "gate_w", "to": "gate_e"}, 5),
    (5.0, "goto_waypoint", {"v": "carrier1", "from": "gate_w", "to": "pack1"}, 12),
    (17.0, "close_door", {"v": "opener", "d": "d1", "w": "switch", "from": "gate_w", "to": "gate_e"}, 5),
]


class DoorReplay:
    """Plan 1's open_door fails (the opener's drive is cancelled with it), plan 2 opens d1, the
    carrier drives through, d1 is closed again: replayed at 10x through MissionProgress, with
    the simulator's door states."""
    SPEED = 10.0

    def __init__(self):
        self.t0 = None

    def start(self, scenario):
        self.t0 = time.monotonic()
        self.goal_ends = dict(scenario.goals.robots)

    def snapshot(self):
        if self.t0 is None:
            return None
        now = min(40.0, (time.monotonic() - self.t0) * self.SPEED)
        p = MissionProgress(self.goal_ends)
        p.on_doors("d1=closed")
        p.on_plan(0, [{"action_id": i, "name": n, "params": a, "dispatch_time": s, "duration": d}
                      for i, (s, n, a, d) in enumerate(PLAN1)])
        for i, (s, n, a, _d) in enumerate(PLAN1):
            if s <= now:
                p.on_dispatch(0, i, n, a, s)
                p.on_feedback(0, i, ACTION_ENABLED, s)
        if now >= 6.0:
            p.on_feedback(0, 0, ACTION_SUCCEEDED, 6.0)
        if now >= 8.0:                                  # open_door fails, the drive is cancelled
            p.on_feedback(0, 2, ACTION_FAILED, 8.0)
            p.on_dispatch(0, 1, "cancel_action", PLAN1[1][2], 8.0)
            p.on_feedback(0, 1, ACTION_FAILED, 8.2)
        if now >= 10.0:
            base = 10.0
            p.on_plan(1, [{"action_id": i, "name": n, "params": a, "dispatch_time": s, "duration": d}
                          for i, (s, n, a, d) in enumerate(PLAN2)])
            for i, (s, n, a, d) in enumerate(PLAN2):
                if base + s <= now:
                    p.on_dispatch(1, i, n, a, base + s)
                    p.on_feedback(1, i, ACTION_ENABLED, base + s)
                if base + s + d <= now:
                    p.on_feedback(1, i, ACTION_SUCCEEDED, base + s + d)
                    if n == "open_door":
                        p.on_doors("d1=open")
                    if n == "close_door":
                        p.on_doors("d1=closed")
        if now >= 32.0:
            p.on_status("dispatch", True, True, True, "plan executed")
        snap = p.snapshot()
        snap.update(time=now, poses={}, paths={})
        return snap


def door_pixel(tools):
    """RGB of the canvas at door d1's cell centre."""
    return tools.js("(() => { const c = gui.cellCentre(8, 4); return Array.from("
                    "document.getElementById('map').getContext('2d').getImageData(c[0] + 6, c[1] + 6, 1, 1).data"
                    ".slice(0, 3)); })()")


def test_a_live_run_shows_door_states_and_every_plan(gui, own):
    server, launcher, out = gui
    with chromium_page("%s?scenario=%s" % (server.url, own / "mission.yaml")) as tools:
        assert door_pixel(tools) == [0xc0, 0x39, 0x2b]            # closed, as the scenario says
        tools.click_element("launch")
        tools.wait_for("document.getElementById('live-door-d1').textContent === 'open'", 10)
        assert door_pixel(tools) == [0xb8, 0xe0, 0xb8]            # drawn open while it is open
        assert "plan 2" in tools.js("document.getElementById('progress').textContent")
        tools.wait_for("document.getElementById('progress').textContent.includes('GOAL ACHIEVED')", 10)
        assert tools.js("document.getElementById('live-door-d1').textContent") == "closed"
        assert door_pixel(tools) == [0xc0, 0x39, 0x2b]
        snap = tools.js("gui.S.live.live")
        assert [(a["plan"], a["name"], a["state"]) for a in snap["actions"]] == [
            (1, "goto_waypoint", "done"), (1, "goto_waypoint", "cancelled"), (1, "open_door", "failed"),
            (2, "open_door", "done"), (2, "goto_waypoint", "done"), (2, "close_door", "done")]
        note = tools.js("document.getElementById('timeline-note').textContent")
        assert note.startswith("(2 plans, 3")               # the axis spans both plans: ~32 s
        height = tools.js("document.getElementById('timeline').height")
        assert height >= 18 + 3 * 24 + 22                    # a row per robot, none squeezed
        tools.screenshot(os.path.join(IMAGES, "gui_live_doors.png"))
        assert tools.js("window.pageErrors") == []
