"""world_server: publishes a world file for RViz and answers waypoint look-ups."""
from typing import Any

import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import OccupancyGrid
from visualization_msgs.msg import Marker, MarkerArray

from rosplan_multirobot.pddl.errors import clip, escape_controls
from rosplan_multirobot.ros.adapters.log_limit import WarningLimiter
from rosplan_multirobot.srv import GetWaypoints, GetWaypointsResponse
from rosplan_multirobot.world import World, WorldError, load_world


def occupancy_grid(world: World, frame_id: str) -> OccupancyGrid:
    grid = OccupancyGrid()
    grid.header.frame_id = frame_id
    grid.info.resolution = world.resolution
    grid.info.width = world.width
    grid.info.height = world.height
    grid.info.origin.position.x, grid.info.origin.position.y = world.origin
    grid.info.origin.orientation.w = 1.0
    blocked = world.blocked()
    # row-major from the bottom row, as map_server publishes
    grid.data = [100 if (x, y) in blocked else 0
                 for y in range(world.height) for x in range(world.width)]
    return grid


def waypoint_markers(world: World, frame_id: str) -> MarkerArray:
    markers = MarkerArray()
    for i, name in enumerate(sorted(world.waypoints)):
        x, y = world.waypoint_position(name)
        for kind, marker_type in (("point", Marker.CYLINDER), ("label", Marker.TEXT_VIEW_FACING)):
            m = Marker()
            m.header.frame_id = frame_id
            m.ns = "waypoint_" + kind
            m.id = i
            m.type = marker_type
            m.pose.position.x, m.pose.position.y = x, y
            m.pose.position.z = 0.02 if kind == "point" else 0.3
            m.pose.orientation.w = 1.0
            m.scale.x = m.scale.y = world.resolution * 0.4
            m.scale.z = 0.02 if kind == "point" else 0.2
            m.color.r, m.color.g, m.color.b, m.color.a = (0.1, 0.5, 1.0, 0.8)
            m.text = name if kind == "label" else ""
            markers.markers.append(m)
    return markers


class WorldServer:
    def __init__(self, world: World, frame_id: str):
        self.world = world
        self.warnings = WarningLimiter()
        self.map_pub = rospy.Publisher("~map", OccupancyGrid, queue_size=1, latch=True)
        self.marker_pub = rospy.Publisher("~waypoint_markers", MarkerArray, queue_size=1, latch=True)
        self.map_pub.publish(occupancy_grid(world, frame_id))
        self.marker_pub.publish(waypoint_markers(world, frame_id))
        self.service = rospy.Service("~get_waypoints", GetWaypoints, self.get_waypoints)

    def get_waypoints(self, req: Any) -> Any:
        names = list(req.names) or sorted(self.world.waypoints)
        unknown = [n for n in names if n not in self.world.waypoints]
        if unknown:
            # escaped: the answer is printed by rosservice and logged below
            shown = ", ".join(clip(escape_controls(n), 40) for n in unknown[:5])
            if len(unknown) > 5:
                shown += " and %d more" % (len(unknown) - 5)
            known = sorted(self.world.waypoints)
            message = "unknown waypoint(s): %s (world '%s' has %s%s)" % (
                shown, self.world.name, ", ".join(known[:20]), ", ..." if len(known) > 20 else "")
            self.warnings.warn("get_waypoints: %s", message)
            return GetWaypointsResponse(success=False, message=message)
        res = GetWaypointsResponse(success=True, message="%d waypoint(s)" % len(names), names=names)
        for n in names:
            x, y = self.world.waypoint_position(n)
            cx, cy = self.world.waypoints[n]
            res.positions.append(Point(x=x, y=y, z=0.0))
            res.cell_x.append(cx)
            res.cell_y.append(cy)
        return res


def main() -> None:
    rospy.init_node("world_server")
    path = rospy.get_param("~world")
    try:
        world = load_world(path)
    except WorldError as e:
        rospy.logfatal(str(e))
        raise SystemExit(1) from e
    WorldServer(world, rospy.get_param("~frame_id", "map"))
    rospy.loginfo("world_server: world '%s' (%dx%d cells, %d waypoints, %d doors) from %s",
                  world.name, world.width, world.height, len(world.waypoints), len(world.doors), path)
    rospy.spin()
