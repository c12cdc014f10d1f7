"""The scenario GUI findings replayed: each request gets an HTTP status and error kind, nothing is
launched or written, and the server still validates a good scenario afterwards."""
import http.client
import json
import os
import socket

import pytest

from rosplan_multirobot.gui.server import GuiServer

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
