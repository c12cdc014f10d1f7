"""Start a command once the ROS master lists every service named, or after a deadline.

    wait_for_ros_services.py SECONDS /service ... -- command args ...

A launch-prefix for a test node (tools/upstream-gtests.sh, warm mode): upstream's gtest suites wait
1 s for a service, so the warm run starts them once the stack's services exist. Standard library
only (the master's XML-RPC API), so it adds no interpreter start-up of rospy to the wait. The
command runs even when the deadline passes, with a line on stderr naming what was still missing:
the suite then fails as it would cold, with the reason in the log.
"""

import os
import sys
import time
import xmlrpc.client


def missing_services(master: str, services: list[str]) -> list[str]:
    proxy = xmlrpc.client.ServerProxy(master)
    missing = []
    for name in services:
        try:
            code, _, _ = proxy.lookupService("/wait_for_ros_services", name)
        except OSError:
            return list(services)  # the master is not up yet
        if code != 1:
            missing.append(name)
    return missing


def main(argv: list[str]) -> int:
    if "--" not in argv or len(argv) < 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    split = argv.index("--")
    deadline = time.monotonic() + float(argv[1])
    services, command = argv[2:split], argv[split + 1:]
    master = os.environ.get("ROS_MASTER_URI", "http://127.0.0.1:11311/")
    missing = missing_services(master, services)
    while missing and time.monotonic() < deadline:
        time.sleep(0.1)
        missing = missing_services(master, services)
    if missing:
        print(f"wait_for_ros_services: still missing after {argv[1]} s: {' '.join(missing)}", file=sys.stderr)
    os.execvp(command[0], command)
    return 127  # not reached: execvp replaces the process or raises


if __name__ == "__main__":
    sys.exit(main(sys.argv))
