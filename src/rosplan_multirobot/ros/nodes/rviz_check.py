"""Load an RViz config in RViz itself and report each display's status.

It needs a display (run it under Xvfb, `xvfb-run -a`) and may save a screenshot:

    python -m rosplan_multirobot.ros.nodes.rviz_check rviz/fleet.rviz [--wait 4] [--screenshot F.png]
        [--json F.json] [--allow-warnings]

RViz's Python bindings (Debian's python3-rviz) build the same window `rviz -d` does; after --wait
seconds every display's status (Ok, Warn, Error, with the messages of its parts) is printed.
Exit status 0 when every enabled display is Ok (or Warn with --allow-warnings), 1 otherwise,
2 when the config cannot be read or RViz cannot start.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Dict, List, Optional

LEVELS = ("Ok", "Warn", "Error")


def display_report(display: Any) -> Dict[str, Any]:
    """Class, name, enabled, status level and the status messages of one display."""
    status, parts = None, []
    for i in range(display.numChildren()):
        child = display.childAt(i)
        if child.getName().startswith("Status:"):
            status = child.getName().split(":", 1)[1].strip()
            parts = [{"name": child.childAt(j).getName(), "text": str(child.childAt(j).getValue())}
                     for j in range(child.numChildren())]
            break
    return {"class": display.getClassId(), "name": display.getName(),
            "enabled": bool(display.isEnabled()), "status": status or "Ok", "messages": parts}


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rosplan_multirobot.ros.nodes.rviz_check")
    parser.add_argument("config")
    parser.add_argument("--wait", type=float, default=4.0, help="seconds before the report")
    parser.add_argument("--screenshot", help="save the RViz window as this PNG")
    parser.add_argument("--json", help="write the report as JSON")
    parser.add_argument("--allow-warnings", action="store_true")
    parser.add_argument("--size", default="1200x760", help="window size WxH")
    args = parser.parse_args(argv)
    if not os.path.isfile(args.config):
        print("error: no such RViz config: %s" % args.config, file=sys.stderr)
        return 2
    try:
        from python_qt_binding.QtCore import QTimer
        from python_qt_binding.QtWidgets import QApplication
        from rviz import bindings as rviz
    except ImportError as e:
        print("error: RViz's Python bindings are missing (apt-get install python3-rviz): %s" % e,
              file=sys.stderr)
        return 2
    app = QApplication([sys.argv[0]])
    frame = rviz.VisualizationFrame()
    frame.setSplashPath("")
    frame.initialize()
    config, reader = rviz.Config(), rviz.YamlConfigReader()
    reader.readFile(config, args.config)
    if reader.error():
        print("error: %s: %s" % (args.config, reader.errorMessage()), file=sys.stderr)
        return 2
    frame.load(config)
    width, height = (int(v) for v in args.size.split("x"))
    frame.resize(width, height)
    frame.show()
    result = {"config": os.path.abspath(args.config), "displays": []}

    def report() -> None:
        root = frame.getManager().getRootDisplayGroup()
        result["displays"] = [display_report(root.getDisplayAt(i)) for i in range(root.numDisplays())]
        if args.screenshot:
            geometry = frame.frameGeometry()
            shot = app.primaryScreen().grabWindow(0, geometry.x(), geometry.y(),
                                                  geometry.width(), geometry.height())
            result["screenshot"] = args.screenshot if shot.save(args.screenshot) else None
        app.quit()

    QTimer.singleShot(int(args.wait * 1000), report)
    app.exec_()
    worst_allowed = "Warn" if args.allow_warnings else "Ok"
    bad = [d for d in result["displays"] if d["enabled"]
           and LEVELS.index(d["status"]) > LEVELS.index(worst_allowed)]
    for d in result["displays"]:
        print("%-6s %-20s %s%s" % (d["status"], d["class"], d["name"],
                                   "" if d["enabled"] else " (disabled)"))
        for m in d["messages"]:
            print("         %s: %s" % (m["name"], m["text"]))
    result["ok"] = not bad and bool(result["displays"])
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
    return 0 if result["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
