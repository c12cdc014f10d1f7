"""ROS glue of nav_multirobot: translates PlanPath / ParkRobot / SubGoalAchieved / inspection
requests to a Navigator (rosplan_multirobot.nav.navigator): the grid's GridNavigator or, with
~backend roadmap, the RoadmapNavigator. Requests that arrive together are planned as one batch;
one lock serialises everything else.

Parameters (private):
  ~world (required), ~backend grid|roadmap (default grid), ~motion_model (grid: heading or
  four_connected), ~step_duration (grid: s per step, default 2.0), ~frame_id (default map),
  ~doors_passable (default true: doors never block; false: closed doors block until ~set_door
  opens them), ~sub_goal_topic, ~roadmap/... (see rosplan_multirobot.ros.adapters.nav_roadmap; the backends: adapters/nav_backends.py),
  ~robots: the robot names served (with the keys of ~robot_starts); a request for any other
      name is refused. Neither given: every request is refused with a message saying so.
  ~robot_starts: dict robot name -> where it stands at start-up, a waypoint name of the world
      or an [x, y] cell (default {}). Each robot stands there until its first plan.
  ~batch_window (s of wall time, default 0.3): requests that arrive within this window of the
      first are planned as one batch, which may change their priorities
      (rosplan_multirobot.nav.request_batch); 0: each request on its own. The window closes
      early once every robot still standing without a path has asked.
  ~batch_attempts (default 8): priority orders a batch may try.
  ~complete_time_limit (s of wall time, default 2.0): when prioritized planning leaves
      requests of a batch without a path, the batch and every robot standing without a path are
      planned again by the complete search (rosplan_multirobot.nav.complete: grid_bridge,
      roadmap.complete_bridge) within this time; standing robots it moves get yield moves. 0: no
      fallback.
  ~prioritized_time_limit (s of wall time, default 10.0; 0: no limit): what prioritized planning
      of one batch has not planned after this long is left to the complete search at once.
  ~queue_at_busy_waypoints (default false): a robot whose goal others hold for good waits in
      the waypoint's queue (PlanPath QUEUED, nav/queues.py); false: it is refused (BLOCKED).
  ~prioritized_time_per_request (s, default 0.1; 0: none): ... and after this long per request
      of the batch, but never less than 2 s (a batch of 32: 3.2 s).
  ~max_speed (m/s, default 1.0): a progress report of a step the robot cannot have reached at
      this speed since its path was answered (or its last report) is refused.
  A progress report for a robot counts only from the node that asked for the robot's latest
      path or parking (the transport's callerid): anyone else's is refused and logged (rate
      limited), so a spoofed report cannot release a robot's cells.
  ~pause_simulator (default '': never): the namespace of a simulator's pause_physics /
      unpause_physics services (e.g. /bullet_sim) to call around the planning of every batch,
      so sim time stands still while nav plans. A path is planned from the reports nav has;
      while it plans in running time the other robots drive on, and a path that takes seconds
      of wall time to plan (the roadmap backend's batches on a loaded machine, times the
      real-time factor) reaches them after they have passed the places where it expects
      them. Paused, they are where the reports say when the answer arrives. The simulator's
      pause is not counted: a batch planned while the mission has paused the simulator for
      its task planner lets sim time run again when it is done.
Sets ~path_kind (cells or timed_poses): how the robots' executors follow the answers.
Publishes ~yields (RobotPath, action_id -1): yield moves given to robots standing in the way;
~reserved_paths (markers).
"""
from __future__ import annotations

import threading
import time
from typing import Any, List, Optional, Set

import rospy
from visualization_msgs.msg import MarkerArray

from rosplan_multirobot.msg import RobotPath, SubGoalAchieved
from rosplan_multirobot.nav.navigator import NavAnswer, Outcome, PlanRequest
from rosplan_multirobot.nav.request_batch import RequestBatcher
from rosplan_multirobot.ros.adapters.nav_backends import (
    known_robots,
    navigator_from_params,
    park_robot_starts,
)
from rosplan_multirobot.ros.adapters.nav_reports import ProgressReports
from rosplan_multirobot.ros.adapters.sim_pause import SimulationPause
from rosplan_multirobot.ros.convert.nav_answers import (
    internal_error_response,
    park_response,
    plan_path_response,
    reservation_markers,
    reservations_response,
)
from rosplan_multirobot.ros.convert.path_msgs import path_step_msg
from rosplan_multirobot.srv import (
    CancelPath,
    CancelPathResponse,
    GetReservations,
    ParkRobot,
    PlanPath,
    SetDoor,
    SetDoorResponse,
)
from rosplan_multirobot.world import WorldError, load_world


class NavMultirobotNode:
    def __init__(self) -> None:
        self.world = load_world(rospy.get_param("~world"))
        self.frame_id = rospy.get_param("~frame_id", "map")
        starts = rospy.get_param("~robot_starts", {}) or {}
        robots = known_robots(rospy.get_param("~robots", []), starts)
        self.lock = threading.Lock()
        self.nav = navigator_from_params(self.world, robots)
        self.serves_nobody = not robots
        self.reports = ProgressReports(self.nav.progress, self._publish_markers)
        rospy.set_param("~path_kind", self.nav.path_kind.value)
        self.batch_attempts = int(rospy.get_param("~batch_attempts", 8))
        self.sim_pause = SimulationPause(str(rospy.get_param("~pause_simulator", "") or ""))
        window = float(rospy.get_param("~batch_window", 0.3))
        # the window is about requests sent at the same moment reaching us one after the other:
        # message transport, hence wall time
        self.batcher = (RequestBatcher(self._plan_batch, window, time.sleep, self._everybody_asked)
                        if window > 0 else None)
        self.markers = rospy.Publisher("~reserved_paths", MarkerArray, queue_size=1, latch=True)
        self.yields = rospy.Publisher("~yields", RobotPath, queue_size=50)
        park_robot_starts(self.nav, self.world, starts)
        self.services = [
            rospy.Service("~plan_path", PlanPath, self.on_plan_path),
            rospy.Service("~park", ParkRobot, self.on_park),
            rospy.Service("~reservations", GetReservations, self.on_reservations),
            rospy.Service("~cancel", CancelPath, self.on_cancel),
            rospy.Service("~set_door", SetDoor, self.on_set_door),
        ]
        topic = rospy.get_param("~sub_goal_topic", "/sub_goal_achieved")
        self.sub = rospy.Subscriber(topic, SubGoalAchieved, self.on_sub_goal, queue_size=200)
        self._publish_markers()
        if self.serves_nobody:
            rospy.logwarn("nav_multirobot: no robots configured (~robots, ~robot_starts): every "
                          "request will be refused")
        rospy.loginfo("nav_multirobot: world %s (%dx%d), backend %s, robots %s",
                      self.world.name, self.world.width, self.world.height,
                      rospy.get_param("~backend", "grid"), ", ".join(robots) or "none")

    # --- services --------------------------------------------------------------------------
    def on_plan_path(self, req: Any) -> Any:
        request = PlanRequest(req.robot_name, (req.start_x, req.start_y), req.start_heading,
                              (req.goal_x, req.goal_y), req.earliest_start_step)
        try:
            if self.batcher is not None:
                answer = self.batcher.submit(request)
            else:
                with self.lock:
                    answer = self.nav.plan(request)
                    self._publish_yields(answer)
        except Exception as e:  # a planner bug must not take the service down
            rospy.logerr("nav_multirobot: plan_path for %s failed: %s", req.robot_name[:40], e)
            return internal_error_response(e)
        if answer.outcome is Outcome.QUEUED or answer.success:
            # a queued robot's path to the waiting place is reserved: it drives it, then asks again
            rospy.loginfo("nav_multirobot: %s", answer.message)
            with self.lock:
                self.reports.note_reporter(req)
                self._publish_markers()
        else:
            rospy.logwarn("nav_multirobot: %s", answer.message)
        return plan_path_response(answer)

    def _everybody_asked(self, requests: List[PlanRequest]) -> bool:
        """No robot that stands without a path is missing from the batch: nobody else is
        expected, the window may close."""
        with self.lock:
            waiting = set(self.nav.standing_robots)
        return waiting <= {r.robot for r in requests}

    def _plan_batch(self, requests: List[PlanRequest]) -> List[NavAnswer]:
        with self.lock:
            began, replans = time.monotonic(), self.nav.late_replans
            # reports that arrive while the batch is planned wait for the lock; the batch is
            # checked against them before anyone is answered (NavigatorCore.plan_batch_current)
            answers = self.sim_pause.around(
                lambda: self.nav.plan_batch_current(requests, self.reports.late_reports,
                                                    self.batch_attempts))()
            if self.nav.late_replans > replans:
                rospy.loginfo("nav_multirobot: batch planned again %d time(s): robots had driven "
                              "on while it was planned", self.nav.late_replans - replans)
            # a yield move is reported with every answer whose path passes the yielder's place:
            # published once, or its robot would drive it a second time from its end
            told: Set[str] = set()
            for answer in answers:
                self._publish_yields(answer, told)
            # every batch, also of one request: its planning time is what fleet benchmarks read
            rospy.loginfo("nav_multirobot: planned %d requests together (%s) in %.3f s: "
                          "%d paths", len(requests), ", ".join(r.robot[:40] for r in requests),
                          time.monotonic() - began, sum(a.success for a in answers))
            return answers

    def _publish_yields(self, answer: NavAnswer, told: Optional[Set[str]] = None) -> None:
        for robot, steps in sorted(answer.yields.items()):
            if told is not None:
                if robot in told:
                    continue
                told.add(robot)
            rospy.loginfo("nav_multirobot: %s given a yield move of %d steps", robot, len(steps))
            self.yields.publish(RobotPath(stamp=rospy.Time.now(), robot_name=robot, action_id=-1,
                                          steps=[path_step_msg(s) for s in steps]))

    def on_park(self, req: Any) -> Any:
        with self.lock:
            answer = self.nav.park(req.robot_name, (req.x, req.y, req.yaw))
            if answer.outcome is not Outcome.BAD_REQUEST:
                self.reports.note_reporter(req)
                self._publish_markers()
        (rospy.loginfo if answer.success else rospy.logwarn)("nav_multirobot: park: %s", answer.message)
        return park_response(answer)

    def on_reservations(self, _req: Any) -> Any:
        with self.lock:
            return reservations_response(self.nav.reservations(), self.nav.base_time)

    def on_cancel(self, req: Any) -> Any:
        with self.lock:
            ack = self.nav.cancel(req.robot_name)
            if ack.ok:
                self._publish_markers()
        (rospy.loginfo if ack.ok else rospy.logwarn)("nav_multirobot: cancel: %s", ack.message)
        return CancelPathResponse(ack.ok, ack.message)

    def on_set_door(self, req: Any) -> Any:
        with self.lock:
            ack = self.nav.set_door(req.door, bool(req.open))
        (rospy.loginfo if ack.ok else rospy.logwarn)("nav_multirobot: set_door: %s", ack.message)
        return SetDoorResponse(ack.ok, ack.message)

    # --- topics ----------------------------------------------------------------------------
    def on_sub_goal(self, msg: SubGoalAchieved) -> None:
        # queued first: a batch being planned takes it before its answers go out
        self.reports.arrived.append(msg)
        with self.lock:
            for report in self.reports.take_arrived():
                self.reports.apply(report)

    def _publish_markers(self) -> None:
        self.markers.publish(reservation_markers(self.world, self.nav.reservations(),
                                                 self.nav.base_time, self.frame_id))


def main() -> None:
    rospy.init_node("nav_multirobot")
    try:
        NavMultirobotNode()
    except (WorldError, KeyError, ValueError) as e:
        rospy.logfatal("nav_multirobot: cannot start: %s", e)
        raise SystemExit(1) from e
    rospy.spin()
