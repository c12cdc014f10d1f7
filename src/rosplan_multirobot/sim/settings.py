"""bullet_sim's private parameters read into the core's settings, checked, with errors that name
the parameter. `get(name, default)` reads one parameter (the node passes rospy.get_param on
"~" + name), so this runs, and is tested, without ROS."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict

from .drive import DriveLimits
from .schedule import Stream
from .simulator import SimConfig

Getter = Callable[[str, Any], Any]
# ~max_send_delay (wall s) by default: at real_time_factor 0 (as fast as possible) a connection
# gets at most 500 sends a second, several messages in one; when paced, every message goes in a
# send of its own (0). Not gathered when paced because a rospy subscriber with queue_size=1
# (rospy's own /clock subscriber, most odometry consumers) keeps only the last message of each
# read: with gathering it would see fewer messages, even while keeping up.
MAX_SEND_DELAY = 0.002


@dataclass(frozen=True)
class NodeSettings:
    config: SimConfig
    real_time_factor: float         # sim s per wall s; 0: as fast as possible
    max_catch_up: float             # wall s of lost time made up (sim/pacing.py)
    rates: Dict[Stream, float]      # Hz of sim time per stream; 0: off
    pause_lease: float              # wall s a pause holds without a renewal
    max_send_delay: float           # wall s a connection's frames may wait to go out together


def _number(get: Getter, name: str, default: float, low: float = 0.0,
            strictly: bool = False) -> float:
    value = get(name, default)
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not math.isfinite(number) or number < low or (strictly and number == low):
        raise ValueError("~%s must be a number %s %g, got %r"
                         % (name, ">" if strictly else ">=", low, value))
    return number


def node_settings(get: Getter) -> NodeSettings:
    defaults = DriveLimits()
    limits = DriveLimits(*(_number(get, name, getattr(defaults, name), strictly=True)
                           for name in ("max_linear_speed", "max_angular_speed",
                                        "max_linear_accel", "max_angular_accel")))
    config = SimConfig(
        physics_step=_number(get, "physics_step", 0.01, strictly=True), limits=limits,
        odom_noise=_number(get, "odom_noise", 0.0),
        odom_drift=float(get("odom_drift", 0.0)), seed=int(get("seed", 0)),
        # 0: a command holds until the next
        command_timeout=_number(get, "cmd_vel_timeout", 0.5))
    publish_rate = _number(get, "publish_rate", 50.0)
    rates = {Stream.CLOCK: _number(get, "clock_rate", publish_rate),
             Stream.ODOM: _number(get, "odom_rate", publish_rate),
             Stream.TF: _number(get, "tf_rate", publish_rate),
             Stream.GROUND_TRUTH: _number(get, "ground_truth_rate", publish_rate),
             Stream.DISTANCE: _number(get, "distance_rate", 5.0)}
    if not rates[Stream.CLOCK] > 0:
        raise ValueError("~clock_rate (or ~publish_rate) must be > 0 Hz, got %r"
                         % rates[Stream.CLOCK])
    real_time_factor = _number(get, "real_time_factor", 1.0)
    return NodeSettings(config, real_time_factor,
                        _number(get, "max_catch_up", 0.1, strictly=True), rates,
                        _number(get, "pause_lease", 5.0, strictly=True),
                        _number(get, "max_send_delay",
                                MAX_SEND_DELAY if real_time_factor == 0 else 0.0))
