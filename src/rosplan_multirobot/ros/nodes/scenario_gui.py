"""Node scenario_gui: serves the web page of rosplan_multirobot.gui with live data from this ROS
master (the mission monitor of ros/adapters/mission_monitor.py)."""
import rospy

from rosplan_multirobot.ros.adapters.mission_monitor import RosLiveSource


def main() -> None:
    """Node scenario_gui. Params: ~host, ~port (0: any free port; the URL is set as ~url),
    ~out_dir, ~allowed_roots (a list, or directories separated by ':'), ~allowed_hosts,
    ~max_body, ~read_timeout. The page is served from a thread; the main thread spins, so
    rospy's SIGINT/SIGTERM handling ends the node and the server stops after spin returns."""
    import os

    from rosplan_multirobot.gui.security import parse_roots
    from rosplan_multirobot.gui.server import MAX_BODY, READ_TIMEOUT, GuiServer
    rospy.init_node("scenario_gui")
    host = rospy.get_param("~host", "127.0.0.1")
    port = int(rospy.get_param("~port", 8085))
    out_root = rospy.get_param("~out_dir", os.path.join(os.environ.get("ROS_HOME", "/tmp"), "scenarios"))
    roots = parse_roots(rospy.get_param("~allowed_roots", ""))
    missing = [r for r in roots if not os.path.isdir(os.path.expanduser(r))]
    if missing:
        rospy.logfatal("scenario_gui: ~allowed_roots: no such directory: %s", ", ".join(missing))
        raise SystemExit(1)
    try:
        server = GuiServer(host, port, out_root, live=RosLiveSource(), launch_env=dict(os.environ),
                           allowed_roots=roots,
                           allowed_hosts=parse_roots(rospy.get_param("~allowed_hosts", "")),
                           max_body=int(rospy.get_param("~max_body", MAX_BODY)),
                           read_timeout=float(rospy.get_param("~read_timeout", READ_TIMEOUT)))
    except OSError as e:
        rospy.logfatal("scenario_gui: cannot serve on %s:%d: %s", host, port, e.strerror)
        raise SystemExit(1) from e
    server.start_background()
    rospy.set_param("~url", server.url)
    rospy.loginfo("scenario GUI at %s (allowed roots: %s)", server.url, ", ".join(server.roots.roots))
    rospy.spin()
    server.shutdown()
