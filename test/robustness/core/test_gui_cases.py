"""The scenario GUI findings replayed: each request gets an HTTP status and error kind, nothing is
launched or written, and the server still validates a good scenario afterwards."""
import http.client
import json
import os
import socket
import threading
import time

import pytest

from rosplan_multirobot.gui.server import UPLOAD_QUOTA_BYTES, UPLOAD_QUOTA_FILES, GuiServer

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
DATA = os.path.join(ROOT, "test", "robustness", "data")
with open(os.path.join(DATA, "alias_bomb_world.yaml")) as _f:
    BOMB = _f.read()          # ~500 bytes; read back before issue 31 it was a 597 MB answer
SIM1 = {"name": "sim1", "world": "worlds/doors.yaml",
        "robots": {"robot1": {"start": "wp1"}, "robot2": {"start": "wp0"}},
        "goals": {"robots": {"robot2": "wp10"}}}


class NoLaunch:
    def __init__(self):
        self.calls = []

    def start(self, launch_path, args, log_path):
        self.calls.append(list(args))
        return {"ok": True, "command": "roslaunch", "pid": 0, "log": log_path}

    def stop(self):
        pass

    def running(self):
        return False


@pytest.fixture(scope="module")
def gui(tmp_path_factory):
    out = tmp_path_factory.mktemp("gui_out")
    launcher = NoLaunch()
    server = GuiServer("127.0.0.1", 0, str(out), launcher=launcher, read_timeout=1.0, max_body=256 * 1024)
    server.start_background()
    yield server, launcher, str(out)
    server.shutdown()


def send(server, method, path, body=None, headers=None, token=True, raw=None):
    port = server.httpd.server_address[1]
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    h = {"Host": "127.0.0.1:%d" % port}
    if method == "POST":
        h["Content-Type"] = "application/json"
        if token:
            h["X-GUI-Token"] = server.token
    h.update(headers or {})
    conn.request(method, path, body=raw if raw is not None else (None if body is None else json.dumps(body).encode()),
                 headers=h)
    r = conn.getresponse()
    text = r.read()
    conn.close()
    return r.status, json.loads(text) if r.getheader("Content-Type") == "application/json" else {}


def files_under(root):
    return sorted(os.path.join(d, f) for d, _, fs in os.walk(root) for f in fs)


CASES = [
    ("/etc/passwd", "GET", "/api/scenario?path=/etc/passwd", {}, 403, "outside_allowed_roots"),
    ("relative traversal", "GET", "/api/scenario?path=../../../../../etc/passwd", {}, 403, "outside_allowed_roots"),
    ("traversal through worlds/", "GET", "/api/world?path=worlds/../../../../etc/passwd", {}, 403,
     "outside_allowed_roots"),
    ("foreign Host (DNS rebinding)", "GET", "/api/catalog", {"headers": {"Host": "evil.example:80"}}, 403, "bad_host"),
    ("cross-site text/plain POST", "POST", "/api/launch", {"body": {"scenario": SIM1},
                                                            "headers": {"Content-Type": "text/plain"}}, 415,
     "unsupported_media_type"),
    ("cross-site Origin", "POST", "/api/launch", {"body": {"scenario": SIM1},
                                                  "headers": {"Origin": "http://evil.example"}}, 403, "bad_origin"),
    ("POST without the page's token", "POST", "/api/launch", {"body": {"scenario": SIM1}, "token": False}, 403,
     "bad_token"),
    ("launch args passed to roslaunch", "POST", "/api/launch",
     {"body": {"scenario": SIM1, "args": ["--dump-params", "--nodes"]}}, 400, None),
    ("missing file", "GET", "/api/scenario?path=scenarios/nope.yaml", {}, 404, None),
    ("directory", "GET", "/api/scenario?path=scenarios", {}, 400, None),
    ("non-YAML file", "GET", "/api/scenario?path=package.xml", {}, 422, None),
    ("JSON list body", "POST", "/api/validate", {"raw": b"[1, 2, 3]"}, 400, None),
    ("invalid scenario", "POST", "/api/validate", {"body": {"scenario": {"world": "worlds/doors.yaml"}}}, 422, None),
    # issue 31 (item 5): paths that cannot name a file, reserved names, YAML that expands or is not text
    ("NUL byte in a scenario path", "GET", "/api/scenario?path=scenarios/sim1.yaml%00.txt", {}, 400, "bad_path"),
    ("NUL byte in a world path", "GET", "/api/world?path=worlds/doors.yaml%00.txt", {}, 400, "bad_path"),
    ("newline in a path", "GET", "/api/scenario?path=scenarios/sim1.yaml%0A%5BFATAL%5D", {}, 400, "bad_path"),
    ("path of 10000 characters", "GET", "/api/world?path=" + "a/" * 5000, {}, 400, "bad_path"),
    ("NUL byte in a scenario's world", "POST", "/api/validate",
     {"body": {"scenario": dict(SIM1, world="worlds/doors.yaml\x00.txt")}}, 400, "bad_path"),
    ("NUL byte in a scenario's domain", "POST", "/api/validate",
     {"body": {"scenario": dict(SIM1, domain="domains/doors/domain.pddl\x00")}}, 400, "bad_path"),
    ("scenario named uploads (generate)", "POST", "/api/generate", {"body": {"scenario": dict(SIM1, name="uploads")}},
     422, "reserved_name"),
    ("scenario named uploads (launch)", "POST", "/api/launch", {"body": {"scenario": dict(SIM1, name="uploads")}},
     422, "reserved_name"),
    ("upload name with a newline", "POST", "/api/upload", {"body": {"name": "x.yaml\n", "text": "grid: []"}}, 400,
     "bad_field"),
    ("alias bomb uploaded", "POST", "/api/upload", {"body": {"name": "bomb.yaml", "text": BOMB}}, 422, "unsafe_yaml"),
    ("merge key uploaded", "POST", "/api/upload",
     {"body": {"name": "m.yaml", "text": "world: w.yaml\nr: &r {start: wp1}\nrobots: {robot1: {<<: *r}}\n"}},
     422, "unsafe_yaml"),
    ("200-deep nesting uploaded", "POST", "/api/upload",
     {"body": {"name": "deep.yaml", "text": "grid: " + "[" * 200 + "]" * 200}}, 422, "unsafe_yaml"),
    ("NUL character uploaded", "POST", "/api/upload", {"body": {"name": "nul.yaml", "text": "grid: ['#\x00#']"}},
     422, "not_yaml"),
    ("lone surrogate uploaded", "POST", "/api/upload", {"body": {"name": "s.yaml", "text": "grid: ['\ud800']"}},
     422, "not_utf8"),
    ("alias bomb world read", "GET", "/api/world?path=test/robustness/data/alias_bomb_world.yaml", {}, 422,
     "unsafe_yaml"),
    ("alias bomb scenario read", "GET", "/api/scenario?path=test/robustness/data/alias_bomb_scenario.yaml", {}, 422,
     "unsafe_yaml"),
    ("world not UTF-8", "GET", "/api/world?path=test/robustness/data/not_utf8_world.yaml", {}, 422, "not_utf8"),
    ("scenario not UTF-8", "GET", "/api/scenario?path=test/robustness/data/not_utf8_scenario.yaml", {}, 422,
     "not_utf8"),
    ("scenario whose world is not UTF-8", "POST", "/api/validate",
     {"body": {"scenario": dict(SIM1, world="test/robustness/data/not_utf8_world.yaml")}}, 422, "invalid_scenario"),
    ("JSON body nested 200000 deep", "POST", "/api/validate", {"raw": b"[" * 200_000}, 400, "bad_json"),
]


@pytest.mark.parametrize("method,path,options,status,kind", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_the_gui_answers_each_finding_with_a_status_and_keeps_serving(gui, method, path, options, status, kind):
    server, launcher, out = gui
    before, calls = files_under(out), len(launcher.calls)
    got, answer = send(server, method, path, **options)
    assert got == status, answer
    assert answer.get("ok") is False and (kind is None or answer.get("kind") == kind), answer
    assert len(launcher.calls) == calls and files_under(out) == before
    assert send(server, "POST", "/api/validate", {"scenario": SIM1})[0] == 200


def test_a_huge_content_length_is_refused_at_once(gui):
    server, _, _ = gui
    port = server.httpd.server_address[1]
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(b"POST /api/validate HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Type: application/json\r\n"
                  b"X-GUI-Token: %s\r\nContent-Length: 1000000000\r\n\r\n" % (port, server.token.encode()))
        head = s.recv(200)        # the socket's 10 s timeout is the deadline: the answer comes before the body
    assert head.startswith(b"HTTP/1.") and b" 413 " in head.split(b"\r\n")[0]
    assert send(server, "POST", "/api/validate", {"scenario": SIM1})[0] == 200


# ---- issue 31 (item 5): what the table's status and kind do not show ----------------------------
def start_server(tmp_path, **options):
    allowed = tmp_path / "mine"
    allowed.mkdir(exist_ok=True)
    server = GuiServer("127.0.0.1", 0, str(tmp_path / "out"), launcher=NoLaunch(), allowed_roots=[str(allowed)],
                       read_timeout=2.0, **options)
    server.start_background()
    return server, allowed


@pytest.fixture
def mine(tmp_path):
    server, allowed = start_server(tmp_path)
    yield server, allowed
    server.shutdown()


@pytest.mark.parametrize("method,path,body,kind,where", [
    ("POST", "/api/upload", {"name": "bomb.yaml", "text": BOMB}, "unsafe_yaml", "upload bomb.yaml:7:8: "),
    ("GET", "/api/world?path=test/robustness/data/alias_bomb_world.yaml", None, "unsafe_yaml",
     "alias_bomb_world.yaml:7:8: "),
    ("GET", "/api/scenario?path=test/robustness/data/alias_bomb_scenario.yaml", None, "unsafe_yaml",
     "alias_bomb_scenario.yaml:6:8: "),
    ("GET", "/api/world?path=test/robustness/data/not_utf8_world.yaml", None, "not_utf8",
     "not_utf8_world.yaml:1:41: not valid UTF-8"),
    ("GET", "/api/scenario?path=test/robustness/data/not_utf8_scenario.yaml", None, "not_utf8",
     "not_utf8_scenario.yaml:7:28: not valid UTF-8"),
    ("POST", "/api/validate", {"scenario": dict(SIM1, world="test/robustness/data/not_utf8_world.yaml")},
     "invalid_scenario", "not_utf8_world.yaml:1:41: not valid UTF-8"),
])
def test_hostile_yaml_gets_a_short_answer_naming_file_and_line(gui, method, path, body, kind, where):
    server, _, _ = gui
    port = server.httpd.server_address[1]
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    headers = {"Host": "127.0.0.1:%d" % port, "Content-Type": "application/json", "X-GUI-Token": server.token}
    conn.request(method, path, body=None if body is None else json.dumps(body).encode(), headers=headers)
    raw = conn.getresponse().read()
    conn.close()
    assert len(raw) < 1500, len(raw)        # was 597 MB for the bomb read back
    answer = json.loads(raw)
    assert answer["kind"] == kind and where in answer["error"], answer


def test_sixteen_concurrent_uploads_of_one_name_all_succeed_and_leave_one_whole_file(mine):
    server, _ = mine
    texts = ["# writer %d\nworld: worlds/doors.yaml\nrobots: {robot1: {start: wp1}}\npad: '%s'\n" % (i, "x" * 200_000)
             for i in range(16)]
    results = [None] * 16

    def upload(i):
        results[i] = send(server, "POST", "/api/upload", {"name": "same.yaml", "text": texts[i]})

    threads = [threading.Thread(target=upload, args=(i,)) for i in range(16)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert [r[0] for r in results] == [200] * 16, [r[1] for r in results if r[0] != 200]
    with open(os.path.join(server.upload_dir, "same.yaml")) as f:
        assert f.read() in texts             # one writer's text, whole
    assert os.listdir(server.upload_dir) == ["same.yaml"]     # no temporary file left


def test_uploads_past_the_quota_are_refused_with_413(tmp_path):
    assert (UPLOAD_QUOTA_BYTES, UPLOAD_QUOTA_FILES) == (32 * 1024 * 1024, 100)   # 15 x 3 MB is past it
    server, _ = start_server(tmp_path, upload_quota_bytes=1_000_000, upload_quota_files=4)
    try:
        text = "grid: ['#']\npad: '%s'\n" % ("x" * 300_000)
        answers = [send(server, "POST", "/api/upload", {"name": "w%d.yaml" % i, "text": text}) for i in range(4)]
        assert [a[0] for a in answers] == [200, 200, 200, 413]
        assert answers[3][1]["kind"] == "upload_quota" and "quota of 4 files and 1000000 bytes" in answers[3][1]["error"]
        assert sorted(os.listdir(server.upload_dir)) == ["w0.yaml", "w1.yaml", "w2.yaml"]
        # replacing a file gives its room back; a small new file fits until the count is reached
        assert send(server, "POST", "/api/upload", {"name": "w0.yaml", "text": text})[0] == 200
        assert send(server, "POST", "/api/upload", {"name": "small.yaml", "text": "grid: []"})[0] == 200
        status, answer = send(server, "POST", "/api/upload", {"name": "small2.yaml", "text": "grid: []"})
        assert (status, answer["kind"]) == (413, "upload_quota")
        assert len(os.listdir(server.upload_dir)) == 4
    finally:
        server.shutdown()


WORLD_TEXT = "name: w\nresolution: 0.5\ngrid: ['###', '#.#', '###']\nwaypoints: {wp1: [1, 1]}\n"
SCENARIO_TEXT = "world: worlds/doors.yaml\nrobots: {robot1: {start: wp1}}\n"


def test_a_root_holding_a_link_to_slash_is_listed_fast_and_only_inside(mine, tmp_path):
    server, allowed = mine
    (allowed / "w.yaml").write_text(WORLD_TEXT)
    (allowed / "sub").mkdir()
    (allowed / "sub" / "s.yaml").write_text(SCENARIO_TEXT)
    (allowed / "slash").symlink_to("/")                  # made /api/catalog walk the whole disk
    (allowed / "loop").symlink_to(allowed)               # back to the root itself
    (allowed / "passwd.yaml").symlink_to("/etc/passwd")
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.yaml").write_text(WORLD_TEXT)
    (allowed / "out").symlink_to(outside)
    start = time.monotonic()
    status, answer = send(server, "GET", "/api/catalog")
    assert status == 200 and time.monotonic() - start < 5.0
    mine_listed = [p for p in answer["worlds"] + answer["scenarios"] if p.startswith(str(tmp_path))]
    assert sorted(mine_listed) == [str(allowed / "sub" / "s.yaml"), str(allowed / "w.yaml")]
    assert answer["truncated"] == []


@pytest.mark.parametrize("bound", ["entries", "depth", "seconds"])
def test_a_walk_cut_short_by_a_bound_is_reported_truncated(mine, bound):
    server, allowed = mine
    if bound == "entries":
        for i in range(50):
            (allowed / ("w%02d.yaml" % i)).write_text(WORLD_TEXT)
        server.walk_entries = 20
    elif bound == "depth":
        deep = allowed.joinpath(*["d%d" % i for i in range(12)])
        deep.mkdir(parents=True)
        (deep / "w.yaml").write_text(WORLD_TEXT)
        (allowed / "w.yaml").write_text(WORLD_TEXT)
    else:
        (allowed / "w.yaml").write_text(WORLD_TEXT)
        ticks = iter(range(0, 10**6, 10))               # every reading of the clock is 10 s later
        server.clock = lambda: float(next(ticks))
    status, answer = send(server, "GET", "/api/catalog")
    assert status == 200 and answer["truncated"] == [str(allowed)], answer["truncated"]
    listed = [p for p in answer["worlds"] if p.startswith(str(allowed))]
    assert len(listed) <= {"entries": 20, "depth": 1, "seconds": 1}[bound]
