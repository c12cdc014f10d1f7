"""The scenario GUI with a user's own domain and a run in progress, in headless chromium (as
test_gui_browser.py; issue 27 item 6): a scenario whose world and domain are relative to its file
shows them selected in the lists, the capabilities field names the domain's default operators,
and a page opened or reloaded during a run loads the launched scenario and shows its live state
(a scripted live source)."""
import os
import shutil

import pytest
from test_gui_browser import CHROMIUM, FakeLauncher, chromium_page
from test_gui_security import request

from rosplan_multirobot.gui.server import GuiServer
from rosplan_multirobot.scenario.progress import ACTION_ENABLED, ACTION_SUCCEEDED, MissionProgress

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLINIC = os.path.join(ROOT, "docs", "examples", "clinic")
# the clinic example with a third bot that lists no capabilities (it gets all its type runs)
SCENARIO = """\
name: ward_round
world: world.yaml
domain: domain.pddl
robots:
  porter: {start: desk, type: bot, capabilities: [move, push_open, pull_shut]}
  bot2: {start: entrance, type: bot, capabilities: [move]}
  bot3: {start: lift, type: bot}
goals:
  robots: {bot2: bed1, bot3: desk}
"""
PLAN = [(0.0, "move", {"r": "bot2", "a": "entrance", "b": "bed1"}, 8),
        (0.0, "move", {"r": "bot3", "a": "lift", "b": "desk"}, 6)]


class StepLive:
    """The run as far as the test has let it go: `now` seconds into PLAN."""

    def __init__(self):
        self.now, self.goal_ends = None, {}

    def start(self, scenario):
        self.now, self.goal_ends = 0.0, dict(scenario.goals.robots)

    def snapshot(self):
        if self.now is None:
            return None
        p = MissionProgress(self.goal_ends, robot_key="r", drive="move", to_key="b")
        p.on_plan(0, [{"action_id": i, "name": n, "params": a, "dispatch_time": s, "duration": d}
                      for i, (s, n, a, d) in enumerate(PLAN)])
        for i, (s, n, a, d) in enumerate(PLAN):
            p.on_dispatch(0, i, n, a, s)
            p.on_feedback(0, i, ACTION_ENABLED, s)
            if s + d <= self.now:
                p.on_feedback(0, i, ACTION_SUCCEEDED, s + d)
        if self.now >= 8.0:
            p.on_status("dispatch", True, True, True, "plan executed")
        p.on_goals([{"id": 1, "goals": ["(at_bot bot3 desk)"], "state": "achieved", "reason": ""},
                    {"id": 2, "goals": ["(at_bot bot2 bed1)"], "state": "running" if self.now < 8.0 else "achieved",
                     "reason": "<b>not markup</b>"}])
        snap = p.snapshot()
        snap.update(time=self.now, poses={"bot3": [1.25, 3.75]}, paths={})
        return snap


@pytest.fixture
def gui(tmp_path):
    mine = tmp_path / "mine" / "ward"
    shutil.copytree(CLINIC, str(mine))
    (mine / "scenario.yaml").write_text(SCENARIO)
    live = StepLive()
    server = GuiServer("127.0.0.1", 0, str(tmp_path / "out"), live=live, launcher=FakeLauncher(),
                       allowed_roots=[str(tmp_path / "mine")])
    server.start_background()
    yield server, mine, live
    server.shutdown()


def select_value(tools, select_id):
    return tools.js("document.getElementById(%r).value" % select_id)


def test_relative_world_and_domain_are_selected_and_capabilities_name_the_default(gui):
    server, mine, live = gui
    with chromium_page(server.url) as tools:
        # the default world and domain: a robot of the doors domain runs its three operators
        tools.wait_for("gui.S.domainInfo !== null")
        assert select_value(tools, "domain") == "domains/doors/domain.pddl"
        tools.click_cell(4, 5)
        assert tools.js("document.getElementById('caps-robot1').placeholder") == \
            "default: goto_waypoint open_door close_door (turtlebot_doors)"
        tools.choose("load", str(mine / "scenario.yaml"))
        tools.wait_for("gui.S.world.name === 'clinic' && gui.S.domainInfo && gui.S.domainInfo.name === 'clinic'")
        # world: world.yaml and domain: domain.pddl, read next to the scenario, are the entries
        # the lists hold for those files
        assert select_value(tools, "world") == str(mine / "world.yaml")
        assert select_value(tools, "domain") == str(mine / "domain.pddl")
        assert tools.js("document.getElementById('caps-bot3').placeholder") == \
            "default: move push_open pull_shut (clinic)"
        assert tools.js("document.getElementById('caps-bot2').value") == "move"
        assert tools.js("gui.scenario().world") == "world.yaml"     # saved as the file had it
        # another domain from the list: the scenario names it, the field follows it
        tools.choose("domain", "docs/examples/depot/domain.pddl")
        tools.wait_for("gui.S.domainInfo && gui.S.domainInfo.name !== 'clinic'")
        assert tools.js("gui.scenario().domain") == "docs/examples/depot/domain.pddl"
        assert tools.js("window.pageErrors") == []


def test_a_page_opened_or_reloaded_during_a_run_shows_its_live_state(gui):
    server, mine, live = gui
    base = str(mine / "scenario.yaml")
    _, sc = request(server, "GET", "/api/scenario?path=" + base)
    status, _ = request(server, "POST", "/api/launch", {"scenario": sc["scenario"], "base": base})
    assert status == 200
    live.now = 7.0                                   # bot3 has arrived, bot2 still drives
    progress = "document.getElementById('progress').textContent"
    with chromium_page(server.url) as tools:         # opened at the default URL during the run
        assert tools.js(progress).startswith(
            "actions 1/2 done, 1 running, 0 failed | robots arrived 1/2")
        assert tools.js("gui.S.world.name") == "clinic"
        assert tools.js("gui.S.robots.map((r) => r.name)") == ["porter", "bot2", "bot3"]
        assert tools.js("gui.S.live.live.poses.bot3") == [1.25, 3.75]
        assert [(a["robot"], a["state"]) for a in tools.js("gui.S.live.live.actions")] == [
            ("bot2", "running"), ("bot3", "done")]
        assert tools.js("document.getElementById('status').textContent").startswith(
            "following the run of ward_round")
        # the goal orders' queue, live, as text
        assert tools.js("document.getElementById('orders-note').textContent") == "(1 achieved, 1 running)"
        rows = tools.js("[...document.querySelectorAll('#orders tbody tr')].map((r) => "
                        "[...r.cells].map((c) => c.textContent))")
        assert rows == [["1", "(at_bot bot3 desk)", "achieved", ""],
                        ["2", "(at_bot bot2 bed1)", "running", "<b>not markup</b>"]]
        assert tools.js("document.querySelectorAll('#orders b').length") == 0
        tools.js("window.beforeReload = true")
        tools.call("Page.reload")
        tools.wait_for("!window.beforeReload && document.body && document.body.dataset.ready === '1'")
        tools.js("window.pageErrors = []; window.addEventListener('error', (e) => "
                 "pageErrors.push(String(e.message)))")
        assert tools.js(progress).startswith("actions 1/2 done, 1 running")
        live.now = 9.0                                # the page keeps polling: the end shows
        tools.wait_for(progress + ".includes('GOAL ACHIEVED')", 10)
        assert tools.js(progress).startswith("actions 2/2 done, 0 running, 0 failed | robots arrived 2/2")
        assert tools.js("window.pageErrors") == []
