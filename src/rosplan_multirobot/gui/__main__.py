"""Serve the scenario GUI without ROS (editing and generating only; no live view):
    python -m rosplan_multirobot.gui [--host 127.0.0.1] [--port 8085] [--out DIR]
"""
import argparse
import os

from .server import GuiServer


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m rosplan_multirobot.gui")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8085)
    parser.add_argument("--out", default=os.path.join(os.getcwd(), "build", "scenarios"),
                        help="generated files go to OUT/<scenario name>/")
    args = parser.parse_args(argv)
    server = GuiServer(args.host, args.port, args.out, launch_env=dict(os.environ))
    print("scenario GUI at %s (files in %s)" % (server.url, args.out), flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        server.shutdown()


if __name__ == "__main__":
    main()
