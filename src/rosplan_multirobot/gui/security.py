"""What the scenario GUI's server accepts: files under its allowed roots, requests addressed to
one of its own host names, state-changing requests from its own page (Origin and a per-run
token), and bounded request bodies.

Each refusal is an HttpError with an HTTP status and an ErrorKind, so callers (and tests) tell
the cases apart without reading message text.
"""
from __future__ import annotations

import hmac
import ipaddress
import os
import re
import secrets
import socket
from dataclasses import dataclass, field
from enum import Enum
from http import HTTPStatus
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple
from urllib.parse import urlparse

from rosplan_multirobot.planning.trust import split_roots
from rosplan_multirobot.textfile import clip_message, shown_path


class ErrorKind(Enum):
    """Why a request was refused (the `kind` of every error answer)."""
    NO_ENDPOINT = "no_endpoint"
    METHOD = "method_not_allowed"
    BAD_HOST = "bad_host"
    BAD_ORIGIN = "bad_origin"
    BAD_TOKEN = "bad_token"
    MEDIA_TYPE = "unsupported_media_type"
    LENGTH_REQUIRED = "length_required"
    TOO_LARGE = "body_too_large"
    TIMEOUT = "read_timeout"
    BAD_JSON = "bad_json"
    BODY_NOT_OBJECT = "body_not_object"
    MISSING_FIELD = "missing_field"
    BAD_FIELD = "bad_field"
    OUTSIDE_ROOTS = "outside_allowed_roots"
    NOT_FOUND = "file_not_found"
    NOT_A_FILE = "not_a_file"
    NOT_YAML = "not_yaml"
    INVALID_SCENARIO = "invalid_scenario"
    WRONG_KIND = "wrong_kind"            # a world where a scenario was asked for, or back
    INVALID_WORLD = "invalid_world"
    INVALID_DOMAIN = "invalid_domain"
    BAD_LAUNCH_ARG = "bad_launch_argument"
    LAUNCH_FAILED = "launch_failed"
    BAD_PATH = "bad_path"                # a NUL or control character, too long, not encodable
    UNSAFE_YAML = "unsafe_yaml"          # YAML aliases or nesting past safe_yaml.MAX_DEPTH
    NOT_UTF8 = "not_utf8"
    RESERVED_NAME = "reserved_name"      # a scenario named like one of the server's own folders
    UPLOAD_QUOTA = "upload_quota"
    UPLOAD_FAILED = "upload_failed"
    INTERNAL = "internal_error"


# Scenario names the GUI refuses: generated files go to OUT/<name>/, and these folders of OUT
# are the server's own (OUT/uploads/ holds the user's uploaded files).
RESERVED_NAMES = frozenset({"uploads"})
MAX_PATH = 4096                          # characters of a path in a request (Linux PATH_MAX)
_BAD_PATH_CHARS = re.compile(r"[\x00-\x1f\x7f]")


def check_path_text(path: str, what: str = "path") -> str:
    """path, when it can name a file at all; HttpError 400 (bad_path) for a NUL byte or another
    control character, a path longer than MAX_PATH, or one the file system cannot encode."""
    bad = _BAD_PATH_CHARS.search(path)
    if bad:
        raise HttpError(HTTPStatus.BAD_REQUEST, ErrorKind.BAD_PATH,
                        "%s %s holds the control character \\x%02x at position %d"
                        % (what, shown_path(path), ord(bad.group()), bad.start()))
    if len(path) > MAX_PATH:
        raise HttpError(HTTPStatus.BAD_REQUEST, ErrorKind.BAD_PATH, "%s of %d characters: at most "
                        "%d" % (what, len(path), MAX_PATH))
    try:
        os.fsencode(path)
    except UnicodeEncodeError as e:     # a lone surrogate, which JSON and %-escapes can carry
        raise HttpError(HTTPStatus.BAD_REQUEST, ErrorKind.BAD_PATH, "%s %s cannot be a file name: "
                        "%s" % (what, shown_path(path), e.reason)) from e
    return path


class HttpError(Exception):
    """An answer other than 200: status, kind and a message naming what was refused."""

    def __init__(self, status: HTTPStatus, kind: ErrorKind, message: str,
                 extra: Optional[Dict[str, Any]] = None):
        message = clip_message(message, 2000)   # the text may repeat input of any size
        super().__init__(message)
        self.status, self.kind, self.message = status, kind, message
        self.extra = dict(extra or {})


def _real(path: str) -> str:
    return os.path.realpath(os.path.abspath(os.path.expanduser(path)))


@dataclass
class AllowedRoots:
    """Directories whose files the GUI may read: a path is allowed when its real path (symbolic
    links resolved) lies inside one of them."""
    roots: List[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.roots = list(dict.fromkeys(_real(r) for r in self.roots))

    def add(self, root: str) -> None:
        real = _real(root)
        if real not in self.roots:
            self.roots.append(real)

    def contains(self, path: str) -> bool:
        real = _real(path)
        return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in self.roots)

    def check(self, path: str, what: str = "path") -> str:
        """The real path of `path`; HttpError 400 for a path that cannot name a file
        (check_path_text), 403 when it lies outside every root."""
        real = _real(check_path_text(path, what))
        if not self.contains(real):
            raise HttpError(HTTPStatus.FORBIDDEN, ErrorKind.OUTSIDE_ROOTS,
                            "%s %s is outside the GUI's allowed roots (%s); start the GUI with "
                            "--allow DIR (or ~allowed_roots) to open files there"
                            % (what, shown_path(path), ", ".join(self.roots)))
        return real

    def readable_file(self, path: str, what: str = "file") -> str:
        """check() plus: exists (404) and is a regular file (400)."""
        real = self.check(path, what)
        if not os.path.exists(real):
            raise HttpError(HTTPStatus.NOT_FOUND, ErrorKind.NOT_FOUND, "no such %s: %s" % (what, path))
        if not os.path.isfile(real):
            raise HttpError(HTTPStatus.BAD_REQUEST, ErrorKind.NOT_A_FILE,
                            "%s %s is not a regular file" % (what, path))
        return real


parse_roots = split_roots   # the GUI's --allow / ~allowed_roots use the planners' rule


def _is_wildcard(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_unspecified
    except ValueError:
        return False


def host_names(bind_host: str, extra: Iterable[str] = ()) -> Tuple[str, ...]:
    """Host names the server answers to: loopback names, the bound address, this machine's name
    when bound to every interface, and any the user adds."""
    names = {"127.0.0.1", "localhost", "::1"}
    if not _is_wildcard(bind_host):
        names.add(bind_host)
    else:
        names.update({socket.gethostname(), socket.getfqdn()})
    names.update(extra)
    return tuple(sorted(n.lower().strip("[]") for n in names if n))


def split_host(value: str) -> Tuple[str, Optional[int]]:
    """('host', port) of a Host header or URL netloc; port None when absent, -1 when invalid."""
    value = value.strip().lower()
    if value.startswith("["):                    # [::1]:8085
        host, _, rest = value[1:].partition("]")
        port_text = rest[1:] if rest.startswith(":") else ""
    elif value.count(":") == 1:
        host, _, port_text = value.partition(":")
    else:
        host, port_text = value, ""
    if not port_text:
        return host, None
    return host, int(port_text) if port_text.isdigit() else -1


@dataclass
class RequestPolicy:
    """Host, Origin and token rules of one server run."""
    hosts: Sequence[str]
    port: int
    token: str = field(default_factory=lambda: secrets.token_urlsafe(24))

    def _own(self, host: str, port: Optional[int], default_port: int) -> bool:
        return host in self.hosts and (port if port is not None else default_port) == self.port

    def check_host(self, header: Optional[str]) -> None:
        """A DNS-rebinding page reaches us under its own domain name: refuse any Host that is
        not one of ours."""
        if not header:
            raise HttpError(HTTPStatus.BAD_REQUEST, ErrorKind.BAD_HOST, "missing Host header")
        host, port = split_host(header)
        if not self._own(host, port, 80):
            raise HttpError(HTTPStatus.FORBIDDEN, ErrorKind.BAD_HOST,
                            "Host %r is not this server (answers to %s on port %d)"
                            % (header, ", ".join(self.hosts), self.port))

    def check_origin(self, origin: Optional[str], fetch_site: Optional[str]) -> None:
        """Requests from another site's page carry its Origin (or Sec-Fetch-Site cross-site)."""
        if fetch_site and fetch_site.lower() == "cross-site":
            raise HttpError(HTTPStatus.FORBIDDEN, ErrorKind.BAD_ORIGIN,
                            "cross-site request refused (Sec-Fetch-Site: cross-site)")
        if origin is None:
            return                                  # not sent by a browser page (curl, scripts)
        parsed = urlparse(origin)
        if parsed.scheme != "http" or not parsed.netloc:
            raise HttpError(HTTPStatus.FORBIDDEN, ErrorKind.BAD_ORIGIN,
                            "Origin %r is not this server's page" % origin)
        host, port = split_host(parsed.netloc)
        if not self._own(host, port, 80):
            raise HttpError(HTTPStatus.FORBIDDEN, ErrorKind.BAD_ORIGIN,
                            "Origin %r is not this server's page" % origin)

    def check_token(self, value: Optional[str]) -> None:
        if not value or not hmac.compare_digest(value.encode("utf-8", "replace"),
                                                self.token.encode()):
            raise HttpError(HTTPStatus.FORBIDDEN, ErrorKind.BAD_TOKEN,
                            "missing or wrong X-GUI-Token header (state-changing requests need "
                            "the token of this server run, given in its page)")
