"""ROS glue of the roadmap backend (rosplan_multirobot.nav.roadmap): builds the RoadmapNavigator
from parameters, turns its answers into PathStep messages (timed poses), and runs it as a node
serving nav_multirobot's interface (~plan_path, ~reservations, ~cancel, sub_goal_achieved).

nav_multirobot itself can hold the same navigator with ~backend roadmap: it needs only
navigator_from_params() and path_step_msg() from here.

Parameters (private, all optional except ~world):
  ~world, ~robots, ~sub_goal_topic (default /sub_goal_achieved), ~doors_passable (default true),
  ~roadmap/milestones, ~roadmap/neighbours, ~roadmap/seed, ~roadmap/robot_radius,
  ~roadmap/margin, ~roadmap/cache_dir (default build/cache/roadmap of the source tree),
  ~roadmap/speed, ~roadmap/turn_speed, ~roadmap/tick, ~roadmap/safety_distance.
"""
from __future__ import annotations

import threading

import rospy
from geometry_msgs.msg import Pose2D

from rosplan_multirobot.msg import PathStep, SubGoalAchieved
from rosplan_multirobot.nav.roadmap import (MotionLimits, RoadmapCache, RoadmapNavigator,
                                            RoadmapParams, default_cache_dir)
from rosplan_multirobot.srv import (CancelPath, CancelPathResponse, GetReservations,
                                    GetReservationsResponse, PlanPath, PlanPathResponse)
from rosplan_multirobot.world import WorldError, load_world


def navigator_from_params(world, robots=None, prefix="~roadmap/") -> RoadmapNavigator:
    defaults, limits = RoadmapParams(), MotionLimits()
    params = RoadmapParams(
        robot_radius=float(rospy.get_param(prefix + "robot_radius", defaults.robot_radius)),
        margin=float(rospy.get_param(prefix + "margin", defaults.margin)),
        milestones=int(rospy.get_param(prefix + "milestones", defaults.milestones)),
        neighbours=int(rospy.get_param(prefix + "neighbours", defaults.neighbours)),
        seed=int(rospy.get_param(prefix + "seed", defaults.seed)))
    motion = MotionLimits(speed=float(rospy.get_param(prefix + "speed", limits.speed)),
                          turn_speed=float(rospy.get_param(prefix + "turn_speed", limits.turn_speed)),
                          tick=float(rospy.get_param(prefix + "tick", limits.tick)))
    safety = rospy.get_param(prefix + "safety_distance", None)
    cache = RoadmapCache(rospy.get_param(prefix + "cache_dir", default_cache_dir()))
    # as nav_multirobot's grid: doors passable by default (the task planner only sends a robot
    # through an open door); with ~doors_passable false, doors keep their initial states
    passable = bool(rospy.get_param("~doors_passable", True))
    return RoadmapNavigator(world, params, motion, None if safety is None else float(safety),
                            cache=cache, robots=robots,
                            open_doors=list(world.doors) if passable else None)


def path_step_msg(step) -> PathStep:
    """A roadmap answer's step (nav.roadmap.online.PathStepData) as a message: the timed pose in
    pose/time, its cell and nearest grid heading in x/y/heading, the tick count in step."""
    x, y, yaw = step.pose
    return PathStep(move=step.move, step=step.step, x=step.x, y=step.y, heading=step.heading,
                    pose=Pose2D(x, y, yaw), time=step.time)


class NavRoadmapNode:
    def __init__(self):
        self.world = load_world(rospy.get_param("~world"))
        robots = rospy.get_param("~robots", []) or []
        self.navigator = navigator_from_params(self.world, robots)
        rm = self.navigator.roadmap
        self.lock = threading.Lock()
        self.services = [
            rospy.Service("~plan_path", PlanPath, self.on_plan_path),
            rospy.Service("~reservations", GetReservations, self.on_reservations),
            rospy.Service("~cancel", CancelPath, self.on_cancel),
        ]
        topic = rospy.get_param("~sub_goal_topic", "/sub_goal_achieved")
        self.sub = rospy.Subscriber(topic, SubGoalAchieved, self.on_sub_goal, queue_size=100)
        rospy.loginfo("nav_multirobot_roadmap: world %s, roadmap %d vertices / %d edges, "
                      "safety distance %.2f m, tick %.2f s", self.world.name, rm.num_vertices,
                      rm.num_edges, self.navigator.safety_distance, self.navigator.tick)

    def on_plan_path(self, req):
        with self.lock:
            try:
                out = self.navigator.plan(req.robot_name, (req.start_x, req.start_y),
                                          req.start_heading, (req.goal_x, req.goal_y),
                                          req.earliest_start_step)
            except Exception as e:   # a planner bug must not take the service down
                rospy.logerr("nav_multirobot_roadmap: plan_path for %s failed: %s",
                             req.robot_name, e)
                return PlanPathResponse(False, "internal error: %s" % e, [], -1)
            if not out.success:
                rospy.logwarn("nav_multirobot_roadmap: %s", out.message)
                return PlanPathResponse(False, out.message, [], -1)
            rospy.loginfo("nav_multirobot_roadmap: %s: %s", req.robot_name, out.message)
            return PlanPathResponse(True, out.message, [path_step_msg(s) for s in out.steps],
                                    out.arrival_step)

    def on_reservations(self, _req):
        with self.lock:
            res = GetReservationsResponse(base_time=self.navigator.base_time)
            for i, (robot, cells) in enumerate(sorted(self.navigator.reservations().items())):
                res.robots.append(robot)
                for x, y, step in cells:
                    res.robot_index.append(i)
                    res.x.append(x)
                    res.y.append(y)
                    res.step.append(step)
            return res

    def on_cancel(self, req):
        with self.lock:
            if not self.navigator.cancel(req.robot_name):
                return CancelPathResponse(False, "robot %s holds no reservations" % req.robot_name)
            return CancelPathResponse(True, "cancelled the reservations of %s" % req.robot_name)

    def on_sub_goal(self, msg):
        with self.lock:
            try:
                ok, text = self.navigator.sub_goal_achieved(msg.robot_name, (msg.x, msg.y),
                                                            msg.step)
            except Exception as e:
                ok, text = False, "bad sub_goal_achieved message: %s" % e
            (rospy.logdebug if ok else rospy.logwarn)("nav_multirobot_roadmap: %s", text)


def main():
    rospy.init_node("nav_multirobot_roadmap")
    try:
        NavRoadmapNode()
    except (WorldError, KeyError, ValueError) as e:
        rospy.logfatal("nav_multirobot_roadmap: cannot start: %s", e)
        raise SystemExit(1)
    rospy.spin()
