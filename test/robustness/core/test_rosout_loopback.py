"""rosout (a roscpp program of Debian's, started by roscore and roslaunch) listens on the
loopback only when ROS_HOSTNAME names it: tools/build.sh writes a roscore.xml (ROS_ETC_DIR, set by
tools/env.sh) that starts it with the package's bind shim. rostest starts no rosout, so this runs
a roscore of its own on a free port."""
import os
import socket
import subprocess
import sys
import time
import xmlrpc.client

import pytest
import rosgraph

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "rostest"))
from test_bind_loopback import LOOPBACK, listening  # noqa: E402


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def rosout_sockets(etc_dir: str):
    port = free_port()
    env = dict(os.environ, ROS_ETC_DIR=etc_dir, ROS_HOSTNAME="127.0.0.1",
               ROS_MASTER_URI="http://127.0.0.1:%d/" % port)
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        master = rosgraph.Master("/test_rosout_loopback", master_uri=env["ROS_MASTER_URI"])
        deadline = time.monotonic() + 30
        while True:
            try:
                uri = master.lookupNode("/rosout")
                break
            except (rosgraph.MasterError, OSError):
                assert time.monotonic() < deadline, "rosout never came up"
                time.sleep(0.3)
        pid = xmlrpc.client.ServerProxy(uri).getPid("/test_rosout_loopback")[2]
        sockets = listening(pid)
        while len(sockets) < 2 and time.monotonic() < deadline:   # TCPROS may open later
            time.sleep(0.3)
            sockets = listening(pid)
        return sockets
    finally:
        os.killpg(core.pid, 2)
        try:
            core.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(core.pid, 9)


def test_rosout_listens_on_the_loopback_only():
    etc = os.environ.get("ROS_ETC_DIR", "")
    assert os.path.isfile(os.path.join(etc, "roscore.xml")) and "loopback_bind" in open(
        os.path.join(etc, "roscore.xml")).read(), "ROS_ETC_DIR %r is not tools/build.sh's" % etc
    sockets = rosout_sockets(etc)
    assert len(sockets) >= 2                       # XML-RPC and TCPROS
    assert [s for s in sockets if s[0] not in LOOPBACK] == []


@pytest.mark.skipif(not os.path.isfile("/etc/ros/roscore.xml"), reason="no Debian roscore.xml")
def test_without_the_shim_rosout_listens_on_every_interface():
    # what the shim is for: Debian's own roscore.xml gives a rosout on 0.0.0.0
    sockets = rosout_sockets("/etc/ros")
    assert any(s[0] not in LOOPBACK for s in sockets)
