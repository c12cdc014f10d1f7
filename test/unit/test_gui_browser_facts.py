"""The scenario GUI keeps and edits a scenario's objects, initial facts and goal facts (issue 27
item 2), in headless chromium (as test_gui_browser.py): docs/examples/depot opened from a folder of
the user's, its objects/init/goals.facts shown as text, saved unchanged, and an edited goal fact
reaching the generated problem; a malformed objects line is refused on the page."""
import os
import shutil

import pytest
import yaml
from test_gui_browser import CHROMIUM, FakeLauncher, chromium_page

from rosplan_multirobot.gui.server import GuiServer

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEPOT = os.path.join(ROOT, "docs", "examples", "depot")


@pytest.fixture
def gui(tmp_path):
    mine = tmp_path / "depot"
    shutil.copytree(DEPOT, str(mine))
    server = GuiServer("127.0.0.1", 0, str(tmp_path / "out"), launcher=FakeLauncher(),
                       allowed_roots=[str(mine)])
    server.start_background()
    yield server, mine, tmp_path / "out"
    server.shutdown()


def edit(tools, element_id, text):
    """Type text into a box as a user would: its value, then the change event leaving it fires."""
    tools.js("(() => { const e = document.getElementById(%r); e.value = %r;"
             " e.dispatchEvent(new Event('change')); })()" % (element_id, text))


def test_objects_init_and_goal_facts_round_trip_and_edit(gui):
    server, mine, out = gui
    source = str(mine / "scenario.yaml")
    with chromium_page(server.url) as tools:
        tools.choose("load", source)
        tools.wait_for("gui.S.world.name === 'depot' && gui.S.robots.length === 2")
        assert tools.js("gui.scenario()") == yaml.safe_load(open(source))
        assert tools.js("document.getElementById('objects-text').value") == "crate1 crate2 - crate"
        assert tools.js("document.getElementById('init-text').value").split("\n")[0] == "(crate_on crate1 bay_a)"
        assert tools.js("document.getElementById('goal-facts-text').value") == \
            "(crate_on crate1 pack)\n(crate_on crate2 dock)"
        edit(tools, "goal-facts-text", "(crate_on crate1 aisle)\n\n(crate_on crate2 dock)\n")
        tools.click_element("generate")
        tools.wait_for("document.getElementById('status').textContent.startsWith('generated')")
        assert tools.js("window.pageErrors") == []
        edit(tools, "objects-text", "crate1 crate2")
        assert tools.js("document.getElementById('status').textContent") == \
            'objects line 1: expected "name name - type", got "crate1 crate2"'
        assert tools.js("gui.S.objects") == {"crate": ["crate1", "crate2"]}   # kept as it was
    saved = yaml.safe_load((out / "depot" / "scenario.yaml").read_text())
    assert saved["objects"] == {"crate": ["crate1", "crate2"]}
    assert saved["init"] == yaml.safe_load(open(source))["init"]
    assert saved["goals"] == {"facts": ["(crate_on crate1 aisle)", "(crate_on crate2 dock)"]}
    assert "(:goal (and (crate_on crate1 aisle) (crate_on crate2 dock)))" in \
        (out / "depot" / "problem.pddl").read_text()
