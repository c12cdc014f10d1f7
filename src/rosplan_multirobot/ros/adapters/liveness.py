"""Is a ROS node still there? A bounded check, and a background watch over a set of nodes.

A node is alive when the master knows it and its XML-RPC server answers getPid within the ping
timeout. It is dead when the master no longer knows it (it shut down) or its host refuses the
connection (the process is gone: a node killed with SIGKILL stays registered at the master, so
only this finds it). A ping that times out or finds no route is only unreachable: a network cut
between hosts heals, and the node's action goes on when it does, so that is never taken for
death. Times are wall seconds: a dead node is dead whatever the simulator's clock does.
"""
import concurrent.futures
import http.client
import socket
import threading
import time
import xmlrpc.client
from enum import Enum
from typing import Any, Callable, Dict, Iterable, Optional, Tuple, TypeVar

import rosgraph
import rospy


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout: float):
        super().__init__()
        self.timeout = timeout

    def make_connection(self, host: Any) -> http.client.HTTPConnection:
        connection = super().make_connection(host)
        connection.timeout = self.timeout
        return connection


class NodeState(Enum):
    ALIVE = "alive"
    DEAD = "dead"                  # unknown to the master, or its port refuses connections
    UNREACHABLE = "unreachable"    # no answer in time, no route: it may come back


def ping(node: str, timeout: float = 1.0) -> Tuple[NodeState, str]:
    """The node's state, asked within timeout seconds, and why when it is not alive."""
    try:
        uri = rosgraph.Master(rospy.get_name()).lookupNode(node)
    except rosgraph.MasterError as e:
        return NodeState.DEAD, "unknown to the master (%s)" % e
    except (OSError, socket.error) as e:
        return NodeState.UNREACHABLE, "the master cannot be asked (%s)" % e
    try:
        proxy = xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport(timeout))
        answer: Any = proxy.getPid(rospy.get_name())
        code = answer[0]
    except (ConnectionRefusedError, ConnectionResetError) as e:
        return NodeState.DEAD, "%s refuses connections (%s)" % (uri, e)
    except (OSError, socket.error, xmlrpc.client.Error) as e:
        return NodeState.UNREACHABLE, "no answer at %s (%s)" % (uri, e)
    if code != 1:
        return NodeState.UNREACHABLE, "getPid answered code %s" % code
    return NodeState.ALIVE, ""


class NodeWatch:
    """Pings the watched nodes every `period` s from a daemon thread; a node found dead by every
    ping for `timeout` s (two at least) is reported dead with the last reason (an unreachable one
    is not: it restarts the count)."""

    def __init__(self, period: float = 1.0, timeout: float = 3.0, ping_timeout: float = 1.0):
        self.period, self.timeout, self.ping_timeout = period, timeout, ping_timeout
        self._lock = threading.Lock()
        self._nodes: Dict[str, Tuple[float, str, int]] = {}   # name -> (first failure, why, fails)
        self._thread = threading.Thread(target=self._run, daemon=True, name="node-watch")
        self._thread.start()

    def watch(self, names: Iterable[str]) -> None:
        """Watch exactly these nodes from now on (a node no longer listed is forgotten)."""
        names = set(names)
        with self._lock:
            self._nodes = {n: self._nodes.get(n, (0.0, "", 0)) for n in names}

    def dead(self) -> Dict[str, str]:
        now = time.monotonic()
        with self._lock:
            return {n: why for n, (first, why, fails) in self._nodes.items()
                    if fails >= 2 and now - first >= self.timeout}

    def _run(self) -> None:
        while not rospy.is_shutdown():
            with self._lock:
                names = sorted(self._nodes)
            for name in names:
                state, why = ping(name, self.ping_timeout)
                now = time.monotonic()
                with self._lock:
                    if name not in self._nodes:
                        continue
                    first, _, fails = self._nodes[name]
                    dead = state == NodeState.DEAD
                    self._nodes[name] = (first if fails else now, why, fails + 1) if dead \
                        else (0.0, "", 0)
            time.sleep(self.period)


R = TypeVar("R")
_CALLS = concurrent.futures.ThreadPoolExecutor(max_workers=4, thread_name_prefix="bounded-call")


def bounded_call(proxy: Callable[..., R], timeout: float, *args: Any,
                 executor: Optional[concurrent.futures.Executor] = None) -> R:
    """proxy(*args), or rospy.ServiceException when it has not answered within timeout wall
    seconds (rospy's service calls have no deadline: a stopped node would block forever; the
    call left behind finishes or fails on its own thread). The call runs on `executor`'s threads
    (default: four shared by the process)."""
    future = (executor or _CALLS).submit(proxy, *args)
    try:
        return future.result(timeout)
    except concurrent.futures.TimeoutError:
        raise rospy.ServiceException("%s: no answer within %.1f s"
                                     % (getattr(proxy, "resolved_name", "service"), timeout)) from None
