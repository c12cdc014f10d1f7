"""nav.roadmap: the continuous-world backend of nav_multirobot (pure Python, no rospy).

Roadmap (roadmap.py: OMPL PRM over a disc robot's free space, waypoints linked, cached per world)
-> TrajectoryTable (reservations.py: timed trajectories, parking, release, cancel)
-> RoadmapPlanner (search.py: prioritized space-time A* over the roadmap with turns and waits)
-> RoadmapNavigator (navigator.py: the request core behind the plan_path service, with the
   complete search's bridge, complete_bridge.py)
-> check_trajectories (checker.py: an independent, sampled conflict checker).
"""
from ..navigator import NavAnswer, PlanRequest
from .checker import CheckReport, check_trajectories
from .geometry import FreeSpace
from .navigator import RoadmapNavigator
from .reservations import ReservationConflict, TrajectoryTable
from .roadmap import Roadmap, RoadmapCache, RoadmapParams, build_roadmap, default_cache_dir
from .search import MotionLimits, RoadmapPlan, RoadmapPlanner
from .trajectory import TimedPose, Trajectory

__all__ = ["FreeSpace", "MotionLimits", "RoadmapPlan", "RoadmapPlanner", "ReservationConflict",
           "TrajectoryTable", "Roadmap", "RoadmapCache", "RoadmapParams", "build_roadmap",
           "default_cache_dir", "TimedPose", "Trajectory", "CheckReport", "check_trajectories",
           "NavAnswer", "PlanRequest", "RoadmapNavigator"]
