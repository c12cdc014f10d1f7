"""The launch arguments a scenario (its `launch:` section) and the GUI may set, with their types,
bounds and defaults: the one place that says which names and values reach roslaunch.

A value is checked and converted to its type here, and only the converted value is ever written
into a launch file or onto a roslaunch command line (`name:=text` with text formatted from the
typed value), so no free text from a file or a request reaches roslaunch.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from enum import Enum
from typing import Dict, Mapping, Optional, Tuple, Union

from ..dispatch.modes import MODES
from ..planning.commands import DEFAULT_COMMAND, planner_names

Value = Union[str, float, bool]


class ArgKind(Enum):
    CHOICE = "choice"
    NUMBER = "number"
    BOOL = "bool"
    ROBOT_COUNTS = "robot counts"     # "robot3:1 robot9:2": a whole number per robot name


ROBOT_COUNT = re.compile(r"^[a-z][a-z0-9_-]{0,63}:[0-9]{1,6}$")


class LaunchArgError(ValueError):
    """A launch argument is unknown or its value is of the wrong type or out of bounds."""


@dataclass(frozen=True)
class LaunchArg:
    name: str
    kind: ArgKind
    default: Value
    help: str
    choices: Tuple[str, ...] = ()
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    exclusive_minimum: bool = False

    def check(self, value: object) -> Value:
        """The value converted to this argument's type; LaunchArgError naming the argument."""
        if self.kind is ArgKind.BOOL:
            if isinstance(value, bool):
                return value
            if isinstance(value, str) and value.lower() in ("true", "false"):
                return value.lower() == "true"
            raise LaunchArgError("%s: expected true or false, got %r" % (self.name, value))
        if self.kind is ArgKind.ROBOT_COUNTS:
            parts = value.split() if isinstance(value, str) else None
            if parts is None or len(parts) > 100 or not all(ROBOT_COUNT.match(p) for p in parts):
                raise LaunchArgError("%s: expected space-separated robot:count pairs like "
                                     "'robot3:1 robot9:2', got %r" % (self.name, value))
            return " ".join(parts)
        if self.kind is ArgKind.CHOICE:
            if not isinstance(value, str) or value not in self.choices:
                raise LaunchArgError("%s: expected one of %s, got %r"
                                     % (self.name, ", ".join(self.choices), value))
            return value
        number = _number(self.name, value)
        low_ok = (self.minimum is None or number > self.minimum if self.exclusive_minimum
                  else self.minimum is None or number >= self.minimum)
        if not low_ok or (self.maximum is not None and number > self.maximum):
            low = -math.inf if self.minimum is None else self.minimum
            high = math.inf if self.maximum is None else self.maximum
            raise LaunchArgError("%s: %g is out of range %s%g, %g]"
                                 % (self.name, number, "(" if self.exclusive_minimum else "[",
                                    low, high))
        return number

    def spec(self) -> Dict[str, object]:
        """JSON-ready description (the GUI builds its launch form from it)."""
        data: Dict[str, object] = {"name": self.name, "kind": self.kind.value, "default": self.default,
                "help": self.help}
        if self.choices:
            data["choices"] = list(self.choices)
        if self.minimum is not None:
            data["minimum"] = self.minimum
        if self.maximum is not None:
            data["maximum"] = self.maximum
        return data


def _number(name: str, value: object) -> float:
    if isinstance(value, bool):
        raise LaunchArgError("%s: expected a number, got %r" % (name, value))
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError as e:
            raise LaunchArgError("%s: expected a number, got %r" % (name, value)) from e
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise LaunchArgError("%s: expected a finite number, got %r" % (name, value))
    return float(value)


LAUNCH_ARGS: Dict[str, LaunchArg] = {a.name: a for a in (
    LaunchArg("dispatch_mode", ArgKind.CHOICE, "multirobot", "plan dispatcher mode",
              choices=tuple(MODES)),
    LaunchArg("real_time_factor", ArgKind.NUMBER, 1.0,
              "simulated seconds per wall second (0: as fast as possible)",
              minimum=0.0, maximum=1000.0),
    LaunchArg("duration_noise", ArgKind.NUMBER, 0.0,
              "simulated actions last planned x uniform[1-noise, 1+noise]",
              minimum=0.0, maximum=0.99),
    LaunchArg("record", ArgKind.BOOL, False, "record a rosbag of the run"),
    LaunchArg("nav_backend", ArgKind.CHOICE, "grid", "nav_multirobot's path planner",
              choices=("grid", "roadmap")),
    LaunchArg("nav_pauses_simulation", ArgKind.BOOL, False,
              "sim time stands still while nav_multirobot plans a batch of paths (the "
              "others would drive on past where the plan expects them)"),
    LaunchArg("nav_queues", ArgKind.BOOL, False,
              "a robot sent to a waypoint others hold for good waits in its queue (false: its "
              "path is refused and the goto retries, then fails)"),
    LaunchArg("action_timeout_factor", ArgKind.NUMBER, 0.0,
              "an action times out after planned duration x this factor (0: from the world, "
              "long enough for the longest path between two waypoints, driven slowly, with "
              "local repairs)", minimum=0.0, maximum=1000.0),
    LaunchArg("path_timeout", ArgKind.NUMBER, 0.0,
              "simulated seconds after which a drive fails by itself (0: from the plan, "
              "planned duration x path_timeout_factor + path_timeout_margin)",
              minimum=0.0, maximum=86400.0),
    LaunchArg("path_timeout_factor", ArgKind.NUMBER, 3.0,
              "a drive may take its planned duration x this factor (+ the margin)",
              minimum=0.0, maximum=100.0),
    LaunchArg("path_timeout_margin", ArgKind.NUMBER, 20.0,
              "simulated seconds a drive may take beyond planned duration x factor",
              minimum=0.0, maximum=3600.0),
    LaunchArg("speed_perturbation", ArgKind.NUMBER, 0.0,
              "each robot's maximum speed is 0.5 m/s x (1 + this x k), k in [-1, 1] fixed per "
              "robot (0.3: +-30 %)", minimum=0.0, maximum=0.9),
    LaunchArg("max_replans", ArgKind.NUMBER, 3.0, "replans of the mission at most",
              minimum=0.0, maximum=20.0),
    LaunchArg("cancel_wait", ArgKind.NUMBER, 60.0,
              "wall seconds the mission waits after a failed plan for the actions still "
              "running to answer (their robots stop and record where they are, driving to a "
              "waypoint when at none) before it replans", minimum=0.0, maximum=3600.0),
    LaunchArg("fail_drives", ArgKind.ROBOT_COUNTS, "",
              "injected failures for tests: 'robot3:2' stops robot3 half-way on its 2nd drive"),
    LaunchArg("planner", ArgKind.CHOICE, DEFAULT_COMMAND, "planner command template or portfolio",
              choices=tuple(planner_names())),
    LaunchArg("robot_host", ArgKind.CHOICE, "per_robot",
              "per_robot: a group of nodes per robot; fleet: one fleet_host process runs every "
              "robot's action interfaces and path executor, under the same names",
              choices=("per_robot", "fleet")),
)}


def check_launch_args(values: Mapping[str, object], what: str = "launch") -> Dict[str, Value]:
    """Every (name, value) checked and converted; LaunchArgError names `what`.name at fault."""
    if not isinstance(values, Mapping):
        raise LaunchArgError("%s: expected a mapping of launch arguments (%s)"
                             % (what, ", ".join(LAUNCH_ARGS)))
    checked: Dict[str, Value] = {}
    for name, value in values.items():
        arg = LAUNCH_ARGS.get(name) if isinstance(name, str) else None
        if arg is None:
            raise LaunchArgError("%s.%s: unknown launch argument (known: %s)"
                                 % (what, name, ", ".join(LAUNCH_ARGS)))
        try:
            checked[name] = arg.check(value)
        except LaunchArgError as e:
            raise LaunchArgError("%s.%s" % (what, e)) from e
    return checked


def launch_text(value: Value) -> str:
    """How a checked value is written in a launch file or after `name:=`."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return value


def launch_defaults() -> Dict[str, Value]:
    return {name: arg.default for name, arg in LAUNCH_ARGS.items()}
