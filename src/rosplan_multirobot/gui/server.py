"""The scenario GUI's web server: static page files plus JSON endpoints, on Python's http.server.

No rospy here: the ROS node (ros/scenario_gui.py) passes in a live-data source and the
environment to launch with, so the server and page are tested without a master.

    GET  /                     the page (static/index.html, app.js, style.css)
    GET  /api/catalog          worlds, scenarios and domains shipped in the package
    GET  /api/world?path=P     a world as JSON: size, walls, doors, waypoints
    GET  /api/scenario?path=P  a scenario file's data (to load it into the editor)
    POST /api/validate         {scenario}            -> {ok, error}
    POST /api/generate         {scenario}            -> {ok, dir, files {kind: path}, texts}
    POST /api/launch           {scenario, args}      -> {ok, command, pid}; starts roslaunch
    POST /api/stop                                   -> {ok}; stops what /api/launch started
    GET  /api/live             robot poses, planned paths, action timeline, progress
"""
from __future__ import annotations

import glob
import json
import mimetypes
import os
import signal
import subprocess
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import parse_qs, urlparse

import yaml

from ..scenario.generate import generate
from ..scenario.model import PACKAGE_ROOT, ScenarioError, resolve_path, scenario_from_dict
from ..world import WorldError, _natural_key, load_world

STATIC_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "static")


def world_json(path: str) -> dict:
    world = load_world(resolve_path(path, PACKAGE_ROOT))
    return {
        "name": world.name, "path": path, "width": world.width, "height": world.height,
        "resolution": world.resolution, "origin": list(world.origin),
        "walls": sorted([list(c) for c in world.walls]),
        "waypoints": {n: list(world.waypoints[n]) for n in sorted(world.waypoints, key=_natural_key)},
        "doors": {d.name: {"cells": [list(c) for c in d.cells], "between": list(d.between),
                           "operated_from": list(d.operated_from),
                           "initially": "open" if d.initially_open else "closed"}
                  for d in world.doors.values()},
    }


def catalog() -> dict:
    def rel(pattern):
        return sorted(os.path.relpath(p, PACKAGE_ROOT)
                      for p in glob.glob(os.path.join(PACKAGE_ROOT, pattern)))
    return {"worlds": rel("worlds/*.yaml"), "scenarios": rel("scenarios/*.yaml"),
            "domains": rel("domains/*/domain.pddl")}


class Launcher:
    """Starts the generated launch file with roslaunch (on the master of `env`) and stops it."""

    def __init__(self, env=None):
        self.env = env
        self.proc = None
        self.lock = threading.Lock()

    def start(self, launch_path: str, args, log_path: str) -> dict:
        with self.lock:
            self._stop()
            command = ["roslaunch", launch_path] + list(args)
            try:
                with open(log_path, "w") as log:
                    self.proc = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                                 env=self.env, start_new_session=True)
            except OSError as e:
                return {"ok": False, "error": "cannot start roslaunch: %s (is ROS sourced?)" % e.strerror}
            return {"ok": True, "command": " ".join(command), "pid": self.proc.pid, "log": log_path}

    def _stop(self):
        if self.proc and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        self.proc = None

    def stop(self):
        with self.lock:
            self._stop()

    def running(self) -> bool:
        return bool(self.proc and self.proc.poll() is None)


class GuiServer:
    def __init__(self, host: str, port: int, out_root: str, live=None, launch_env=None,
                 launcher=None):
        self.out_root = out_root
        self.live = live
        self.launcher = launcher or Launcher(launch_env)
        app = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, fmt, *args):  # keep the node's console quiet
                pass

            def do_GET(self):
                app.handle(self, "GET")

            def do_POST(self):
                app.handle(self, "POST")

        self.httpd = ThreadingHTTPServer((host, port), Handler)
        self.httpd.daemon_threads = True

    @property
    def url(self) -> str:
        host, port = self.httpd.server_address[:2]
        return "http://%s:%d/" % (host, port)

    def serve_forever(self):
        self.httpd.serve_forever(poll_interval=0.2)

    def start_background(self) -> threading.Thread:
        thread = threading.Thread(target=self.serve_forever, daemon=True)
        thread.start()
        return thread

    def shutdown(self):
        self.launcher.stop()
        self.httpd.shutdown()
        self.httpd.server_close()

    # -- requests ---------------------------------------------------------------------------
    def handle(self, request, method):
        url = urlparse(request.path)
        try:
            if method == "GET" and not url.path.startswith("/api/"):
                return self._static(request, url.path)
            body = {}
            if method == "POST":
                length = int(request.headers.get("Content-Length") or 0)
                raw = request.rfile.read(length) if length else b"{}"
                body = json.loads(raw.decode("utf-8") or "{}")
            query = {k: v[0] for k, v in parse_qs(url.query).items()}
            route = self.routes().get((method, url.path))
            if route is None:
                return self._json(request, {"ok": False, "error": "no such endpoint"}, 404)
            self._json(request, route(query, body))
        except (ScenarioError, WorldError) as e:
            self._json(request, {"ok": False, "error": str(e)}, 200)
        except (ValueError, KeyError, TypeError) as e:  # malformed request: answer, never die
            self._json(request, {"ok": False, "error": "bad request: %s" % e}, 400)

    def routes(self):
        return {("GET", "/api/catalog"): lambda q, b: catalog(),
                ("GET", "/api/world"): lambda q, b: world_json(q["path"]),
                ("GET", "/api/scenario"): self.get_scenario,
                ("POST", "/api/validate"): self.validate,
                ("POST", "/api/generate"): self.generate,
                ("POST", "/api/launch"): self.launch,
                ("POST", "/api/stop"): self.stop,
                ("GET", "/api/live"): self.live_view}

    def _scenario(self, body):
        data = body.get("scenario")
        if not isinstance(data, dict):
            raise ValueError("expected {\"scenario\": {...}}")
        return scenario_from_dict(data, "scenario '%s'" % data.get("name", "?"), PACKAGE_ROOT)

    def get_scenario(self, query, body):
        with open(resolve_path(query["path"], PACKAGE_ROOT)) as f:
            return {"ok": True, "scenario": yaml.safe_load(f)}

    def validate(self, query, body):
        s = self._scenario(body)
        return {"ok": True, "summary": "%d robots, %d waypoints, %d doors"
                % (len(s.robots), len(s.world.waypoints), len(s.world.doors))}

    def _generate(self, body):
        scenario = self._scenario(body)
        out_dir = os.path.join(self.out_root, scenario.name)
        files = generate(scenario, out_dir)
        texts = {}
        for kind, path in files.items():
            with open(path) as f:
                texts[kind] = f.read()
        return scenario, {"ok": True, "dir": out_dir, "files": files, "texts": texts}

    def generate(self, query, body):
        return self._generate(body)[1]

    def launch(self, query, body):
        scenario, result = self._generate(body)
        args = [str(a) for a in body.get("args", [])]
        started = self.launcher.start(result["files"]["launch"], args,
                                      os.path.join(result["dir"], "roslaunch.log"))
        if started.get("ok") and self.live is not None:
            self.live.start(scenario)
        started["dir"] = result["dir"]
        return started

    def stop(self, query, body):
        self.launcher.stop()
        return {"ok": True}

    def live_view(self, query, body):
        snap = self.live.snapshot() if self.live is not None else None
        return {"ok": True, "available": snap is not None, "running": self.launcher.running(),
                "live": snap}

    def _static(self, request, path):
        name = "index.html" if path in ("", "/") else path.lstrip("/")
        full = os.path.normpath(os.path.join(STATIC_DIR, name))
        if not full.startswith(STATIC_DIR + os.sep) or not os.path.isfile(full):
            return self._json(request, {"ok": False, "error": "not found"}, 404)
        with open(full, "rb") as f:
            data = f.read()
        request.send_response(200)
        request.send_header("Content-Type", mimetypes.guess_type(full)[0] or "application/octet-stream")
        request.send_header("Content-Length", str(len(data)))
        request.send_header("Cache-Control", "no-store")
        request.end_headers()
        request.wfile.write(data)

    @staticmethod
    def _json(request, data, status=200):
        payload = json.dumps(data).encode("utf-8")
        request.send_response(status)
        request.send_header("Content-Type", "application/json")
        request.send_header("Content-Length", str(len(payload)))
        request.send_header("Cache-Control", "no-store")
        request.end_headers()
        request.wfile.write(payload)
