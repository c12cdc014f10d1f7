"""The scenario GUI's server (no browser): what its catalog lists under the allowed roots (worlds,
scenarios and domains, with their real paths), a domain's default capabilities per robot type,
relative paths read from the scenario file's folder, and the launched scenario that a page
opened during the run follows (issue 27 item 6)."""
import json
import os
import shutil

import pytest
from test_gui_security import RecordingLauncher, request

from rosplan_multirobot.gui.server import GuiServer

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLINIC = os.path.join(ROOT, "docs", "examples", "clinic")


class FixedLive:
    """A live source whose snapshot the test sets."""

    def __init__(self):
        self.started, self.snap = [], None

    def start(self, scenario):
        self.started.append(scenario.name)

    def snapshot(self):
        return self.snap


@pytest.fixture
def gui(tmp_path):
    mine = tmp_path / "mine"
    shutil.copytree(CLINIC, str(mine / "deep" / "clinic"))      # two folders down
    (mine / "notes.pddl").write_text("(define (problem p) (:domain d))\n")   # a problem, not a domain
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.pddl").write_text("(define (domain secret))\n")
    os.symlink(str(outside), str(mine / "link_out"))            # leaves the roots: never listed
    live = FixedLive()
    server = GuiServer("127.0.0.1", 0, str(tmp_path / "out"), live=live,
                       launcher=RecordingLauncher(), allowed_roots=[str(mine)])
    server.start_background()
    yield server, mine, live
    server.shutdown()


def test_the_catalog_lists_worlds_scenarios_and_domains_under_every_allowed_root(gui):
    server, mine, live = gui
    status, cat = request(server, "GET", "/api/catalog")
    assert status == 200
    clinic = mine / "deep" / "clinic"
    assert str(clinic / "world.yaml") in cat["worlds"]
    assert str(clinic / "scenario.yaml") in cat["scenarios"]
    assert str(clinic / "domain.pddl") in cat["domains"]
    assert str(mine / "notes.pddl") not in cat["domains"]
    assert not any("secret" in d for d in cat["domains"])
    # the package's own and its shipped examples, by package-relative path
    assert {"domains/doors/domain.pddl", "docs/examples/clinic/domain.pddl",
            "docs/examples/depot/domain.pddl"} <= set(cat["domains"])
    assert "docs/examples/clinic/world.yaml" in cat["worlds"]
    assert cat["default_domain"] == "domains/doors/domain.pddl"
    # every entry's real path, by which the page matches a scenario's relative world: to it
    assert cat["real"]["docs/examples/clinic/world.yaml"] == os.path.realpath(
        os.path.join(CLINIC, "world.yaml"))
    assert cat["real"][str(clinic / "domain.pddl")] == os.path.realpath(str(clinic / "domain.pddl"))


def test_a_domain_relative_to_the_scenario_names_its_operators_and_default_capabilities(gui):
    server, mine, live = gui
    base = str(mine / "deep" / "clinic" / "scenario.yaml")
    status, info = request(server, "GET", "/api/domain?path=domain.pddl&types=bot&base=" + base)
    assert status == 200, info
    assert info["real_path"] == os.path.realpath(str(mine / "deep" / "clinic" / "domain.pddl"))
    assert (info["name"], info["robot_key"], info["robot_type"]) == ("clinic", "r", "bot")
    assert info["operators"] == ["move", "push_open", "pull_shut"]
    assert info["by_type"]["bot"] == ["move", "push_open", "pull_shut"]
    assert info["by_type"]["place"] == []
    # the package's default domain: a robot runs the drive and both door operators
    status, doors = request(server, "GET", "/api/domain?path=domains/doors/domain.pddl")
    assert (status, doors["robot_key"], doors["by_type"]["robot"]) == (
        200, "v", ["goto_waypoint", "open_door", "close_door"])


@pytest.mark.parametrize("path, code, kind", [
    ("/etc/hostname", 403, "outside_allowed_roots"),
    ("link_out/secret.pddl", 403, "outside_allowed_roots"),
    ("gone.pddl", 404, "file_not_found"),
    ("notes.pddl", 422, "invalid_domain"),
])
def test_a_domain_outside_the_roots_missing_or_broken_is_refused(gui, path, code, kind):
    server, mine, live = gui
    base = str(mine / "x.yaml")
    status, answer = request(server, "GET", "/api/domain?path=%s&base=%s" % (path, base))
    assert (status, answer["kind"]) == (code, kind), answer


def test_a_launched_scenario_is_in_the_live_answer_and_the_page_of_a_run(gui):
    server, mine, live = gui
    base = str(mine / "deep" / "clinic" / "scenario.yaml")
    _, sc = request(server, "GET", "/api/scenario?path=" + base)
    status, answer = request(server, "GET", "/api/live")
    assert (status, answer["launched"]) == (200, None)
    status, started = request(server, "POST", "/api/launch", {"scenario": sc["scenario"], "base": base})
    assert status == 200 and live.started == ["clinic"]
    live.snap = {"finished": False, "counts": {"done": 1, "total": 4}}
    _, answer = request(server, "GET", "/api/live")
    assert answer["launched"]["scenario"] == sc["scenario"]
    assert answer["launched"]["base"] == base and answer["launched"]["dir"] == started["dir"]
    # the page served during the run carries the run: its scenario, its world (read relative
    # to the scenario's folder) and the live answer
    status, html = request(server, "GET", "/")
    text = html.decode()
    start = text.index('<script id="initial" type="application/json">') + len(
        '<script id="initial" type="application/json">')
    initial = json.loads(text[start:text.index("</script>", start)])
    assert initial["running_scenario"]["scenario"]["name"] == "clinic"
    assert initial["world"]["name"] == "clinic"
    assert initial["world"]["real_path"] == os.path.realpath(str(mine / "deep" / "clinic" / "world.yaml"))
    assert initial["live"]["live"]["counts"] == {"done": 1, "total": 4}
    # stopped: a new page no longer follows it
    request(server, "POST", "/api/stop", {})
    _, html = request(server, "GET", "/")
    assert '"running_scenario"' not in html.decode()
