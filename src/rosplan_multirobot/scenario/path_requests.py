"""Staggered goto requests (launch/sim3.launch): robots that join a running system, each asking
for a path at its own time. A request becomes one goto_waypoint dispatch, so the robots drive
with the same interface, path executor and plan-order synchronisation as under a task plan.

Pure: parsing and scheduling only; the node (rosplan_multirobot.ros.nodes.path_requests) publishes.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Iterable, List, Mapping, Sequence, Tuple

from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY


class RequestError(ValueError):
    pass


class RequestOutcome(StrEnum):
    """How a request's goto_waypoint ended (its final ActionFeedback)."""
    SUCCEEDED = "succeeded"
    FAILED = "failed"


@dataclass(frozen=True)
class RequestEnd:
    outcome: RequestOutcome
    reason: str = ""        # why it failed (the feedback's "reason" information)

    def text(self) -> str:
        """'succeeded', or 'failed: <reason>' (for the log)."""
        if self.outcome is RequestOutcome.SUCCEEDED:
            return self.outcome.value
        return "%s: %s" % (self.outcome.value, self.reason)


@dataclass(frozen=True)
class GotoRequest:
    at: float           # seconds after the schedule starts (sim time)
    robot: str
    start: str          # waypoint names of the world file
    goal: str

    def parameters(self, robot_key: str = DEFAULT_VOCABULARY.robot_key,
                   from_key: str = DEFAULT_VOCABULARY.from_key,
                   to_key: str = DEFAULT_VOCABULARY.to_key) -> List[Tuple[str, str]]:
        """The dispatch's (key, value) pairs, in the drive operator's order."""
        return [(robot_key, self.robot), (from_key, self.start), (to_key, self.goal)]


def parse_requests(items: Sequence[Mapping[str, object]], waypoints: Iterable[str]) -> List[GotoRequest]:
    """items: [{t, robot, from, to}, ...] (YAML); waypoints: the world's waypoint names.
    Returns the requests sorted by time (stable), or raises RequestError naming the item."""
    known = set(waypoints)
    out = []
    if not isinstance(items, (list, tuple)):
        raise RequestError("requests: expected a list of {t, robot, from, to}, got %r" % (items,))
    for i, item in enumerate(items):
        where = "request %d (%r)" % (i, item)
        if not isinstance(item, Mapping):
            raise RequestError("%s: expected a mapping {t, robot, from, to}" % where)
        missing = [k for k in ("t", "robot", "from", "to") if k not in item]
        if missing:
            raise RequestError("%s: missing %s" % (where, ", ".join(missing)))
        try:
            at = float(item["t"])
        except (TypeError, ValueError):
            raise RequestError("%s: t must be a number of seconds" % where) from None
        if at < 0:
            raise RequestError("%s: t must not be negative" % where)
        for key in ("from", "to"):
            if str(item[key]) not in known:
                raise RequestError("%s: unknown waypoint '%s'" % (where, item[key]))
        if not str(item["robot"]):
            raise RequestError("%s: empty robot name" % where)
        out.append(GotoRequest(at, str(item["robot"]), str(item["from"]), str(item["to"])))
    robots = [r.robot for r in out]
    twice = sorted({r for r in robots if robots.count(r) > 1})
    if twice:
        # one robot drives one path at a time; a second request would be refused while driving
        raise RequestError("robot(s) %s requested more than once" % ", ".join(twice))
    return sorted(out, key=lambda r: r.at)


def due(requests: Sequence[GotoRequest], sent: int, elapsed: float) -> List[GotoRequest]:
    """The requests after the first `sent` ones whose time has come at `elapsed` seconds."""
    out = []
    for r in requests[sent:]:
        if r.at > elapsed:
            break
        out.append(r)
    return out
