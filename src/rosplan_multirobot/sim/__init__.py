"""Bullet (pybullet) simulator core: pure Python, no rospy. See simulator.Simulator."""
from .contacts import Contact, ContactMonitor
from .drive import DiffDrive, DriveLimits
from .pacing import Pacer
from .schedule import PublishSchedule, Stream
from .simulator import OdomState, RobotStates, SimConfig, Simulator
from .spawn import RobotSpec, SpawnError, parse_robots

__all__ = ["Contact", "ContactMonitor", "DiffDrive", "DriveLimits", "OdomState", "Pacer", "PublishSchedule",
           "RobotSpec", "RobotStates", "SimConfig", "Simulator", "SpawnError", "Stream",
           "parse_robots"]
