"""The scenario GUI in a real browser: headless Debian chromium, driven over the Chrome DevTools
protocol (a minimal websocket client below, no extra packages). The test builds simulation 1 by
clicking the map, picks the goals from the lists, presses Generate and checks the files on disk,
then presses Launch and watches the live view replay the seed plan (a scripted live source: the
full ROS stack is exercised by the rostests, not here). Screenshots go to docs/images/gui_*.png.
"""
import base64
import contextlib
import json
import os
import shutil
import socket
import struct
import subprocess
import tempfile
import time
import urllib.request
import xml.etree.ElementTree as ET

import pytest

from rosplan_multirobot.gui.server import GuiServer
from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.scenario.progress import ACTION_ENABLED, ACTION_SUCCEEDED, MissionProgress

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# screenshots go to build/ so a test run leaves the tree clean; RMR_UPDATE_SCREENSHOTS=1 refreshes
# the README's copies in docs/images
IMAGES = os.path.join(ROOT, "docs", "images") if os.environ.get("RMR_UPDATE_SCREENSHOTS") \
    else os.path.join(ROOT, "build", "screenshots")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="Debian's chromium is not installed (apt-get install chromium; it "
                             "belongs in tools/apt-packages.txt so this test runs in CI)")


# ---- a minimal websocket client (RFC 6455, client side) -------------------------------------
class WebSocket:
    def __init__(self, url):
        assert url.startswith("ws://")
        hostport, _, path = url[5:].partition("/")
        host, _, port = hostport.partition(":")
        self.sock = socket.create_connection((host, int(port)), timeout=30)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(("GET /%s HTTP/1.1\r\nHost: %s\r\nUpgrade: websocket\r\n"
                           "Connection: Upgrade\r\nSec-WebSocket-Key: %s\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n" % (path, hostport, key)).encode())
        response = b""
        while b"\r\n\r\n" not in response:
            response += self.sock.recv(4096)
        head, _, self.buffer = response.partition(b"\r\n\r\n")
        assert b" 101 " in head.split(b"\r\n")[0], head

    def _read(self, n):
        while len(self.buffer) < n:
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("websocket closed")
            self.buffer += chunk
        data, self.buffer = self.buffer[:n], self.buffer[n:]
        return data

    def send(self, text):
        payload = text.encode()
        n = len(payload)
        header = bytes([0x81])
        if n < 126:
            header += bytes([0x80 | n])
        elif n < 1 << 16:
            header += bytes([0x80 | 126]) + struct.pack("!H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack("!Q", n)
        mask = os.urandom(4)
        self.sock.sendall(header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def recv(self):
        message = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack("!H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack("!Q", self._read(8))[0]
            message += self._read(n)
            if b0 & 0x80:
                return message.decode()


class DevTools:
    def __init__(self, ws_url):
        self.ws = WebSocket(ws_url)
        self.next_id = 0

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError("%s: %s" % (method, reply["error"]))
                return reply["result"]

    def js(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError("page error: %s" % result["exceptionDetails"])
        return result["result"].get("value")

    def wait_for(self, expression, timeout=20.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.js(expression)
            if value:
                return value
            time.sleep(0.1)
        raise AssertionError("timed out waiting for %s" % expression)

    def click(self, x, y):
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left", clickCount=1)

    def click_element(self, element_id):
        # scrolled into view first: a click outside the viewport hits nothing
        rect = self.js("(() => { const e = document.getElementById('%s'); e.scrollIntoView({block: 'center'});"
                       " const r = e.getBoundingClientRect();"
                       " return [r.left + r.width / 2, r.top + r.height / 2]; })()" % element_id)
        self.click(*rect)

    def click_cell(self, x, y):
        px, py = self.js("(() => { const r = document.getElementById('map').getBoundingClientRect();"
                         " const c = gui.cellCentre(%d, %d); return [r.left + c[0], r.top + c[1]]; })()"
                         % (x, y))
        self.click(px, py)

    def choose(self, select_id, value):
        """Pick an option of a <select> as a user would (headless chromium draws no popup)."""
        self.js("(() => { const s = document.getElementById('%s'); s.value = '%s';"
                " s.dispatchEvent(new Event('change')); })()" % (select_id, value))

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", format="png")["data"]
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))


# ---- scripted stand-ins for roslaunch and the ROS monitor ------------------------------------
SEED_PLAN = [  # the POPF plan of simulation 1 (seed-scenarios.md): start, action, duration
    (0.000, "goto_waypoint", {"v": "robot1", "from": "wp1", "to": "wp3"}, 10),
    (0.000, "goto_waypoint", {"v": "robot2", "from": "wp0", "to": "wp5"}, 10),
    (10.001, "open_door", {"v": "robot1", "d": "b", "w": "wp3", "from": "wp5", "to": "wp8"}, 5),
    (10.002, "goto_waypoint", {"v": "robot1", "from": "wp3", "to": "wp6"}, 10),
    (15.002, "goto_waypoint", {"v": "robot2", "from": "wp5", "to": "wp8"}, 10),
    (25.002, "close_door", {"v": "robot1", "d": "b", "w": "wp6", "from": "wp5", "to": "wp8"}, 5),
    (25.003, "goto_waypoint", {"v": "robot2", "from": "wp8", "to": "wp10"}, 10),
]
WAYPOINT_XY = {"wp0": (0.75, 1.25), "wp1": (2.25, 2.75), "wp3": (2.25, 0.75), "wp5": (4.25, 1.25),
               "wp6": (3.75, 2.25), "wp8": (5.25, 1.25), "wp10": (6.75, 1.75)}


class FakeLauncher:
    def __init__(self):
        self.started = []

    def start(self, launch_path, args, log_path):
        self.started.append(launch_path)
        return {"ok": True, "command": "roslaunch " + launch_path, "pid": 0, "log": log_path}

    def stop(self):
        pass

    def running(self):
        return False


class ReplayLive:
    """Replays the seed plan at 20x speed through the real MissionProgress."""

    def __init__(self):
        self.t0 = None

    def start(self, scenario):
        self.t0 = time.monotonic()
        self.goal_ends = dict(scenario.goals.robots)

    def snapshot(self):
        if self.t0 is None:
            return None
        now = min(36.0, (time.monotonic() - self.t0) * 20)
        progress = MissionProgress(self.goal_ends)
        progress.on_plan(0, [{"action_id": i, "name": n, "params": p, "dispatch_time": s,
                              "duration": d} for i, (s, n, p, d) in enumerate(SEED_PLAN)])
        poses = {"robot1": WAYPOINT_XY["wp1"], "robot2": WAYPOINT_XY["wp0"]}
        for i, (start, name, params, duration) in enumerate(SEED_PLAN):
            if start <= now:
                progress.on_dispatch(0, i, name, params, start)
                progress.on_feedback(0, i, ACTION_ENABLED, start)
            if start + duration <= now:
                progress.on_feedback(0, i, ACTION_SUCCEEDED, start + duration)
                if name == "goto_waypoint":
                    poses[params["v"]] = WAYPOINT_XY[params["to"]]
        if now >= 35.003:
            progress.on_status("dispatch", True, True, True, "plan executed")
        snap = progress.snapshot()
        snap.update(time=now, poses={r: list(p) for r, p in poses.items()},
                    paths={"robot2": [[1, 2], [2, 2], [3, 2], [4, 2], [5, 2], [6, 2], [7, 2], [8, 2]],
                           "robot1": [[4, 5], [4, 4], [4, 3], [4, 2], [4, 1]]})
        return snap


@contextlib.contextmanager
def chromium_page(url):
    """Headless chromium on url, driven over DevTools; yields DevTools once the page is ready."""
    profile = tempfile.mkdtemp(prefix="gui-test-chromium-")
    proc = subprocess.Popen(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--user-data-dir=" + profile, "--remote-debugging-port=0", "--remote-allow-origins=*",
         "--window-size=1300,1000", url],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        port_file = os.path.join(profile, "DevToolsActivePort")
        deadline = time.monotonic() + 30
        while not (os.path.exists(port_file) and open(port_file).read().strip()):
            assert time.monotonic() < deadline, "chromium did not open its DevTools port"
            time.sleep(0.1)
        port = int(open(port_file).read().split()[0])
        deadline = time.monotonic() + 30
        while True:
            pages = json.load(urllib.request.urlopen("http://127.0.0.1:%d/json/list" % port))
            pages = [p for p in pages if p.get("type") == "page"]
            if pages:
                break
            assert time.monotonic() < deadline, "chromium opened no page"
            time.sleep(0.1)
        tools = DevTools(pages[0]["webSocketDebuggerUrl"])
        tools.call("Emulation.setDeviceMetricsOverride", width=1300, height=1000,
                   deviceScaleFactor=1, mobile=False)
        tools.wait_for("document.body && document.body.dataset.ready === '1'")
        # page errors (thrown or unhandled in a promise) are collected for the tests to check
        tools.js("window.pageErrors = []; window.addEventListener('error', (e) => "
                 "pageErrors.push(String(e.message))); window.addEventListener("
                 "'unhandledrejection', (e) => pageErrors.push(String(e.reason)))")
        yield tools
    finally:
        proc.kill()
        proc.wait()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture
def browser(tmp_path):
    live, launcher = ReplayLive(), FakeLauncher()
    server = GuiServer("127.0.0.1", 0, str(tmp_path / "out"), live=live, launcher=launcher)
    server.start_background()
    try:
        with chromium_page(server.url) as tools:
            yield tools, server, launcher, tmp_path / "out"
    finally:
        server.shutdown()


def test_sim1_built_by_clicks_generates_the_seed_files_and_shows_the_live_view(browser):
    tools, server, launcher, out = browser
    assert tools.js("document.getElementById('world').value") == "worlds/doors.yaml"
    tools.click_cell(0, 0)                      # a wall: refused, nothing placed
    assert "cell 0,0 is a wall" in tools.js("document.getElementById('status').textContent")
    tools.click_cell(4, 5)                      # wp1 -> robot1
    tools.click_cell(1, 2)                      # wp0 -> robot2
    tools.click_cell(1, 2)                      # again: one robot per cell
    assert "robot1 already starts here" not in tools.js("document.getElementById('status').textContent")
    assert "robot2 already starts here" in tools.js("document.getElementById('status').textContent")
    assert tools.js("JSON.stringify(gui.scenario().robots)") == json.dumps(
        {"robot1": {"start": "wp1"}, "robot2": {"start": "wp0"}}, separators=(",", ":"))
    tools.choose("end-robot2", "wp10")
    tools.choose("goal-b", "closed")
    tools.click_element("generate")
    tools.wait_for("document.getElementById('status').textContent.startsWith('generated')")
    tools.screenshot(os.path.join(IMAGES, "gui_editor.png"))

    domain = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))
    mine = load_problem(str(out / "sim1" / "problem.pddl"), domain)
    seed = load_problem(os.path.join(ROOT, "domains", "doors", "sim1.pddl"), domain)
    assert mine.objects == seed.objects
    assert mine.init == seed.init
    assert sorted(g.to_pddl() for g in mine.goal.parts) == ["(close b)", "(robot_at robot2 wp10)"]
    robot_includes = [inc for inc in ET.parse(str(out / "sim1" / "mission.launch")).getroot().findall("include")
                      if inc.get("file").endswith("/robot.launch")]   # robot.launch opens <group ns>
    assert [{a.get("name"): a.get("value") for a in inc.findall("arg")}["robot_name"]
            for inc in robot_includes] == ["robot1", "robot2"]
    assert "problem.pddl" in tools.js("document.getElementById('file').textContent") or \
        "(define (problem sim1)" in tools.js("document.getElementById('file').textContent")

    tools.click_element("launch")
    tools.wait_for("document.getElementById('progress').textContent.includes('GOAL ACHIEVED')")
    assert launcher.started == [str(out / "sim1" / "mission.launch")]
    assert tools.js("document.getElementById('progress').textContent").startswith(
        "actions 7/7 done, 0 running, 0 failed | robots arrived 1/1")
    tools.screenshot(os.path.join(IMAGES, "gui_live.png"))


def test_invalid_scenario_shows_the_servers_message(browser):
    tools, server, launcher, out = browser
    tools.click_cell(4, 5)
    tools.click_element("validate")             # no goals yet
    tools.wait_for("document.getElementById('status').className === 'error'")
    assert "goals: empty" in tools.js("document.getElementById('status').textContent")
    tools.click_element("mode-waypoint")
    tools.click_cell(3, 3)
    assert tools.js("JSON.stringify(gui.scenario().waypoints)") == '{"wp11":{"cell":[3,3]}}'
    tools.click_element("visit-wp11")
    tools.click_element("generate")
    tools.wait_for("document.getElementById('status').textContent.startsWith('generated')")
    problem = (out / "sim1" / "problem.pddl").read_text()
    assert "(visited wp11)" in problem and "(connected wp11 wp1)" in problem
