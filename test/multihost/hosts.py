"""Virtual hosts for multi-host tests: one Linux network namespace per host, each joined by a veth
pair to a bridge that lives in a namespace of its own (the switch). Addresses exist only inside
those namespaces, so nothing of a run is reachable from the machine's own network, and two runs
at once (their own namespaces, bridge and interface names) never see each other.

Namespace names are ``rmr-mh-<pid>-<tag>-<host>``: the pid of the process that made them, so a
later run can tell the leftovers of a killed run (its pid is gone) from a run still going.
Needs root (``ip netns``); every command has a deadline."""
import os
import re
import secrets
import signal
import subprocess
import time
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

PREFIX = "rmr-mh-"
_NAME = re.compile(r"^rmr-mh-(\d+)-([0-9a-f]{4})-([a-z0-9]+)$")
_MARK = "test_multihost"      # what a live owner's command line contains
_PR_SET_PDEATHSIG = 1


class NetworkError(RuntimeError):
    """An ip command failed: which one, and what it printed."""


@dataclass
class Host:
    """One virtual host: its role name, namespace, interface and address."""
    name: str
    netns: str
    dev: str            # the host's end of its veth pair (inside netns)
    port: str           # the switch's end (inside the switch namespace)
    address: str


def ip(*args: str, timeout: float = 10.0) -> str:
    """Run ``ip args``; raise NetworkError with its output when it fails."""
    try:
        done = subprocess.run(("ip",) + args, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        raise NetworkError("ip %s: no answer in %.0f s" % (" ".join(args), timeout)) from e
    if done.returncode != 0:
        raise NetworkError("ip %s: exit %d: %s" % (" ".join(args), done.returncode,
                                                   done.stderr.strip()))
    return done.stdout


def namespaces() -> List[str]:
    """Names of every network namespace (``ip netns list``)."""
    return [line.split()[0] for line in ip("netns", "list").splitlines() if line.strip()]


def namespace_pids(netns: str) -> List[int]:
    try:
        return [int(p) for p in ip("netns", "pids", netns).split()]
    except NetworkError:
        return []


def _owner_alive(pid: int) -> bool:
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            return _MARK.encode() in f.read()
    except OSError:
        return False


def _kill_namespace(netns: str) -> None:
    """SIGKILL every process in netns, then delete it (a namespace goes once its last process
    is gone; its veth ends go with it)."""
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline:
        pids = namespace_pids(netns)
        if not pids:
            break
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.1)
    try:
        ip("netns", "delete", netns)
    except NetworkError:
        if netns in namespaces():
            raise


def remove_leftovers() -> List[str]:
    """Delete the namespaces (and kill the processes) of earlier runs whose process is gone,
    e.g. killed by a timeout before it could clean up. Runs still going are left alone."""
    removed = []
    for name in namespaces():
        m = _NAME.match(name)
        if m and not _owner_alive(int(m.group(1))):
            _kill_namespace(name)
            removed.append(name)
    return removed


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM when the test process dies, however it dies."""
    import ctypes
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


class VirtualNetwork:
    """A switch and hosts ``names`` on 10.<net>.0.0/24: the first host gets .1, the others .11,
    .12, ... Use as a context manager: leaving it (an exception, SIGINT, SIGTERM turned into
    SystemExit) kills every process started in its namespaces and deletes them."""

    def __init__(self, names: Sequence[str], net: int = 18):
        self.tag = secrets.token_hex(2)
        self.base = "%s%d-%s-" % (PREFIX, os.getpid(), self.tag)
        self.switch = self.base + "switch"
        self.bridge = "b" + self.tag
        self.hosts: Dict[str, Host] = {}
        for i, name in enumerate(names):
            if not re.match(r"^[a-z0-9]+$", name):
                raise ValueError("host name %r: lower-case letters and digits only" % name)
            addr = "10.%d.0.%d" % (net, 1 if i == 0 else 10 + i)
            self.hosts[name] = Host(name, self.base + name, "e%s%d" % (self.tag, i),
                                    "p%s%d" % (self.tag, i), addr)
        self.procs: List[subprocess.Popen] = []
        self.created: List[str] = []

    # ------------------------------------------------------------------ life cycle
    def __enter__(self) -> "VirtualNetwork":
        try:
            self.create()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def create(self) -> None:
        ip("netns", "add", self.switch)
        self.created.append(self.switch)
        ip("-n", self.switch, "link", "add", self.bridge, "type", "bridge")
        ip("-n", self.switch, "link", "set", self.bridge, "up")
        for h in self.hosts.values():
            ip("netns", "add", h.netns)
            self.created.append(h.netns)
            ip("-n", h.netns, "link", "set", "lo", "up")
            ip("-n", self.switch, "link", "add", h.port, "type", "veth", "peer", "name", h.dev,
               "netns", h.netns)
            ip("-n", self.switch, "link", "set", h.port, "master", self.bridge)
            ip("-n", self.switch, "link", "set", h.port, "up")
            ip("-n", h.netns, "addr", "add", h.address + "/24", "dev", h.dev)
            ip("-n", h.netns, "link", "set", h.dev, "up")

    def close(self) -> None:
        """Stop every process (SIGINT, then SIGKILL after 5 s), delete every namespace."""
        for p in self.procs:
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGINT)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + 5.0
        for p in self.procs:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
        for name in reversed(self.created):
            _kill_namespace(name)
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait(timeout=5.0)
        self.created = []

    # ------------------------------------------------------------------ use
    def spawn(self, host: str, argv: Sequence[str], env: Dict[str, str],
              log_path: str) -> subprocess.Popen:
        """Start argv on host, output to log_path. The process gets its own process group and
        dies with this one."""
        h = self.hosts[host]
        log = open(log_path, "ab")
        try:
            p = subprocess.Popen(("ip", "netns", "exec", h.netns) + tuple(argv), env=env,
                                 stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                 start_new_session=True, preexec_fn=_die_with_parent)
        finally:
            log.close()
        self.procs.append(p)
        return p

    def set_link(self, host: str, up: bool) -> None:
        """Plug (up) or pull (down) host's cable: its own interface, in its namespace."""
        h = self.hosts[host]
        ip("-n", h.netns, "link", "set", h.dev, "up" if up else "down")

    def address(self, host: str) -> str:
        return self.hosts[host].address

    def exists(self) -> Optional[List[str]]:
        """The namespaces of this network still present (for tests of the clean-up)."""
        present = set(namespaces())
        return [n for n in [self.switch] + [h.netns for h in self.hosts.values()] if n in present]
