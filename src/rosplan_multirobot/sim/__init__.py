"""Bullet (pybullet) simulator core: pure Python, no rospy. See simulator.Simulator."""
from .contacts import Contact, ContactMonitor
from .drive import DiffDrive, DriveLimits
from .simulator import OdomState, SimConfig, Simulator
from .spawn import RobotSpec, SpawnError, parse_robots

__all__ = ["Contact", "ContactMonitor", "DiffDrive", "DriveLimits", "OdomState", "RobotSpec",
           "SimConfig", "Simulator", "SpawnError", "parse_robots"]
