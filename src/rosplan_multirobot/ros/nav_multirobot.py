"""ROS glue of nav_multirobot: translates PlanPath / SubGoalAchieved / inspection requests to
the pure OnlinePlanner (rosplan_multirobot.nav.online) or, with ~backend roadmap, the
RoadmapNavigator (rosplan_multirobot.nav.roadmap.online). One lock serialises every request;
with the roadmap, requests arriving together are planned as a batch.

Parameters (private):
  ~world (required), ~backend grid|roadmap (default grid), ~motion_model (grid: heading or
  four_connected), ~step_duration (s per grid step, default 2.0), ~frame_id (default map),
  ~doors_passable (default true), ~robots (names; empty: any), ~sub_goal_topic,
  ~roadmap/... (see rosplan_multirobot.ros.nav_roadmap),
  ~batch_window (roadmap only; s of wall time, default 0.3): requests that arrive within this
      window of the first are planned as one batch, which may change their priorities
      (rosplan_multirobot.nav.request_batch); 0: each request on its own, in arrival order. The
      window closes early once every robot still standing without a path has asked.
  ~batch_attempts (roadmap only; default 8): priority orders a batch may try.
  ~robot_starts: dict robot name -> where it stands at start-up, a waypoint name of the world
      or an [x, y] cell (default {}). Robots known to the planner are obstacles where they
      stand: each is parked on its start from the base time on until its own first plan
      replaces that parking (from wherever that request starts), so earlier robots are not
      planned through it. Empty: nobody is parked before asking (the old behaviour).
"""
from __future__ import annotations

import colorsys
import math
import threading
import time

import rospy
from geometry_msgs.msg import Point, Pose2D
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from rosplan_multirobot.msg import PathStep, SubGoalAchieved
from rosplan_multirobot.nav.grid import Grid
from rosplan_multirobot.nav.online import OnlinePlanner
from rosplan_multirobot.nav.request_batch import RequestBatcher
from rosplan_multirobot.srv import (
    CancelPath,
    CancelPathResponse,
    GetReservations,
    GetReservationsResponse,
    PlanPath,
    PlanPathResponse,
    SetDoor,
    SetDoorResponse,
)
from rosplan_multirobot.world import WorldError, load_world


class NavMultirobotNode:
    def __init__(self):
        world_path = rospy.get_param("~world")
        self.world = load_world(world_path)
        self.step_duration = float(rospy.get_param("~step_duration", 2.0))
        self.frame_id = rospy.get_param("~frame_id", "map")
        # Doors: passable by default (the task planner only sends a robot through an open
        # door); with ~doors_passable false, closed doors block until ~set_door opens them.
        self.doors_passable = bool(rospy.get_param("~doors_passable", True))
        self.open_doors = {d.name for d in self.world.doors.values() if d.initially_open}
        model = rospy.get_param("~motion_model", "heading")
        robots = rospy.get_param("~robots", []) or []
        self.lock = threading.Lock()
        # ~backend: grid (cells, one step per move) or roadmap (OMPL roadmap, timed poses;
        # its parameters under ~roadmap/, see rosplan_multirobot.ros.nav_roadmap)
        self.backend = rospy.get_param("~backend", "grid")
        self.batcher = None
        if self.backend == "roadmap":
            from rosplan_multirobot.ros.nav_roadmap import navigator_from_params
            self.planner = navigator_from_params(self.world, robots)
            model = "roadmap"
            window = float(rospy.get_param("~batch_window", 0.3))
            self.batch_attempts = int(rospy.get_param("~batch_attempts", 8))
            if window > 0:
                # the window is about requests sent at the same moment reaching us one after
                # the other: message transport, hence wall time
                self.batcher = RequestBatcher(self._plan_batch, window, time.sleep,
                                              self._everybody_asked)
        elif self.backend == "grid":
            self.planner = OnlinePlanner(self._grid(), motion_model=model, robots=robots)
        else:
            raise ValueError("~backend %r: expected grid or roadmap" % self.backend)
        self._park_robot_starts(rospy.get_param("~robot_starts", {}) or {})
        self.markers = rospy.Publisher("~reserved_paths", MarkerArray, queue_size=1, latch=True)
        self.services = [
            rospy.Service("~plan_path", PlanPath, self.on_plan_path),
            rospy.Service("~reservations", GetReservations, self.on_reservations),
            rospy.Service("~cancel", CancelPath, self.on_cancel),
            rospy.Service("~set_door", SetDoor, self.on_set_door),
        ]
        topic = rospy.get_param("~sub_goal_topic", "/sub_goal_achieved")
        self.sub = rospy.Subscriber(topic, SubGoalAchieved, self.on_sub_goal, queue_size=100)
        self._publish_markers()
        rospy.loginfo("nav_multirobot: world %s (%dx%d), model %s, step %.2f s, robots %s",
                      self.world.name, self.world.width, self.world.height, model,
                      self.step_duration, ", ".join(robots) if robots else "any")

    def _park_robot_starts(self, starts) -> None:
        """Park every robot of ~robot_starts on its start cell; a bad entry is logged and
        skipped (the robot is then planned as before: nobody avoids it until it asks)."""
        if not isinstance(starts, dict):
            rospy.logerr("nav_multirobot: ~robot_starts must be a dict robot -> waypoint or "
                         "[x, y], got %r: nobody parked", starts)
            return
        for robot, where in sorted(starts.items()):
            try:
                cell = self._start_cell(where)
            except (KeyError, TypeError, ValueError) as e:
                rospy.logerr("nav_multirobot: ~robot_starts[%s] = %r: %s", robot, where, e)
                continue
            ok, msg = self.planner.park(str(robot), cell)
            (rospy.loginfo if ok else rospy.logerr)("nav_multirobot: %s", msg)

    def _start_cell(self, where):
        if isinstance(where, str):
            if where not in self.world.waypoints:
                raise KeyError("unknown waypoint '%s' of world '%s'" % (where, self.world.name))
            return tuple(self.world.waypoints[where])
        if isinstance(where, (list, tuple)) and len(where) == 2 and \
                all(isinstance(v, int) for v in where):
            return int(where[0]), int(where[1])
        raise ValueError("expected a waypoint name or an [x, y] cell")

    def _grid(self) -> Grid:
        return Grid.from_world(self.world, self.open_doors, doors_passable=self.doors_passable)

    # --- services --------------------------------------------------------------------------
    def on_plan_path(self, req):
        args = (req.robot_name, (req.start_x, req.start_y), req.start_heading,
                (req.goal_x, req.goal_y), req.earliest_start_step)
        try:
            if self.batcher is not None:
                from rosplan_multirobot.nav.roadmap import PlanRequest
                out = self.batcher.submit(PlanRequest(*args))
            else:
                with self.lock:
                    out = self.planner.plan(*args)
        except Exception as e:  # a planner bug must not take the service down
            rospy.logerr("nav_multirobot: plan_path for %s failed: %s", req.robot_name, e)
            return PlanPathResponse(False, "internal error: %s" % e, [], -1)
        with self.lock:
            if not out.success:
                rospy.logwarn("nav_multirobot: %s: %s", req.robot_name, out.message)
                return PlanPathResponse(False, out.message, [], -1)
            rospy.loginfo("nav_multirobot: %s: %s", req.robot_name, out.message)
            if self.backend == "roadmap":
                from rosplan_multirobot.ros.nav_roadmap import path_step_msg
                steps = [path_step_msg(s) for s in out.steps]
            else:
                steps = [self._path_step(s, out.steps[0].step) for s in out.steps]
            self._publish_markers()
            return PlanPathResponse(True, out.message, steps, out.arrival_step)

    def _everybody_asked(self, requests) -> bool:
        """No robot that stands without a path (a ~robot_starts robot that never asked) is
        missing from the batch: nobody else is expected, the window may close."""
        with self.lock:
            waiting = set(self.planner.table.standing_robots)
        return waiting <= {r.robot for r in requests}

    def _plan_batch(self, requests):
        with self.lock:
            began = time.monotonic()
            answers = self.planner.plan_batch(requests, self.batch_attempts)
            if len(requests) > 1:
                rospy.loginfo("nav_multirobot: planned %d requests together (%s) in %.2f s: "
                              "%d paths", len(requests), ", ".join(r.robot for r in requests),
                              time.monotonic() - began, sum(a.success for a in answers))
            return answers

    def _path_step(self, s, first_step):
        x, y = self.world.cell_center((s.x, s.y))
        return PathStep(move=s.move, step=s.step, x=s.x, y=s.y, heading=s.heading,
                        pose=Pose2D(x, y, s.heading * math.pi / 2),
                        time=(s.step - first_step) * self.step_duration)

    def on_reservations(self, _req):
        with self.lock:
            res = GetReservationsResponse(base_time=self.planner.base_time)
            for i, (robot, cells) in enumerate(sorted(self.planner.reservations().items())):
                res.robots.append(robot)
                for x, y, step in cells:
                    res.robot_index.append(i)
                    res.x.append(x)
                    res.y.append(y)
                    res.step.append(step)
            return res

    def on_cancel(self, req):
        with self.lock:
            if not self.planner.cancel(req.robot_name):
                msg = "robot %s holds no reservations" % req.robot_name
                rospy.logwarn("nav_multirobot: cancel: %s", msg)
                return CancelPathResponse(False, msg)
            self._publish_markers()
            rospy.loginfo("nav_multirobot: cancelled the reservations of %s", req.robot_name)
            return CancelPathResponse(True, "cancelled the reservations of %s" % req.robot_name)

    def on_set_door(self, req):
        with self.lock:
            if req.door not in self.world.doors:
                msg = "unknown door '%s' (known: %s)" % (req.door, ", ".join(sorted(self.world.doors)))
                rospy.logwarn("nav_multirobot: set_door: %s", msg)
                return SetDoorResponse(False, msg)
            if self.backend == "roadmap":
                msg = ("set_door is not supported by the roadmap backend (its roadmap is built "
                       "for the doors' initial states)")
                rospy.logwarn("nav_multirobot: %s", msg)
                return SetDoorResponse(False, msg)
            (self.open_doors.add if req.open else self.open_doors.discard)(req.door)
            self.planner.set_grid(self._grid())
            msg = "door %s %s" % (req.door, "open" if req.open else "closed")
            rospy.loginfo("nav_multirobot: %s", msg)
            return SetDoorResponse(True, msg)

    # --- topics ----------------------------------------------------------------------------
    def on_sub_goal(self, msg):
        with self.lock:
            try:
                ok, text = self.planner.sub_goal_achieved(msg.robot_name, (msg.x, msg.y), msg.step)
            except Exception as e:
                ok, text = False, "bad sub_goal_achieved message: %s" % e
            if ok:
                rospy.logdebug("nav_multirobot: %s", text)
                self._publish_markers()
            else:
                rospy.logwarn("nav_multirobot: %s", text)

    def _publish_markers(self):
        arr = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
        reservations = sorted(self.planner.reservations().items())
        for i, (robot, cells) in enumerate(reservations):
            r, g, b = colorsys.hsv_to_rgb(i / max(1, len(reservations)), 0.9, 0.9)
            m = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns=robot, id=i)
            m.header.frame_id = self.frame_id
            m.header.stamp = rospy.Time.now()
            m.pose.orientation.w = 1.0
            m.scale.x = 0.05
            m.color = ColorRGBA(r, g, b, 1.0)
            for x, y, step in cells:
                cx, cy = self.world.cell_center((x, y))
                # height grows with the step so crossing paths show when they cross
                m.points.append(Point(cx, cy, 0.05 * (step - self.planner.base_time)))
            if len(m.points) == 1:
                m.points.append(m.points[0])
            arr.markers.append(m)
        self.markers.publish(arr)


def main():
    rospy.init_node("nav_multirobot")
    try:
        NavMultirobotNode()
    except (WorldError, KeyError, ValueError) as e:
        rospy.logfatal("nav_multirobot: cannot start: %s", e)
        raise SystemExit(1) from e
    rospy.spin()
