"""The scenario GUI's server against hostile and clumsy requests: files outside the allowed roots,
DNS rebinding, cross-site POSTs, missing tokens, launch arguments that are not ours, malformed
bodies and files, huge or slow bodies, and SIGINT/SIGTERM. Every case asserts the HTTP status and
the error kind, and that the server still answers a good request afterwards."""
import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from rosplan_multirobot.gui.server import GuiServer

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM1 = {"name": "sim1", "world": "worlds/doors.yaml",
        "robots": {"robot1": {"start": "wp1"}, "robot2": {"start": "wp0"}},
        "goals": {"robots": {"robot2": "wp10"}}}


class RecordingLauncher:
    def __init__(self):
        self.calls = []

    def start(self, launch_path, args, log_path):
        self.calls.append((launch_path, list(args)))
        return {"ok": True, "command": "roslaunch " + launch_path, "pid": 0, "log": log_path}

    def stop(self):
        pass

    def running(self):
        return False


@pytest.fixture
def gui(tmp_path):
    allowed = tmp_path / "mine"
    allowed.mkdir()
    launcher = RecordingLauncher()
    server = GuiServer("127.0.0.1", 0, str(tmp_path / "out"), launcher=launcher,
                       allowed_roots=[str(allowed)], read_timeout=1.0, max_body=64 * 1024)
    server.start_background()
    yield server, launcher, allowed
    server.shutdown()


def request(server, method, path, body=None, headers=None, token=True, raw=None):
    """(status, JSON answer) of one request; body is JSON-encoded unless raw bytes are given."""
    port = server.httpd.server_address[1]
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    h = {"Host": "127.0.0.1:%d" % port}
    if method == "POST":
        h["Content-Type"] = "application/json"
        if token:
            h["X-GUI-Token"] = server.token
    h.update(headers or {})
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    conn.request(method, path, body=data, headers=h)
    r = conn.getresponse()
    text = r.read()
    conn.close()
    return r.status, json.loads(text) if r.getheader("Content-Type") == "application/json" else text


def assert_still_serving(server):
    status, answer = request(server, "POST", "/api/validate", {"scenario": SIM1})
    assert (status, answer["ok"]) == (200, True)


# ---- files only under the allowed roots ------------------------------------------------------
@pytest.mark.parametrize("path", ["/etc/passwd", "../../../../etc/passwd", "worlds/../../../etc/passwd",
                                  "~/.bashrc"])
def test_files_outside_the_roots_are_refused(gui, path):
    server, _, _ = gui
    for endpoint in ("/api/scenario", "/api/world"):
        status, answer = request(server, "GET", "%s?path=%s" % (endpoint, path))
        assert (status, answer["kind"]) == (403, "outside_allowed_roots"), (endpoint, answer)
        assert "root:" not in json.dumps(answer)
    assert_still_serving(server)


def test_a_symlink_out_of_a_root_is_refused(gui):
    server, _, allowed = gui
    (allowed / "link.yaml").symlink_to("/etc/passwd")
    status, answer = request(server, "GET", "/api/scenario?path=%s" % (allowed / "link.yaml"))
    assert (status, answer["kind"]) == (403, "outside_allowed_roots")


def test_a_posted_scenario_may_not_name_files_outside_the_roots(gui):
    server, launcher, _ = gui
    for key, value in (("world", "/etc/hostname"), ("domain", "/etc/passwd")):
        body = {"scenario": dict(SIM1, **{key: value})}
        status, answer = request(server, "POST", "/api/validate", body)
        assert (status, answer["kind"]) == (403, "outside_allowed_roots"), key
    status, answer = request(server, "POST", "/api/validate", {"scenario": SIM1, "base": "/etc/x.yaml"})
    assert (status, answer["kind"]) == (403, "outside_allowed_roots")


def test_files_under_an_allowed_root_open(gui):
    server, _, allowed = gui
    world = allowed / "own_world.yaml"
    world.write_text(open(os.path.join(ROOT, "worlds", "doors.yaml")).read())
    (allowed / "mission.yaml").write_text(
        "name: own\nworld: own_world.yaml\nrobots: {r1: {start: wp1}}\ngoals: {robots: {r1: wp9}}\n")
    status, answer = request(server, "GET", "/api/world?path=own_world.yaml&base=%s" % (allowed / "mission.yaml"))
    assert status == 200 and answer["name"] == "doors"
    status, answer = request(server, "GET", "/api/scenario?path=%s" % (allowed / "mission.yaml"))
    assert status == 200 and answer["scenario"]["world"] == "own_world.yaml"
    status, catalog = request(server, "GET", "/api/catalog")
    assert str(world) in catalog["worlds"] and str(allowed / "mission.yaml") in catalog["scenarios"]


# ---- every error an HTTP status ----------------------------------------------------------------
def test_missing_directory_non_yaml_and_wrong_shapes_get_a_status(gui):
    server, _, allowed = gui
    (allowed / "broken.yaml").write_text("robots: [unclosed\n")
    (allowed / "list.yaml").write_text("- a\n- b\n")
    (allowed / "binary.yaml").write_bytes(b"\xff\xfe\x00garbage")
    cases = [("/api/scenario?path=%s" % (allowed / "nope.yaml"), 404, "file_not_found"),
             ("/api/world?path=%s" % (allowed / "nope.yaml"), 404, "file_not_found"),
             ("/api/scenario?path=%s" % allowed, 400, "not_a_file"),
             ("/api/world?path=worlds", 400, "not_a_file"),
             ("/api/scenario?path=%s" % (allowed / "broken.yaml"), 422, "not_yaml"),
             ("/api/scenario?path=%s" % (allowed / "binary.yaml"), 422, "not_utf8"),
             ("/api/scenario?path=%s" % (allowed / "list.yaml"), 422, "invalid_scenario"),
             ("/api/scenario?path=worlds/doors.yaml", 422, "wrong_kind"),
             ("/api/world?path=scenarios/sim1.yaml", 422, "invalid_world"),
             ("/api/scenario", 400, "missing_field"),
             ("/api/nothing", 404, "no_endpoint"),
             ("/nothing.js", 404, "file_not_found"),
             ("/../server.py", 404, "file_not_found")]
    for path, code, kind in cases:
        status, answer = request(server, "GET", path)
        assert (status, answer["kind"]) == (code, kind), path
    status, answer = request(server, "GET", "/api/validate")
    assert (status, answer["kind"]) == (405, "method_not_allowed")
    assert_still_serving(server)


@pytest.mark.parametrize("raw, code, kind", [
    (b"[1, 2, 3]", 400, "body_not_object"),
    (b'"text"', 400, "body_not_object"),
    (b"{not json", 400, "bad_json"),
    (b"\xff\xfe", 400, "bad_json"),
    (b"{}", 400, "missing_field"),
    (b'{"scenario": [1]}', 400, "missing_field"),
    (json.dumps({"scenario": dict(SIM1, robots={})}).encode(), 422, "invalid_scenario"),
])
def test_malformed_bodies_get_a_status(gui, raw, code, kind):
    server, _, _ = gui
    status, answer = request(server, "POST", "/api/validate", raw=raw)
    assert (status, answer["kind"]) == (code, kind)
    assert_still_serving(server)


# ---- DNS rebinding, cross-site requests, the token ----------------------------------------------
def test_other_host_names_are_refused(gui):
    server, _, _ = gui
    port = server.httpd.server_address[1]
    for host in ("evil.example:%d" % port, "127.0.0.1:1", "attacker.test"):
        status, answer = request(server, "GET", "/api/catalog", headers={"Host": host})
        assert (status, answer["kind"]) == (403, "bad_host"), host
        status, _ = request(server, "GET", "/", headers={"Host": host})
        assert status == 403
    status, _ = request(server, "GET", "/api/catalog", headers={"Host": "localhost:%d" % port})
    assert status == 200


def test_cross_site_posts_are_refused(gui):
    server, launcher, _ = gui
    body = {"scenario": SIM1}
    for headers in ({"Origin": "http://evil.example"}, {"Origin": "null"},
                    {"Sec-Fetch-Site": "cross-site"}):
        status, answer = request(server, "POST", "/api/launch", body, headers=headers)
        assert (status, answer["kind"]) == (403, "bad_origin"), headers
    # a cross-site form or text/plain fetch cannot send JSON: refused before anything runs
    status, answer = request(server, "POST", "/api/launch", body, headers={"Content-Type": "text/plain"})
    assert (status, answer["kind"]) == (415, "unsupported_media_type")
    assert launcher.calls == []


def test_state_changing_posts_need_the_token_of_the_page(gui):
    server, launcher, _ = gui
    status, answer = request(server, "POST", "/api/launch", {"scenario": SIM1}, token=False)
    assert (status, answer["kind"]) == (403, "bad_token")
    status, answer = request(server, "POST", "/api/launch", {"scenario": SIM1}, token=False,
                             headers={"X-GUI-Token": "guessed"})
    assert (status, answer["kind"]) == (403, "bad_token")
    assert launcher.calls == []
    status, page = request(server, "GET", "/")
    assert status == 200 and ('content="%s"' % server.token).encode() in page
    port = server.httpd.server_address[1]
    status, answer = request(server, "POST", "/api/launch", {"scenario": SIM1},
                             headers={"Origin": "http://127.0.0.1:%d" % port})
    assert status == 200 and len(launcher.calls) == 1


# ---- launch arguments: known names, checked values, never free text ----------------------------
@pytest.mark.parametrize("args", [
    ["--dump-params", "--nodes"], {"--nodes": True}, {"real_time_factor": "1; rm -rf /"},
    {"real_time_factor": -1}, {"real_time_factor": float("nan")}, {"dispatch_mode": "fastest"},
    {"record": "yes"}, {"duration_noise": 1.5}, {"planner": "/bin/sh -c id"},
])
def test_only_known_launch_arguments_with_checked_values(gui, args):
    server, launcher, _ = gui
    raw = json.dumps({"scenario": SIM1, "args": args}).replace("NaN", "1e999").encode()
    status, answer = request(server, "POST", "/api/launch", raw=raw)
    assert (status, answer["kind"]) == (400, "bad_launch_argument"), args
    assert launcher.calls == []


def test_checked_launch_arguments_reach_roslaunch_as_typed_values(gui):
    server, launcher, _ = gui
    args = {"real_time_factor": "4", "record": True, "nav_backend": "roadmap", "path_timeout": 60}
    status, _ = request(server, "POST", "/api/launch", {"scenario": SIM1, "args": args})
    assert status == 200
    assert launcher.calls[0][1] == ["real_time_factor:=4.0", "record:=true", "nav_backend:=roadmap",
                                    "path_timeout:=60.0"]
    bad = dict(SIM1, launch={"real_time_factor": "fast"})
    status, answer = request(server, "POST", "/api/generate", {"scenario": bad})
    assert (status, answer["kind"]) == (422, "invalid_scenario")
    assert "launch.real_time_factor" in answer["error"]


# ---- bounded bodies: size and read time -------------------------------------------------------
def raw_exchange(server, head, body=b"", wait=5.0):
    """Send raw bytes, return (seconds until the server answered or closed, response bytes)."""
    sock = socket.create_connection(server.httpd.server_address[:2], timeout=wait)
    t0 = time.monotonic()
    sock.sendall(head + body)
    data = b""
    try:
        while True:
            chunk = sock.recv(65536)
            if not chunk:
                break
            data += chunk
    except socket.timeout:
        pass
    sock.close()
    return time.monotonic() - t0, data


def post_head(server, length):
    port = server.httpd.server_address[1]
    return ("POST /api/validate HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Type: application/json\r\n"
            "X-GUI-Token: %s\r\nContent-Length: %s\r\n\r\n" % (port, server.token, length)).encode()


def test_a_huge_content_length_is_refused_at_once(gui):
    server, _, _ = gui
    took, data = raw_exchange(server, post_head(server, 10 ** 9), b"{")
    assert data.startswith(b"HTTP/1.0 413") and b"body_too_large" in data and took < 2.0
    took, data = raw_exchange(server, post_head(server, "-5"))
    assert data.startswith(b"HTTP/1.0 400")
    assert_still_serving(server)


def test_a_body_that_never_comes_times_out(gui):
    server, _, _ = gui
    took, data = raw_exchange(server, post_head(server, 1000), b'{"scenario": ')
    assert data.startswith(b"HTTP/1.0 408") and b"read_timeout" in data
    assert 0.9 < took < 3.0          # the server's read timeout is 1 s here
    took, data = raw_exchange(server, b"GET /api/catalog HTTP/1.1\r\nHost: 127")   # no end of headers
    assert took < 3.0                # closed by the server, not by our 5 s wait
    assert_still_serving(server)


def test_missing_content_length_and_chunked_bodies(gui):
    server, _, _ = gui
    port = server.httpd.server_address[1]
    head = ("POST /api/validate HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Type: application/json\r\n"
            "X-GUI-Token: %s\r\n" % (port, server.token)).encode()
    _, data = raw_exchange(server, head + b"Connection: close\r\n\r\n")
    assert data.startswith(b"HTTP/1.0 411")
    _, data = raw_exchange(server, head + b"Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n")
    assert data.startswith(b"HTTP/1.0 411")


# ---- uploads ---------------------------------------------------------------------------------------
def test_uploads_go_to_the_upload_folder_only(gui, tmp_path):
    server, _, _ = gui
    text = open(os.path.join(ROOT, "worlds", "doors.yaml")).read()
    status, answer = request(server, "POST", "/api/upload", {"name": "../../evil.yaml", "text": text})
    assert status == 200 and answer["path"] == str(tmp_path / "out" / "uploads" / "evil.yaml")
    assert answer["kind"] == "world"
    for name, body, code, kind in (("x.sh", text, 400, "bad_field"),
                                   ("bad.yaml", "a: [", 422, "not_yaml"),
                                   ("list.yaml", "- 1\n", 422, "invalid_scenario")):
        status, answer = request(server, "POST", "/api/upload", {"name": name, "text": body})
        assert (status, answer["kind"]) == (code, kind), name
    status, answer = request(server, "GET", "/api/world?path=%s" % (tmp_path / "out" / "uploads" / "evil.yaml"))
    assert status == 200


# ---- stopping ----------------------------------------------------------------------------------
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_the_command_line_server_stops_on_signals(tmp_path, sig):
    proc = subprocess.Popen([sys.executable, "-m", "rosplan_multirobot.gui", "--port", "0",
                             "--out", str(tmp_path / "out")],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        line = proc.stdout.readline()
        assert line.startswith("scenario GUI at http://127.0.0.1:"), line
        # a client holding a connection open must not keep the server from stopping
        port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
        held = socket.create_connection(("127.0.0.1", port))
        held.sendall(b"GET / HTTP/1.1\r\nHost: 127")
        time.sleep(0.2)
        proc.send_signal(sig)
        assert proc.wait(5) == 0
        assert "scenario GUI stopped" in proc.stdout.read()
        held.close()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
