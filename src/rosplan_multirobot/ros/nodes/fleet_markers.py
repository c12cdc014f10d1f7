"""Node fleet_markers: the fleet for RViz (rviz/fleet.rviz) as one latched MarkerArray.

The array is ~markers, refreshed at ~rate Hz (default 5):

- each robot: a disc of its radius in its colour (analysis/palette.py, the plots' and the GUI's)
  and its name, at its /<robot>/ground_truth pose; robots are found by those topics, so any
  scenario works without a robot list
- each robot's latest planned path from /robot_paths
- every door cell of ~world, green while /door_states says open, red while closed

Params: ~world (world file; no doors drawn without it), ~rate, ~robot_radius (0.18 m),
~frame_id (map), ~discover_period (s between looks for new robots, default 2).
"""
import threading
from typing import Any, Dict, List, Optional, Tuple

import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from std_msgs.msg import ColorRGBA, String
from visualization_msgs.msg import Marker, MarkerArray

from rosplan_multirobot.analysis.palette import robot_colours
from rosplan_multirobot.msg import RobotPath
from rosplan_multirobot.scenario.progress import parse_door_states

OPEN, CLOSED = (0.45, 0.85, 0.45, 0.9), (0.85, 0.2, 0.15, 0.9)


def rgba(hex_colour: str, alpha: float = 1.0) -> ColorRGBA:
    r, g, b = (int(hex_colour[i:i + 2], 16) / 255.0 for i in (1, 3, 5))
    return ColorRGBA(r, g, b, alpha)


class FleetMarkers:
    def __init__(self) -> None:
        self.frame = rospy.get_param("~frame_id", "map")
        self.radius = float(rospy.get_param("~robot_radius", 0.18))
        self.world: Optional[Any] = None
        world_path = rospy.get_param("~world", "")
        if world_path:
            from rosplan_multirobot.world import WorldError, load_world
            try:
                self.world = load_world(world_path)
            except WorldError as e:
                rospy.logerr("fleet_markers: no doors drawn: %s", e)
        self.lock = threading.Lock()
        self.poses: Dict[str, Tuple[float, float]] = {}
        self.paths: Dict[str, List[Tuple[float, float]]] = {}
        self.doors: Dict[str, bool] = {}
        if self.world is not None:
            self.doors = {d.name: d.initially_open for d in self.world.doors.values()}
        self.subscribed: Dict[str, Any] = {}
        self.pub = rospy.Publisher("~markers", MarkerArray, queue_size=1, latch=True)
        rospy.Subscriber("/robot_paths", RobotPath, self._on_path, queue_size=50)
        rospy.Subscriber("/door_states", String, self._on_doors, queue_size=5)
        self.discover()
        rospy.Timer(rospy.Duration(float(rospy.get_param("~discover_period", 2.0))),
                    lambda _: self.discover())
        rospy.Timer(rospy.Duration(1.0 / float(rospy.get_param("~rate", 5.0))),
                    lambda _: self.publish())

    def discover(self) -> None:
        """Subscribe /<robot>/ground_truth of every robot that publishes one."""
        try:
            topics = rospy.get_published_topics()
        except Exception as e:  # the master may be briefly unreachable: try again next period
            rospy.logwarn_throttle(30, "fleet_markers: cannot list topics: %s" % e)
            return
        for topic, _ in topics:
            parts = topic.strip("/").split("/")
            if len(parts) == 2 and parts[1] == "ground_truth" and parts[0] not in self.subscribed:
                robot = parts[0]
                self.subscribed[robot] = rospy.Subscriber(
                    topic, Odometry, lambda m, r=robot: self._on_pose(r, m), queue_size=1)

    def _on_pose(self, robot: str, msg: Any) -> None:
        with self.lock:
            self.poses[robot] = (msg.pose.pose.position.x, msg.pose.pose.position.y)

    def _on_path(self, msg: Any) -> None:
        with self.lock:
            self.paths[msg.robot_name] = [(s.pose.x, s.pose.y) for s in msg.steps]

    def _on_doors(self, msg: Any) -> None:
        with self.lock:
            self.doors.update(parse_door_states(msg.data))

    def _marker(self, ns: str, i: int, kind: int) -> Any:
        m = Marker(type=kind, action=Marker.ADD, ns=ns, id=i)
        m.header.frame_id = self.frame
        m.header.stamp = rospy.Time(0)
        m.pose.orientation.w = 1.0
        return m

    def markers(self) -> MarkerArray:
        with self.lock:
            poses, paths, doors = dict(self.poses), dict(self.paths), dict(self.doors)
        colours = robot_colours(set(poses) | set(paths))
        out = MarkerArray()
        for i, (robot, (x, y)) in enumerate(sorted(poses.items())):
            disc = self._marker("robots", i, Marker.CYLINDER)
            disc.pose.position = Point(x, y, 0.1)
            disc.scale.x = disc.scale.y = 2 * self.radius
            disc.scale.z = 0.2
            disc.color = rgba(colours[robot])
            label = self._marker("robot_names", i, Marker.TEXT_VIEW_FACING)
            label.pose.position = Point(x, y + self.radius + 0.12, 0.3)
            label.scale.z = 0.2
            label.color = ColorRGBA(1.0, 1.0, 1.0, 1.0)
            label.text = robot
            out.markers += [disc, label]
        for i, (robot, points) in enumerate(sorted(paths.items())):
            line = self._marker("planned_paths", i, Marker.LINE_STRIP)
            line.scale.x = 0.05
            line.color = rgba(colours[robot], 0.7)
            line.points = [Point(x, y, 0.02) for x, y in points]
            if len(line.points) < 2:
                line.action = Marker.DELETE
            out.markers.append(line)
        if self.world is not None:
            size = self.world.resolution
            for i, (name, door) in enumerate(sorted(self.world.doors.items())):
                cells = self._marker("doors", i, Marker.CUBE_LIST)
                cells.scale.x = cells.scale.y = size
                cells.scale.z = 0.6
                cells.color = ColorRGBA(*(OPEN if doors.get(name, False) else CLOSED))
                cells.points = [Point(*self.world.cell_center(c), 0.3) for c in door.cells]
                out.markers.append(cells)
        return out

    def publish(self) -> None:
        self.pub.publish(self.markers())


def main() -> None:
    rospy.init_node("fleet_markers")
    FleetMarkers()
    rospy.spin()
