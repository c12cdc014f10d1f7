"""Which of the action interfaces hosted in one process a dispatch is addressed to.

A process that hosts many robots' interfaces (ros/nodes/fleet_host.py) receives every dispatch
once. Handing each to every interface made each one that does not serve the robot publish an
ActionRefusal: 99 per dispatch at 100 robots, ~10,000 when a plan starts, and the host then
accepted its robots' actions a minute late. The routes hand a dispatch only to the interfaces
it names (its action name, and the value of each interface's robot key); a dispatch that names
none of them is answered once, for the whole process (`Route.refusal`). A cancel goes to all.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

from .lifecycle import CANCEL_ACTION

KeyValues = Sequence[Tuple[str, str]]
NAMED_ROBOTS = 5        # robots a refusal lists before "and N more"


@dataclass(frozen=True)
class Addressee:
    """What one hosted interface answers to."""
    action_name: str
    robot_key: str            # the dispatch parameter naming the robot ('v', 'r', ...)
    robot_name: str


@dataclass(frozen=True)
class Route:
    targets: Tuple[int, ...]          # indices into the addressees, in order
    refusal: str = ""                 # why no hosted interface takes it ('' : say nothing)


def _natural(name: str) -> Tuple[object, ...]:
    """robot2 before robot10."""
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


def _value(parameters: KeyValues, key: str) -> Optional[str]:
    """The value of `key` (with or without '?'); the last one given (a dispatch giving a key
    twice is the addressed interface's to refuse, with its reason)."""
    found = None
    for k, v in parameters:
        if k.lstrip("?") == key:
            found = v
    return found


class DispatchRoutes:
    def __init__(self, addressees: Sequence[Addressee]) -> None:
        self.addressees = list(addressees)
        # action name -> robot key -> robot name -> indices
        self._index: Dict[str, Dict[str, Dict[str, List[int]]]] = {}
        for i, a in enumerate(self.addressees):
            by_robot = self._index.setdefault(a.action_name, {}).setdefault(a.robot_key, {})
            by_robot.setdefault(a.robot_name, []).append(i)

    def route(self, name: str, parameters: KeyValues) -> Route:
        if name == CANCEL_ACTION:
            return Route(tuple(range(len(self.addressees))))
        keys = self._index.get(name)
        if not keys:
            return Route(())        # not an action served here: ignored, as each interface does
        targets: List[int] = []
        for key, robots in keys.items():
            value = _value(parameters, key)
            if value is not None:
                targets += robots.get(value, [])
        if targets:
            return Route(tuple(sorted(targets)))
        return Route((), self._why_not(name, parameters, keys))

    @staticmethod
    def _why_not(name: str, parameters: KeyValues, keys: Dict[str, Dict[str, List[int]]]) -> str:
        parts = []
        for key in sorted(keys):
            robots = sorted(keys[key], key=_natural)
            listed = ", ".join(robots[:NAMED_ROBOTS])
            if len(robots) > NAMED_ROBOTS:
                listed += " and %d more" % (len(robots) - NAMED_ROBOTS)
            value = _value(parameters, key)
            said = ("no robot parameter '%s'" % key if value is None
                    else "addressed to robot '%s'" % value)
            parts.append("%s; '%s' is served here for %s" % (said, name, listed))
        return "; ".join(parts)
