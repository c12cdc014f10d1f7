"""Serve the scenario GUI without ROS (editing and generating only; no live view).

    python -m rosplan_multirobot.gui [--host 127.0.0.1] [--port 8085] [--out DIR] [--allow DIR ...]

Files are opened only under the package, OUT and the --allow directories. SIGINT and SIGTERM
stop the server (and anything it launched).
"""
from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from typing import List, Optional

from .security import parse_roots
from .server import MAX_BODY, READ_TIMEOUT, GuiServer


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rosplan_multirobot.gui")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8085, help="0: any free port")
    parser.add_argument("--out", default=os.path.join(os.getcwd(), "build", "scenarios"),
                        help="generated files go to OUT/<scenario name>/, uploads to OUT/uploads/")
    parser.add_argument("--allow", action="append", default=[], metavar="DIR",
                        help="also open worlds and scenarios under DIR (repeatable; or several "
                             "separated by '%s')" % os.pathsep)
    parser.add_argument("--allowed-host", action="append", default=[], metavar="NAME",
                        help="another host name the page is reached by (with --host 0.0.0.0)")
    parser.add_argument("--max-body", type=int, default=MAX_BODY, help="bytes per POST body")
    parser.add_argument("--read-timeout", type=float, default=READ_TIMEOUT,
                        help="seconds to receive a request")
    args = parser.parse_args(argv)
    roots = [r for value in args.allow for r in parse_roots(value)]
    for root in roots:
        if not os.path.isdir(root):
            parser.error("--allow %s: no such directory" % root)
    server = GuiServer(args.host, args.port, args.out, launch_env=dict(os.environ),
                       allowed_roots=roots, allowed_hosts=args.allowed_host,
                       max_body=args.max_body, read_timeout=args.read_timeout)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    server.start_background()
    print("scenario GUI at %s (files in %s; allowed roots: %s)"
          % (server.url, args.out, ", ".join(server.roots.roots)), flush=True)
    while not stop.wait(0.5):
        pass
    server.shutdown()      # from the main thread: the serving thread is another one
    print("scenario GUI stopped", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
