"""ROS parameters of the roadmap backend (rosplan_multirobot.nav.roadmap) for nav_multirobot
with ~backend roadmap: builds the RoadmapNavigator.

Parameters (private, of nav_multirobot):
  ~doors_passable (default true), ~roadmap/milestones, ~roadmap/neighbours, ~roadmap/seed,
  ~roadmap/robot_radius, ~roadmap/margin, ~roadmap/cache_dir (default build/cache/roadmap of the
  source tree), ~roadmap/speed, ~roadmap/turn_speed, ~roadmap/tick, ~roadmap/safety_distance.
"""
from __future__ import annotations

from typing import Any, List, Optional

import rospy

from rosplan_multirobot.nav.complete.params import CompleteParams
from rosplan_multirobot.nav.roadmap import (
    MotionLimits,
    RoadmapCache,
    RoadmapNavigator,
    RoadmapParams,
    default_cache_dir,
)


def navigator_from_params(world: Any, robots: Optional[List[str]] = None,
                          prefix: str = "~roadmap/") -> RoadmapNavigator:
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
    # through an open door); with ~doors_passable false, closed doors block until set_door
    passable = bool(rospy.get_param("~doors_passable", True))
    limit = float(rospy.get_param("~complete_time_limit", 2.0))
    return RoadmapNavigator(world, params, motion, None if safety is None else float(safety),
                            cache=cache, robots=robots, doors_passable=passable,
                            complete=CompleteParams(enabled=limit > 0, time_limit=max(0.0, limit)))
