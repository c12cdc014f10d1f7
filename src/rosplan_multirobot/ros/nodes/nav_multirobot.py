"""ROS glue of nav_multirobot: translates PlanPath / ParkRobot / SubGoalAchieved / inspection
requests to a Navigator (rosplan_multirobot.nav.navigator): the grid's GridNavigator or, with
~backend roadmap, the RoadmapNavigator. Requests that arrive together are planned as one batch;
one lock serialises everything else.

Parameters (private):
  ~world (required), ~backend grid|roadmap (default grid), ~motion_model (grid: heading or
  four_connected), ~step_duration (grid: s per step, default 2.0), ~frame_id (default map),
  ~doors_passable (default true: doors never block; false: closed doors block until ~set_door
  opens them), ~sub_goal_topic, ~roadmap/... (see rosplan_multirobot.ros.adapters.nav_roadmap),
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

import colorsys
import re
import threading
import time
from collections import deque
from typing import Any, Callable, Deque, Dict, List, Optional, Protocol, Sequence, Set, Tuple

import rospy
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from rosplan_multirobot.msg import PathStep, RobotPath, SubGoalAchieved
from rosplan_multirobot.nav.complete.params import CompleteParams
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import Cell, NavAnswer, Navigator, Outcome, PlanRequest
from rosplan_multirobot.nav.request_batch import RequestBatcher
from rosplan_multirobot.ros.adapters.log_limit import KeyedThrottle, WarningLimiter
from rosplan_multirobot.ros.adapters.nav_roadmap import navigator_from_params as roadmap_from_params
from rosplan_multirobot.ros.adapters.sim_pause import SimulationPause
from rosplan_multirobot.ros.convert.path_msgs import OUTCOME_CODES, path_step_msg
from rosplan_multirobot.srv import (
    CancelPath,
    CancelPathResponse,
    GetReservations,
    GetReservationsResponse,
    ParkRobot,
    ParkRobotResponse,
    PlanPath,
    PlanPathResponse,
    SetDoor,
    SetDoorResponse,
)
from rosplan_multirobot.world import World, WorldError, load_world


def grid_from_params(world: World, robots: List[str]) -> GridNavigator:
    limit = float(rospy.get_param("~complete_time_limit", 2.0))
    return GridNavigator.from_world(
        world, motion_model=rospy.get_param("~motion_model", "heading"), robots=robots,
        step_duration=float(rospy.get_param("~step_duration", 2.0)),
        doors_passable=bool(rospy.get_param("~doors_passable", True)),
        complete=CompleteParams(enabled=limit > 0, time_limit=max(0.0, limit)))


class StartingNavigator(Navigator, Protocol):
    """A backend as the node uses it: the Navigator contract, a clock and speed limit for the
    progress reports, and parking a robot on its start cell."""

    clock: Optional[Callable[[], float]]
    max_speed: float
    prioritized_time_limit: float
    prioritized_time_per_request: float
    queueing: bool
    late_replans: int

    def park_on(self, robot: str, cell: Cell, heading: int = 0) -> NavAnswer: ...

    def plan_batch_current(self, requests: Sequence[PlanRequest],
                           late_reports: Callable[[], Sequence[Tuple[str, Cell, int]]],
                           attempts: int = 8) -> List[NavAnswer]: ...


BACKENDS: Dict[str, Callable[[World, List[str]], StartingNavigator]] = {
    "grid": grid_from_params, "roadmap": roadmap_from_params}


def known_robots(robots: Any, starts: Any) -> List[str]:
    names = [str(r) for r in (robots or [])]
    if isinstance(starts, dict):
        names += [str(r) for r in starts]
    return sorted(set(names))


class NavMultirobotNode:
    def __init__(self):
        self.world = load_world(rospy.get_param("~world"))
        self.frame_id = rospy.get_param("~frame_id", "map")
        starts = rospy.get_param("~robot_starts", {}) or {}
        robots = known_robots(rospy.get_param("~robots", []), starts)
        backend = rospy.get_param("~backend", "grid")
        if backend not in BACKENDS:
            raise ValueError("~backend %r: expected one of %s" % (backend, ", ".join(BACKENDS)))
        self.lock = threading.Lock()
        self.nav: StartingNavigator = BACKENDS[backend](self.world, robots)
        # progress reports faster than ~max_speed m/s since the path (or the last report) are
        # refused: a report from the future must not release reservations
        self.nav.clock = rospy.get_time
        self.nav.max_speed = float(rospy.get_param("~max_speed", 1.0))
        self.nav.prioritized_time_limit = max(0.0, float(rospy.get_param(
            "~prioritized_time_limit", 10.0)))
        self.nav.prioritized_time_per_request = max(0.0, float(rospy.get_param(
            "~prioritized_time_per_request", 0.1)))
        self.nav.queueing = bool(rospy.get_param("~queue_at_busy_waypoints", False))
        self.serves_nobody = not robots
        # robot -> the node that asked for its latest path or parking: its progress reporter
        self.reporters: Dict[str, str] = {}
        self.report_warnings = WarningLimiter()
        self.refusal_warnings = KeyedThrottle(5.0)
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
        self._park_robot_starts(starts)
        self.services = [
            rospy.Service("~plan_path", PlanPath, self.on_plan_path),
            rospy.Service("~park", ParkRobot, self.on_park),
            rospy.Service("~reservations", GetReservations, self.on_reservations),
            rospy.Service("~cancel", CancelPath, self.on_cancel),
            rospy.Service("~set_door", SetDoor, self.on_set_door),
        ]
        topic = rospy.get_param("~sub_goal_topic", "/sub_goal_achieved")
        self.arrived: Deque[SubGoalAchieved] = deque()
        self.sub = rospy.Subscriber(topic, SubGoalAchieved, self.on_sub_goal, queue_size=200)
        self._publish_markers()
        if self.serves_nobody:
            rospy.logwarn("nav_multirobot: no robots configured (~robots, ~robot_starts): every "
                          "request will be refused")
        rospy.loginfo("nav_multirobot: world %s (%dx%d), backend %s, robots %s",
                      self.world.name, self.world.width, self.world.height, backend,
                      ", ".join(robots) or "none")

    def _park_robot_starts(self, starts: Any) -> None:
        """Each robot of ~robot_starts stands on its start cell; a bad entry is logged and
        skipped."""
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
            answer = self.nav.park_on(str(robot), cell)
            (rospy.loginfo if answer.success else rospy.logerr)("nav_multirobot: %s",
                                                                answer.message)

    def _start_cell(self, where: Any) -> Tuple[int, int]:
        if isinstance(where, str):
            if where not in self.world.waypoints:
                raise KeyError("unknown waypoint '%s' of world '%s'" % (where, self.world.name))
            x, y = self.world.waypoints[where]
            return (x, y)
        if isinstance(where, (list, tuple)) and len(where) == 2 and \
                all(isinstance(v, int) for v in where):
            return int(where[0]), int(where[1])
        raise ValueError("expected a waypoint name or an [x, y] cell")

    # --- services --------------------------------------------------------------------------
    def on_plan_path(self, req: Any) -> PlanPathResponse:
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
            return PlanPathResponse(False, "internal error: %s" % e, [], -1,
                                    PlanPathResponse.SEARCH_LIMIT, [])
        if answer.outcome is Outcome.QUEUED:
            # the path to the waiting place is reserved: the robot drives it, then asks again
            rospy.loginfo("nav_multirobot: %s", answer.message)
            with self.lock:
                self._note_reporter(req)
                self._publish_markers()
            return PlanPathResponse(False, answer.message, [path_step_msg(s) for s in answer.steps],
                                    answer.arrival_step, PlanPathResponse.QUEUED,
                                    list(answer.blocking))
        if not answer.success:
            rospy.logwarn("nav_multirobot: %s", answer.message)
            return PlanPathResponse(False, answer.message, [], -1, OUTCOME_CODES[answer.outcome],
                                    list(answer.blocking))
        rospy.loginfo("nav_multirobot: %s", answer.message)
        with self.lock:
            self._note_reporter(req)
            self._publish_markers()
        return PlanPathResponse(True, answer.message, [path_step_msg(s) for s in answer.steps],
                                answer.arrival_step, PlanPathResponse.PLANNED, [])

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
                lambda: self.nav.plan_batch_current(requests, self._late_reports,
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

    def on_park(self, req: Any) -> ParkRobotResponse:
        with self.lock:
            answer = self.nav.park(req.robot_name, (req.x, req.y, req.yaw))
            if answer.outcome is not Outcome.BAD_REQUEST:
                self._note_reporter(req)
                self._publish_markers()
        (rospy.loginfo if answer.success else rospy.logwarn)("nav_multirobot: park: %s",
                                                              answer.message)
        standing = path_step_msg(answer.steps[0]) if answer.steps else PathStep()
        return ParkRobotResponse(answer.success, answer.message, OUTCOME_CODES[answer.outcome],
                                 list(answer.blocking), standing)

    def on_reservations(self, _req: Any) -> GetReservationsResponse:
        with self.lock:
            res = GetReservationsResponse(base_time=self.nav.base_time)
            for i, (robot, cells) in enumerate(sorted(self.nav.reservations().items())):
                res.robots.append(robot)
                for x, y, step in cells:
                    res.robot_index.append(i)
                    res.x.append(x)
                    res.y.append(y)
                    res.step.append(step)
            return res

    def on_cancel(self, req: Any) -> CancelPathResponse:
        with self.lock:
            ack = self.nav.cancel(req.robot_name)
            if ack.ok:
                self._publish_markers()
        (rospy.loginfo if ack.ok else rospy.logwarn)("nav_multirobot: cancel: %s", ack.message)
        return CancelPathResponse(ack.ok, ack.message)

    def on_set_door(self, req: Any) -> SetDoorResponse:
        with self.lock:
            ack = self.nav.set_door(req.door, bool(req.open))
        (rospy.loginfo if ack.ok else rospy.logwarn)("nav_multirobot: set_door: %s", ack.message)
        return SetDoorResponse(ack.ok, ack.message)

    @staticmethod
    def _sender(msg: Any) -> Optional[str]:
        header = getattr(msg, "_connection_header", None) or {}
        sender = header.get("callerid")
        return str(sender) if sender else None

    def _note_reporter(self, req: Any) -> None:
        sender = self._sender(req)
        if sender and (req.robot_name in self.reporters or len(self.reporters) < 10_000):
            self.reporters[req.robot_name] = sender

    # --- topics ----------------------------------------------------------------------------
    def on_sub_goal(self, msg: SubGoalAchieved) -> None:
        # queued first: a batch being planned takes it before its answers go out
        self.arrived.append(msg)
        with self.lock:
            for report in self._take_arrived():
                self._apply_report(report)

    def _take_arrived(self) -> List[SubGoalAchieved]:
        taken = []
        while self.arrived:
            taken.append(self.arrived.popleft())
        return taken

    def _late_reports(self) -> List[Tuple[str, Cell, int]]:
        """The reports that arrived while a batch was planned, from their robots' reporters
        (called by the core with the lock held)."""
        late = []
        for msg in self._take_arrived():
            if self._from_reporter(msg):
                late.append((msg.robot_name, (msg.x, msg.y), msg.step))
        return late

    def _from_reporter(self, msg: SubGoalAchieved) -> bool:
        sender, reporter = self._sender(msg), self.reporters.get(msg.robot_name)
        if sender and reporter and sender != reporter:
            self.report_warnings.warn(
                "nav_multirobot: refused sub_goal_achieved for %s (step %s) from %s: its "
                "path was asked for by %s", msg.robot_name, msg.step, sender, reporter)
            return False
        return True

    def _apply_report(self, msg: SubGoalAchieved) -> None:
        if not self._from_reporter(msg):
            return
        try:
            ack = self.nav.progress(msg.robot_name, (msg.x, msg.y), msg.step)
        except Exception as e:   # a bad message must not take the node down
            rospy.logerr("nav_multirobot: sub_goal_achieved: %s", e)
            return
        if ack.ok:
            rospy.logdebug("nav_multirobot: %s", ack.message)
            self._publish_markers()
        else:
            # a refused report is repeated by the robot's heartbeat, each time with its
            # latest step: one line per robot and kind of refusal every 5 s
            kind = re.sub(r"-?\d+(\.\d+)?", "#", ack.message)[:80]
            self.refusal_warnings.warn((msg.robot_name, kind), "nav_multirobot: %s", ack.message)

    def _publish_markers(self) -> None:
        arr = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
        reservations = sorted(self.nav.reservations().items())
        base = self.nav.base_time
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
                m.points.append(Point(cx, cy, 0.05 * max(0, step - base)))
            if len(m.points) == 1:
                m.points.append(m.points[0])
            arr.markers.append(m)
        self.markers.publish(arr)


def main() -> None:
    rospy.init_node("nav_multirobot")
    try:
        NavMultirobotNode()
    except (WorldError, KeyError, ValueError) as e:
        rospy.logfatal("nav_multirobot: cannot start: %s", e)
        raise SystemExit(1) from e
    rospy.spin()

