"""The scenario GUI's web server: static page files plus JSON endpoints, on Python's http.server.

No rospy here: the ROS node (ros/nodes/scenario_gui.py) passes in a live-data source and the
environment to launch with, so the server and page are tested without a master.

    GET  /                     the page (static/index.html, app.js, style.css)
    GET  /api/catalog          worlds, scenarios, domains (package, allowed roots, uploads), the
                               real path of each, and the launch arguments with their bounds
    GET  /api/world?path=P[&base=S]     a world as JSON (P relative to S's folder, then the package)
    GET  /api/domain?path=P[&base=S][&types=T,..][&robot_key=K]
                               a domain's name, operators and each type's default capabilities
    GET  /api/scenario?path=P  a scenario file's data, as written, to load into the editor
    POST /api/validate         {scenario, base?}         -> {ok, summary}
    POST /api/generate         {scenario, base?}         -> {ok, dir, files {kind: path}, texts}
    POST /api/launch           {scenario, base?, args?}  -> {ok, command, pid}; starts roslaunch
    POST /api/stop                                       -> {ok}; stops what /api/launch started
    POST /api/upload           {name, text}              -> {ok, path, kind}; into OUT/uploads/
    GET  /api/live             robot poses, planned paths, door states, action timeline, progress,
                               and the scenario that was launched (a page opened during the run
                               loads it and follows the run)

Security (see docs/scenario_tool.md): files are read only under the allowed roots (the package,
the output directory with its uploads, and the directories given with --allow / ~allowed_roots);
every request must name one of the server's own hosts (DNS rebinding); POSTs must be JSON from
the server's own page (Origin, Sec-Fetch-Site) and carry the per-run token of the page
(X-GUI-Token); bodies are bounded in size and read time; every error is an HTTP status with a
JSON body {ok: false, kind, error}.
"""
from __future__ import annotations

import errno
import glob
import json
import logging
import mimetypes
import os
import re
import signal
import socket
import subprocess
import tempfile
import threading
import time
from collections import deque
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple
from urllib.parse import parse_qs, urlparse

from ..analysis.palette import ROBOT_COLOURS
from ..dispatch.plan import operators_for_robot
from ..pddl import PddlError, load_domain
from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from ..pddl.vocabulary import VocabularyError, resolve
from ..safe_yaml import MAX_YAML_BYTES, load_yaml, load_yaml_file
from ..scenario.generate import generate
from ..scenario.launch_args import LAUNCH_ARGS, LaunchArgError, check_launch_args, launch_text
from ..scenario.load import scenario_from_dict
from ..scenario.model import PACKAGE_ROOT, Scenario, ScenarioError, resolve_path
from ..textfile import TextFileError, TextProblem, read_bytes
from ..world import World, WorldError, _natural_key, load_world
from .security import (
    RESERVED_NAMES,
    AllowedRoots,
    ErrorKind,
    HttpError,
    RequestPolicy,
    check_path_text,
    host_names,
)

STATIC_DIR = os.path.join(os.path.dirname(os.path.realpath(__file__)), "static")
# relative paths are read from the package's real folder: '..' then means what it says on disk
PACKAGE = os.path.realpath(PACKAGE_ROOT)
TOKEN_PLACEHOLDER = "{{GUI_TOKEN}}"
INITIAL_PLACEHOLDER = "{{GUI_INITIAL}}"
DEFAULT_WORLD = "worlds/doors.yaml"
DEFAULT_DOMAIN = "domains/doors/domain.pddl"    # a scenario without `domain:` (scenario/model.py)
MAX_BODY = 4 * 1024 * 1024          # bytes of a POST body (a scenario or an uploaded file)
READ_TIMEOUT = 10.0                 # seconds to receive a request's headers or its whole body
CATALOG_LIMIT = 300                 # YAML and PDDL files listed per extra root
# The catalog's walk of a root: directory entries looked at, folder depth, seconds, bytes read of
# a file to tell a world from a scenario (a root may hold a link to / or a huge tree).
WALK_ENTRIES = 5000
WALK_DEPTH = 8
WALK_SECONDS = 2.0
CLASSIFY_BYTES = 256 * 1024
# What OUT/uploads/ may hold in all (a parameter of the server and the node).
UPLOAD_QUOTA_BYTES = 32 * 1024 * 1024
UPLOAD_QUOTA_FILES = 100
_UPLOAD_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,100}\.ya?ml$")
SECURITY_HEADERS = (
    ("X-Content-Type-Options", "nosniff"),
    ("X-Frame-Options", "DENY"),
    ("Content-Security-Policy", "default-src 'self'; style-src 'self' 'unsafe-inline'; "
                                "img-src 'self' data:; frame-ancestors 'none'"),
    ("Cache-Control", "no-store"),
)
# A PDDL file is listed as a domain when its first CLASSIFY_BYTES hold "(define (domain".
_DOMAIN_HEAD = re.compile(rb"\(\s*define\s*\(\s*domain[\s)]", re.IGNORECASE)
log = logging.getLogger(__name__)
Json = Dict[str, Any]     # a request's query or body, or an answer, as JSON data


def _bad(kind: ErrorKind, message: str, status: HTTPStatus = HTTPStatus.BAD_REQUEST) -> HttpError:
    return HttpError(status, kind, message)


def world_json(world: World, path: str) -> Json:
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


def yaml_kind(data: object) -> Optional[str]:
    """'world' or 'scenario' for YAML data of that shape, else None."""
    if isinstance(data, dict) and "grid" in data:
        return "world"
    if isinstance(data, dict) and "robots" in data and "world" in data:
        return "scenario"
    return None


# How each refusal of textfile/safe_yaml is answered.
_TEXT_ANSWERS = {
    TextProblem.UNREADABLE: (ErrorKind.NOT_FOUND, HTTPStatus.NOT_FOUND),
    TextProblem.NOT_REGULAR: (ErrorKind.NOT_A_FILE, HTTPStatus.BAD_REQUEST),
    TextProblem.TOO_LARGE: (ErrorKind.TOO_LARGE, HTTPStatus.REQUEST_ENTITY_TOO_LARGE),
    TextProblem.NOT_UTF8: (ErrorKind.NOT_UTF8, HTTPStatus.UNPROCESSABLE_ENTITY),
    TextProblem.NOT_PRINTABLE: (ErrorKind.NOT_YAML, HTTPStatus.UNPROCESSABLE_ENTITY),
    TextProblem.SYNTAX: (ErrorKind.NOT_YAML, HTTPStatus.UNPROCESSABLE_ENTITY),
    TextProblem.ALIAS: (ErrorKind.UNSAFE_YAML, HTTPStatus.UNPROCESSABLE_ENTITY),
    TextProblem.TOO_DEEP: (ErrorKind.UNSAFE_YAML, HTTPStatus.UNPROCESSABLE_ENTITY),
}


def text_error(e: TextFileError, what: str) -> HttpError:
    kind, status = _TEXT_ANSWERS[e.problem]
    return HttpError(status, kind, "%s %s" % (what, e), {"line": e.line, "column": e.column})


def read_yaml(path: str, what: str) -> Any:
    try:
        return load_yaml_file(path, MAX_YAML_BYTES, what)
    except TextFileError as e:
        raise text_error(e, what) from e


class Launcher:
    """Starts the generated launch file with roslaunch (on the master of `env`) and stops it."""

    def __init__(self, env: Optional[Dict[str, str]] = None):
        self.env = env
        self.proc: Optional[subprocess.Popen[bytes]] = None
        self.lock = threading.Lock()

    def start(self, launch_path: str, args: Sequence[str], log_path: str) -> Json:
        """args: `name:=value` texts built by the server from checked launch arguments."""
        with self.lock:
            self._stop()
            command = ["roslaunch", launch_path] + list(args)
            try:
                with open(log_path, "w") as out:
                    self.proc = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT,
                                                 env=self.env, start_new_session=True)
            except OSError as e:
                raise HttpError(HTTPStatus.INTERNAL_SERVER_ERROR, ErrorKind.LAUNCH_FAILED,
                                "cannot start roslaunch: %s (is ROS sourced?)" % e.strerror) from e
            return {"ok": True, "command": " ".join(command), "pid": self.proc.pid, "log": log_path}

    def _stop(self) -> None:
        if self.proc and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        self.proc = None

    def stop(self) -> None:
        with self.lock:
            self._stop()

    def running(self) -> bool:
        return bool(self.proc and self.proc.poll() is None)


class GuiServer:
    def __init__(self, host: str, port: int, out_root: str, live: Any = None,
                 launch_env: Optional[Dict[str, str]] = None, launcher: Optional[Launcher] = None,
                 allowed_roots: Sequence[str] = (),
                 allowed_hosts: Sequence[str] = (), max_body: int = MAX_BODY,
                 read_timeout: float = READ_TIMEOUT, upload_quota_bytes: int = UPLOAD_QUOTA_BYTES,
                 upload_quota_files: int = UPLOAD_QUOTA_FILES,
                 clock: Callable[[], float] = time.monotonic):
        self.out_root = os.path.abspath(out_root)
        self.upload_dir = os.path.join(self.out_root, "uploads")
        self.upload_quota_bytes, self.upload_quota_files = int(upload_quota_bytes), int(upload_quota_files)
        if self.upload_quota_bytes < 0 or self.upload_quota_files < 0:
            raise ValueError("upload quotas must be >= 0 (bytes %d, files %d)"
                             % (self.upload_quota_bytes, self.upload_quota_files))
        # one upload at a time: each writes its own temporary file, and the quota is counted
        # with nothing half-written
        self.upload_lock = threading.Lock()
        self.clock = clock
        self.walk_entries, self.walk_depth, self.walk_seconds = WALK_ENTRIES, WALK_DEPTH, WALK_SECONDS
        self.live = live
        # what /api/launch started: {scenario, base, dir}; a page opened during the run loads it
        self.launched: Optional[Json] = None
        self.launcher = launcher or Launcher(launch_env)
        self.extra_roots = [os.path.abspath(os.path.expanduser(r)) for r in allowed_roots]
        self.roots = AllowedRoots([PACKAGE, self.out_root] + self.extra_roots)
        self.max_body, self.read_timeout = int(max_body), float(read_timeout)
        app = self

        class Handler(BaseHTTPRequestHandler):
            timeout = self.read_timeout          # socket timeout: headers and every body read
            server_version = "rosplan_multirobot-gui"

            def log_message(self, fmt: str, *args: Any) -> None:  # keep the node's console quiet
                pass

            def do_GET(self) -> None:  # noqa: N802  http.server's name
                app.handle(self, "GET")

            def do_POST(self) -> None:  # noqa: N802  http.server's name
                app.handle(self, "POST")

        self.httpd = ThreadingHTTPServer((host, port), Handler)
        self.httpd.daemon_threads = True
        self.policy = RequestPolicy(host_names(host, allowed_hosts), self.httpd.server_address[1])
        self._thread: Optional[threading.Thread] = None
        self._closed = False

    @property
    def url(self) -> str:
        host, port = self.httpd.server_address[:2]
        if isinstance(host, bytes):
            host = host.decode()
        if ":" in host:
            host = "[%s]" % host
        return "http://%s:%d/" % (host, port)

    @property
    def token(self) -> str:
        return self.policy.token

    def serve_forever(self) -> None:
        self.httpd.serve_forever(poll_interval=0.2)

    def start_background(self) -> threading.Thread:
        self._thread = threading.Thread(target=self.serve_forever, daemon=True, name="gui-http")
        self._thread.start()
        return self._thread

    def shutdown(self) -> None:
        """Stop what was launched and the server. Call it from any thread but the one running
        serve_forever (httpd.shutdown waits for that loop to end)."""
        if self._closed:
            return
        self._closed = True
        self.launcher.stop()
        if threading.current_thread() is self._thread:
            raise RuntimeError("GuiServer.shutdown called from its own serving thread")
        self.httpd.shutdown()
        self.httpd.server_close()

    # -- requests ---------------------------------------------------------------------------
    def routes(self) -> Dict[Tuple[str, str], Callable[[Json, Json], Json]]:
        return {("GET", "/api/catalog"): self.catalog,
                ("GET", "/api/world"): self.get_world,
                ("GET", "/api/domain"): self.get_domain,
                ("GET", "/api/scenario"): self.get_scenario,
                ("GET", "/api/live"): self.live_view,
                ("POST", "/api/validate"): self.validate,
                ("POST", "/api/generate"): self.generate,
                ("POST", "/api/launch"): self.launch,
                ("POST", "/api/stop"): self.stop,
                ("POST", "/api/upload"): self.upload}

    def handle(self, request: BaseHTTPRequestHandler, method: str) -> None:
        try:
            url = urlparse(request.path)
            self.policy.check_host(request.headers.get("Host"))
            self.policy.check_origin(request.headers.get("Origin"),
                                     request.headers.get("Sec-Fetch-Site"))
            if method == "GET" and not url.path.startswith("/api/"):
                return self._static(request, url.path, url.query)
            routes = self.routes()
            route = routes.get((method, url.path))
            if route is None:
                if any(path == url.path for _, path in routes):
                    raise _bad(ErrorKind.METHOD, "%s is not allowed on %s" % (method, url.path),
                               HTTPStatus.METHOD_NOT_ALLOWED)
                raise _bad(ErrorKind.NO_ENDPOINT, "no such endpoint %s" % url.path,
                           HTTPStatus.NOT_FOUND)
            body: Json = {}
            if method == "POST":
                self.policy.check_token(request.headers.get("X-GUI-Token"))
                body = self._body(request)
            query = {k: v[0] for k, v in parse_qs(url.query).items()}
            self._json(request, route(query, body))
        except HttpError as e:
            self._error(request, e)
        except Exception as e:  # a defect of ours: answer 500, log the traceback, keep serving
            log.exception("scenario GUI: %s %s failed", method, request.path)
            self._error(request, HttpError(HTTPStatus.INTERNAL_SERVER_ERROR, ErrorKind.INTERNAL,
                                           "internal error: %s: %s" % (type(e).__name__, e)))

    def _body(self, request: BaseHTTPRequestHandler) -> Json:
        ctype = (request.headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            raise _bad(ErrorKind.MEDIA_TYPE, "POST bodies must be application/json, got %r"
                       % (ctype or None), HTTPStatus.UNSUPPORTED_MEDIA_TYPE)
        if request.headers.get("Transfer-Encoding"):
            raise _bad(ErrorKind.LENGTH_REQUIRED, "chunked bodies are not accepted: send "
                       "Content-Length", HTTPStatus.LENGTH_REQUIRED)
        text = request.headers.get("Content-Length")
        if text is None:
            raise _bad(ErrorKind.LENGTH_REQUIRED, "POST without Content-Length",
                       HTTPStatus.LENGTH_REQUIRED)
        if not text.strip().isdigit():
            raise _bad(ErrorKind.BAD_FIELD, "Content-Length %r is not a byte count" % text)
        length = int(text)
        if length > self.max_body:
            request.close_connection = True
            raise _bad(ErrorKind.TOO_LARGE, "body of %d bytes exceeds the limit of %d bytes"
                       % (length, self.max_body), HTTPStatus.REQUEST_ENTITY_TOO_LARGE)
        raw = self._read(request, length)
        try:
            body = json.loads(raw.decode("utf-8")) if raw.strip() else {}
        except (UnicodeDecodeError, ValueError) as e:
            raise _bad(ErrorKind.BAD_JSON, "body is not JSON: %s" % e) from e
        except RecursionError as e:   # '[[[[...' a million deep fits in the body limit
            raise _bad(ErrorKind.BAD_JSON, "body is not usable JSON: nested too deep") from e
        if not isinstance(body, dict):
            raise _bad(ErrorKind.BODY_NOT_OBJECT, "body must be a JSON object, got a %s"
                       % type(body).__name__)
        return body

    def _read(self, request: BaseHTTPRequestHandler, length: int) -> bytes:
        """Exactly `length` bytes within read_timeout in all (a client that trickles its body
        cannot hold a thread longer)."""
        deadline = time.monotonic() + self.read_timeout
        chunks, left = [], length
        try:
            while left > 0:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise socket.timeout()
                request.connection.settimeout(remaining)
                chunk = request.rfile.read1(min(left, 65536))
                if not chunk:
                    raise _bad(ErrorKind.BAD_FIELD, "body ended after %d of %d bytes"
                               % (length - left, length))
                chunks.append(chunk)
                left -= len(chunk)
        except (socket.timeout, TimeoutError) as e:
            request.close_connection = True
            raise _bad(ErrorKind.TIMEOUT, "body not received within %.1f s (%d of %d bytes)"
                       % (self.read_timeout, length - left, length),
                       HTTPStatus.REQUEST_TIMEOUT) from e
        finally:
            request.connection.settimeout(self.read_timeout)
        return b"".join(chunks)

    # -- paths ------------------------------------------------------------------------------
    @staticmethod
    def _field(data: Json, name: str, what: str = "query parameter") -> str:
        value = data.get(name)
        if value is None or value == "":
            raise _bad(ErrorKind.MISSING_FIELD, "missing %s '%s'" % (what, name))
        if not isinstance(value, str):
            raise _bad(ErrorKind.BAD_FIELD, "%s '%s' must be a string, got %r"
                       % (what, name, value))
        return value

    def _base_dir(self, base: Optional[object]) -> str:
        """The folder relative paths of a scenario are read from: its file's, else the package."""
        if base in (None, ""):
            return PACKAGE
        if not isinstance(base, str):
            raise _bad(ErrorKind.BAD_FIELD, "'base' must be the path of the scenario file")
        return os.path.dirname(self.roots.check(self._package_path(base), "scenario file"))

    @staticmethod
    def _package_path(path: str) -> str:
        path = os.path.expanduser(path)
        return path if os.path.isabs(path) else os.path.join(PACKAGE, path)

    def _load_world(self, path: str, base_dir: str) -> Tuple[World, str]:
        check_path_text(path, "world file")
        real = self.roots.readable_file(resolve_path(os.path.expanduser(path), base_dir), "world file")
        try:
            return load_world(real), real
        except WorldError as e:
            if isinstance(e.__cause__, TextFileError):   # unreadable, not UTF-8, unsafe YAML
                raise text_error(e.__cause__, "world file") from e
            raise _bad(ErrorKind.INVALID_WORLD, str(e), HTTPStatus.UNPROCESSABLE_ENTITY) from e

    def _scenario(self, body: Json) -> Scenario:
        data = body.get("scenario")
        if not isinstance(data, dict):
            raise _bad(ErrorKind.MISSING_FIELD, "expected {\"scenario\": {...}}")
        base = body.get("base")
        base_dir = self._base_dir(base)
        # every file the scenario names must lie under the allowed roots before it is opened
        for key in ("world", "domain"):
            value = data.get(key)
            if isinstance(value, str) and value:
                check_path_text(value, "%s file" % key)
                self.roots.readable_file(resolve_path(os.path.expanduser(value), base_dir),
                                         "%s file" % key)
        where = base if isinstance(base, str) and base else "scenario '%s'" % data.get("name", "?")
        try:
            return scenario_from_dict(data, where, base_dir)
        except ScenarioError as e:
            raise _bad(ErrorKind.INVALID_SCENARIO, str(e), HTTPStatus.UNPROCESSABLE_ENTITY) from e
        except WorldError as e:
            raise _bad(ErrorKind.INVALID_WORLD, str(e), HTTPStatus.UNPROCESSABLE_ENTITY) from e

    # -- endpoints --------------------------------------------------------------------------
    def catalog(self, query: Json, body: Json) -> Json:
        """The package's worlds, scenarios and domains (paths relative to it), then those found
        under each other allowed root and the uploads (absolute paths); `real` maps every listed
        path to its real path, so a page matches a scenario's relative `world:` or `domain:` to
        its entry."""
        def rel(pattern: str) -> List[str]:
            return sorted(os.path.relpath(p, PACKAGE)
                          for p in glob.glob(os.path.join(PACKAGE, pattern)))
        listed = {"world": rel("worlds/*.yaml"), "scenario": rel("scenarios/*.yaml"),
                  "domain": rel("domains/*/domain.pddl")}
        for path in rel("docs/examples/*/*.yaml") + rel("docs/examples/*/*.pddl"):
            kind = self._classify(os.path.join(PACKAGE, path))    # the shipped examples
            if kind:
                listed[kind].append(path)
        truncated = []
        for root in self.extra_roots + [self.upload_dir]:
            files, complete = self._yaml_files(root)
            for kind, path in files:
                listed[kind].append(path)
            if not complete:
                truncated.append(root)
        real = {p: os.path.realpath(self._package_path(p)) for paths in listed.values() for p in paths}
        return {"ok": True, "worlds": listed["world"], "scenarios": listed["scenario"],
                "domains": listed["domain"], "real": real, "truncated": truncated,
                "roots": list(self.roots.roots), "default_domain": DEFAULT_DOMAIN,
                "launch_args": [a.spec() for a in LAUNCH_ARGS.values()],
                "colours": list(ROBOT_COLOURS)}

    def _yaml_files(self, root: str) -> Tuple[List[Tuple[str, str]], bool]:
        """(kind, path) of the world and scenario files (.yaml) and PDDL domains (.pddl) under
        root, and whether the listing is complete. The walk is breadth-first and bounded (walk_entries directory entries,
        walk_depth folders down, walk_seconds, CATALOG_LIMIT files); a symbolic link is
        followed only when its target lies inside the allowed roots, and each real folder is
        walked once (a link to / or back to a parent folder cannot make it endless)."""
        deadline = self.clock() + self.walk_seconds
        paths: List[str] = []
        complete = self._walk(root, paths, deadline)
        found: List[Tuple[str, str]] = []
        for path in sorted(paths):
            if self.clock() > deadline:
                return found, False
            kind = self._classify(path)
            if kind:
                found.append((kind, path))
        return found, complete

    @staticmethod
    def _classify(path: str) -> Optional[str]:
        """'world', 'scenario' or 'domain' for a file of that kind (read at most CLASSIFY_BYTES),
        None for any other file or one that cannot be read."""
        try:
            if path.endswith(".pddl"):
                head = read_bytes(path, CLASSIFY_BYTES, "PDDL file")
                return "domain" if _DOMAIN_HEAD.search(head) else None
            text = read_bytes(path, CLASSIFY_BYTES, "YAML file").decode("utf-8")
            return yaml_kind(load_yaml(text, path))
        except (TextFileError, UnicodeDecodeError):
            return None

    def _walk(self, root: str, paths: List[str], deadline: float) -> bool:
        real_root = os.path.realpath(root)
        if not os.path.isdir(real_root) or not self.roots.contains(real_root):
            return True
        queue = deque([(root, real_root, 0)])
        seen = set()
        entries, complete = 0, True
        while queue:
            shown, real, depth = queue.popleft()
            if real in seen:
                continue
            seen.add(real)
            try:
                listing = os.scandir(real)
            except OSError:
                continue
            with listing:
                for entry in listing:
                    entries += 1
                    if (entries > self.walk_entries or len(paths) >= CATALOG_LIMIT
                            or self.clock() > deadline):
                        return False
                    path = os.path.join(shown, entry.name)
                    try:
                        if entry.is_symlink():
                            target = os.path.realpath(entry.path)
                            if not self.roots.contains(target):
                                continue          # never leave the allowed roots
                        else:
                            target = entry.path
                        if entry.is_dir() and not entry.name.startswith("."):
                            if depth >= self.walk_depth:
                                complete = False      # a folder too deep: listed as cut short
                            else:
                                queue.append((path, target, depth + 1))
                        elif entry.name.endswith((".yaml", ".pddl")) and entry.is_file():
                            paths.append(path)
                    except OSError:
                        continue
        return complete

    def get_world(self, query: Json, body: Json) -> Json:
        path = self._field(query, "path")
        world, real = self._load_world(path, self._base_dir(query.get("base")))
        data = world_json(world, path)
        data.update(ok=True, real_path=real)
        return data

    def get_domain(self, query: Json, body: Json) -> Json:
        """A domain (path P relative to scenario S's folder, then the package) for the editor:
        its name, its operators and, for each of its types, the operators a robot of that type
        runs when the scenario lists no capabilities (validation.py's default). The robot key
        is `robot_key`, else the one the vocabulary reads from the domain for robots of `types`
        (comma-separated; default: the vocabulary's robot type), else the default key."""
        path = self._field(query, "path")
        check_path_text(path, "domain file")
        base_dir = self._base_dir(query.get("base"))
        real = self.roots.readable_file(resolve_path(os.path.expanduser(path), base_dir),
                                        "domain file")
        try:
            domain = load_domain(real)
        except (PddlError, TextFileError) as e:
            raise _bad(ErrorKind.INVALID_DOMAIN, "domain file %s: %s" % (path, e),
                       HTTPStatus.UNPROCESSABLE_ENTITY) from e
        types = [t for t in (query.get("types") or "").split(",") if t in domain.types]
        given = {"robot_key": query["robot_key"]} if query.get("robot_key") else {}
        try:
            vocab = resolve(domain, given, types or [DEFAULT_VOCABULARY.robot_type], doors=False)
            key, robot_type = vocab.robot_key, vocab.robot_type
        except VocabularyError:     # the editor still lists the operators; validate names the fix
            key = (query.get("robot_key") or DEFAULT_VOCABULARY.robot_key).lstrip("?")
            robot_type = DEFAULT_VOCABULARY.robot_type
        by_type = {t: operators_for_robot(domain, t, key)
                   for t in sorted(domain.types) if t != "object"}
        return {"ok": True, "name": domain.name, "path": path, "real_path": real,
                "operators": list(domain.actions), "robot_key": key, "robot_type": robot_type,
                "by_type": by_type}

    def get_scenario(self, query: Json, body: Json) -> Json:
        path = self._field(query, "path")
        real = self.roots.readable_file(self._package_path(path), "scenario file")
        data = read_yaml(real, "scenario file")
        kind = yaml_kind(data)
        if kind == "world":
            raise HttpError(HTTPStatus.UNPROCESSABLE_ENTITY, ErrorKind.WRONG_KIND,
                            "%s is a world file, not a scenario" % path, {"found": "world"})
        if kind != "scenario":
            raise _bad(ErrorKind.INVALID_SCENARIO, "%s is not a scenario file (a mapping with "
                       "keys world and robots); got %s" % (path, type(data).__name__),
                       HTTPStatus.UNPROCESSABLE_ENTITY)
        return {"ok": True, "scenario": data, "path": real}

    def validate(self, query: Json, body: Json) -> Json:
        s = self._scenario(body)
        return {"ok": True, "summary": "%d robots, %d waypoints, %d doors"
                % (len(s.robots), len(s.world.waypoints), len(s.world.doors))}

    def _generate(self, body: Json) -> Tuple[Scenario, Json]:
        scenario = self._scenario(body)
        if scenario.name.lower() in RESERVED_NAMES:
            raise _bad(ErrorKind.RESERVED_NAME, "scenario name '%s' is reserved: OUT/%s/ is the "
                       "server's own folder (reserved: %s); rename the scenario"
                       % (scenario.name, scenario.name, ", ".join(sorted(RESERVED_NAMES))),
                       HTTPStatus.UNPROCESSABLE_ENTITY)
        out_dir = os.path.join(self.out_root, scenario.name)
        files = generate(scenario, out_dir)
        texts = {}
        for kind, path in files.items():
            with open(path) as f:
                texts[kind] = f.read()
        return scenario, {"ok": True, "dir": out_dir, "files": files, "texts": texts}

    def generate(self, query: Json, body: Json) -> Json:
        return self._generate(body)[1]

    def launch(self, query: Json, body: Json) -> Json:
        try:
            args = check_launch_args(body.get("args") or {}, "args")
        except LaunchArgError as e:
            raise _bad(ErrorKind.BAD_LAUNCH_ARG, str(e)) from e
        scenario, result = self._generate(body)
        argv = ["%s:=%s" % (name, launch_text(value)) for name, value in args.items()]
        started = self.launcher.start(result["files"]["launch"], argv,
                                      os.path.join(result["dir"], "roslaunch.log"))
        if started.get("ok"):
            self.launched = {"scenario": body["scenario"], "base": body.get("base") or "",
                             "dir": result["dir"]}
            if self.live is not None:
                self.live.start(scenario)
        started["dir"] = result["dir"]
        return started

    def stop(self, query: Json, body: Json) -> Json:
        self.launcher.stop()
        self.launched = None
        return {"ok": True}

    def upload(self, query: Json, body: Json) -> Json:
        name = os.path.basename(self._field(body, "name", "field"))
        if not _UPLOAD_NAME.fullmatch(name):   # (match would take "x.yaml\n")
            raise _bad(ErrorKind.BAD_FIELD, "upload name %r: expected a .yaml file name of "
                       "letters, digits, '_', '-' and '.'" % name)
        text = body.get("text")
        if not isinstance(text, str):
            raise _bad(ErrorKind.MISSING_FIELD, "missing field 'text' (the file's content)")
        try:
            data = text.encode("utf-8")
        except UnicodeEncodeError as e:   # a lone surrogate, which JSON can carry
            raise _bad(ErrorKind.NOT_UTF8, "upload %s: the text is not valid Unicode (%s)"
                       % (name, e.reason), HTTPStatus.UNPROCESSABLE_ENTITY) from e
        try:
            kind = yaml_kind(load_yaml(text, name))
        except TextFileError as e:
            raise text_error(e, "upload") from e
        if kind is None:
            raise _bad(ErrorKind.INVALID_SCENARIO, "upload %s is neither a world (key grid) nor "
                       "a scenario (keys world, robots)" % name, HTTPStatus.UNPROCESSABLE_ENTITY)
        path = os.path.join(self.upload_dir, name)
        with self.upload_lock:
            try:
                os.makedirs(self.upload_dir, exist_ok=True)
                self._check_quota(name, len(data))
                self._store(path, data)
            except OSError as e:
                if e.errno in (errno.ENOSPC, errno.EDQUOT):
                    raise _bad(ErrorKind.UPLOAD_QUOTA, "upload %s: no space left for it (%s)"
                               % (name, e.strerror), HTTPStatus.REQUEST_ENTITY_TOO_LARGE) from e
                raise _bad(ErrorKind.UPLOAD_FAILED, "upload %s cannot be stored in %s: %s"
                           % (name, self.upload_dir, e.strerror), HTTPStatus.CONFLICT) from e
        return {"ok": True, "path": path, "kind": kind}

    def _check_quota(self, name: str, size: int) -> None:
        """HttpError 413 (upload_quota) when storing `size` bytes as `name` would take the
        uploads folder past its quota of bytes or files (a file replaced gives its room back)."""
        used, count, old = 0, 0, None
        with os.scandir(self.upload_dir) as listing:
            for entry in listing:
                try:
                    info = entry.stat(follow_symlinks=False)
                except OSError:
                    continue
                used += info.st_size
                if not entry.name.startswith("."):   # '.NAME.*.part': a write cut short
                    count += 1
                if entry.name == name:
                    old = info.st_size
        after_bytes = used - (old or 0) + size
        after_files = count + (old is None)
        if after_bytes > self.upload_quota_bytes or after_files > self.upload_quota_files:
            raise _bad(ErrorKind.UPLOAD_QUOTA, "upload %s (%d bytes) refused: the uploads folder "
                       "would hold %d files and %d bytes, past its quota of %d files and %d bytes "
                       "(remove uploads or raise the quota)"
                       % (name, size, after_files, after_bytes, self.upload_quota_files,
                          self.upload_quota_bytes), HTTPStatus.REQUEST_ENTITY_TOO_LARGE)

    def _store(self, path: str, data: bytes) -> None:
        """data as the file at path, all or nothing: written to a temporary file of its own in
        the same folder, then renamed over path."""
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path),
                                   prefix=".%s." % os.path.basename(path), suffix=".part")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise

    def live_view(self, query: Json, body: Json) -> Json:
        """The live data, whether roslaunch still runs, and the launched scenario (None before a
        launch and after a stop)."""
        snap = self.live.snapshot() if self.live is not None else None
        return {"ok": True, "available": snap is not None, "running": self.launcher.running(),
                "live": snap, "launched": self.launched}

    # -- answers ----------------------------------------------------------------------------
    def initial(self, query: Json) -> Json:
        """What the page draws before its first paint: the catalog and the world (and scenario)
        to open, ?scenario=P or ?world=P or the default world; a failure is reported, not
        raised, and the default world opened instead."""
        data: Json = {"catalog": self.catalog({}, {})}
        live = self.live_view({}, {})
        if live["launched"] and (live["running"] or live["available"]):
            # a page opened or reloaded during a run follows that run: its scenario, its world
            data["live"] = live
            try:
                launched = live["launched"]
                data["world"] = self.get_world({"path": launched["scenario"].get("world", ""),
                                                "base": launched["base"]}, {})
                data["running_scenario"] = launched
                return data
            except HttpError as e:
                data["error"] = "the running scenario's world: %s" % e.message
        try:
            if query.get("scenario"):
                sc = self.get_scenario({"path": query["scenario"]}, {})
                data["scenario"], data["source"] = sc, query["scenario"]
                data["world"] = self.get_world({"path": sc["scenario"].get("world", ""),
                                                "base": sc["path"]}, {})
                return data
            if query.get("world"):
                data["world"] = self.get_world({"path": query["world"]}, {})
                return data
        except HttpError as e:
            data["error"] = e.message
        data["world"] = self.get_world({"path": DEFAULT_WORLD}, {})
        return data

    def _static(self, request: BaseHTTPRequestHandler, path: str, query: str = "") -> None:
        name = "index.html" if path in ("", "/") else path.lstrip("/")
        full = os.path.realpath(os.path.join(STATIC_DIR, name))
        if not full.startswith(STATIC_DIR + os.sep) or not os.path.isfile(full):
            raise _bad(ErrorKind.NOT_FOUND, "no such page %s" % path, HTTPStatus.NOT_FOUND)
        with open(full, "rb") as f:
            data = f.read()
        if full.endswith(".html"):   # the page carries this run's token for its POSTs
            data = data.replace(TOKEN_PLACEHOLDER.encode(), self.policy.token.encode())
            initial = json.dumps(self.initial({k: v[0] for k, v in parse_qs(query).items()}))
            data = data.replace(INITIAL_PLACEHOLDER.encode(),
                                initial.replace("</", "<\\/").encode("utf-8"))
        self._send(request, HTTPStatus.OK,
                   mimetypes.guess_type(full)[0] or "application/octet-stream", data)

    def _json(self, request: BaseHTTPRequestHandler, data: Json,
              status: HTTPStatus = HTTPStatus.OK) -> None:
        self._send(request, status, "application/json", json.dumps(data).encode("utf-8"))

    def _error(self, request: BaseHTTPRequestHandler, e: HttpError) -> None:
        try:
            body = dict(e.extra)
            body.update(ok=False, kind=e.kind.value, error=e.message)
            self._json(request, body, e.status)
        except OSError:
            pass  # the client has gone: nothing to answer

    @staticmethod
    def _send(request: BaseHTTPRequestHandler, status: HTTPStatus, ctype: str, data: bytes) -> None:
        request.send_response(int(status))
        request.send_header("Content-Type", ctype)
        request.send_header("Content-Length", str(len(data)))
        for name, value in SECURITY_HEADERS:
            request.send_header(name, value)
        if request.close_connection:
            request.send_header("Connection", "close")
        request.end_headers()
        request.wfile.write(data)
