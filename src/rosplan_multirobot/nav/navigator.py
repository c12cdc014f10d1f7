"""The navigation contract: what nav_multirobot asks of a path-planning backend.

Both backends (the grid's GridNavigator, nav/grid/navigator.py; the roadmap's RoadmapNavigator,
nav/roadmap/navigator.py) implement `Navigator`: they answer every request with one `NavAnswer`
whose `outcome` says what happened (an `Outcome`, never a message to be parsed) and, when other
robots are in the way, which ones (`blocking`). A path is a list of `PathStep`: cell, heading and
move for the grid's language, timed pose for the continuous one, both filled by both backends.

Guarantees every backend keeps (the rules live in NavigatorCore, nav/core.py):
- every robot the navigator knows holds a reservation where it stands at every instant: a path,
  or a standing (its place, from the base time on, for good) before its first plan, after its
  arrival, after park() and after cancel();
- a request is validated whole (names, cells, heading, steps within int32 and the start delay
  bound) before anything changes, and what is reserved is exactly what is answered;
- robots standing without a path yield to a request that needs their place (the rules in
  nav/core.py): they are given a yield move, reported in `NavAnswer.yields`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum, IntEnum
from typing import Dict, List, NamedTuple, Optional, Protocol, Sequence, Tuple, TypeGuard

from ..angles import heading_of_yaw as heading_of_yaw
from ..angles import yaw_of_heading as yaw_of_heading

Cell = Tuple[int, int]
Pose = Tuple[float, float, float]

INT32_MAX = 2 ** 31 - 1
# A request may start at most this many steps after the base time (a robot asking to start in
# hours is a bad request, and the grid holds its cell step by step until then).
MAX_START_DELAY = 100_000
MAX_NAME = 128


class Move(IntEnum):
    """How a robot gets into a path step, numbered as in msg/PathStep.msg."""
    FORWARD = 0
    TURN_LEFT = 1
    TURN_RIGHT = 2
    WAIT = 3


FORWARD, TURN_LEFT, TURN_RIGHT, WAIT = Move.FORWARD, Move.TURN_LEFT, Move.TURN_RIGHT, Move.WAIT


class Outcome(Enum):
    PLANNED = "planned"
    BAD_REQUEST = "bad request"        # the request itself is wrong; nothing changed
    DISCONNECTED = "disconnected"      # no way from start to goal on the static map
    BLOCKED = "blocked"                # other robots (NavAnswer.blocking) are in every way
    SEARCH_LIMIT = "search limit"      # the search gave up before deciding
    # the goal is held for good by others (NavAnswer.blocking) or promised to robots that came
    # first: the robot waits its turn, at the end of the answer's steps if it has any
    # (nav/queues.py), and asks again
    QUEUED = "queued"


class PathKind(Enum):
    """How a robot follows the answer: cell by cell (grid) or on the poses' times (roadmap)."""
    CELLS = "cells"
    TIMED_POSES = "timed_poses"


@dataclass(frozen=True)
class PathStep:
    step: int                 # absolute step on the navigator's time axis
    x: int                    # cell of the step
    y: int
    heading: int              # 0 east, 1 north, 2 west, 3 south (nearest, for timed poses)
    move: Move                # how the robot gets into this step
    pose: Pose                # world pose (m, m, rad)
    time: float               # s from the path's first step

    @property
    def cell(self) -> Cell:
        return (self.x, self.y)


@dataclass(frozen=True)
class PlanRequest:
    robot: str
    start: Cell
    heading: int
    goal: Cell
    earliest_start_step: int = -1      # -1: from the base time of the reservations


@dataclass
class NavAnswer:
    outcome: Outcome
    message: str
    steps: List[PathStep] = field(default_factory=list)
    blocking: Tuple[str, ...] = ()     # robots in the way (BLOCKED), sorted
    waited: int = 0                    # steps waited at the start (online recovery)
    expansions: int = 0
    # robots standing without a path that were given a yield move to let this path through
    yields: Dict[str, List[PathStep]] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.outcome is Outcome.PLANNED

    @property
    def arrival_step(self) -> int:
        return self.steps[-1].step if self.steps else -1

    @property
    def duration(self) -> float:
        """Planned seconds from the first step to the arrival."""
        return self.steps[-1].time if self.steps else 0.0


class Ack(NamedTuple):
    """The answer to a progress report, a cancel or a door change (unpacks as ok, message)."""
    ok: bool
    message: str


class Navigator(Protocol):
    """The interface nav_multirobot's ROS node and the simulator-core executor use."""

    path_kind: PathKind

    @property
    def robots(self) -> Sequence[str]: ...

    @property
    def base_time(self) -> int: ...

    @property
    def standing_robots(self) -> List[str]: ...

    @property
    def open_doors(self) -> List[str]: ...

    def plan(self, request: PlanRequest) -> NavAnswer: ...

    def plan_batch(self, requests: Sequence[PlanRequest], attempts: int = 8) -> List[NavAnswer]: ...

    def park(self, robot: str, pose: Pose) -> NavAnswer: ...

    def progress(self, robot: str, cell: Cell, step: int) -> Ack: ...

    def cancel(self, robot: str) -> Ack: ...

    def reservations(self) -> Dict[str, List[Tuple[int, int, int]]]: ...

    def set_door(self, door: str, is_open: bool) -> Ack: ...


def clip(text: str, limit: int = 40) -> str:
    """A name as it may appear in a message: long ones cut (a 1 MB name is no log line)."""
    text = str(text)
    return text if len(text) <= limit else text[:limit] + "...(%d chars)" % len(text)


def is_int(value: object) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


def bad_request(message: str) -> NavAnswer:
    return NavAnswer(Outcome.BAD_REQUEST, message)


def as_cell(cell: Sequence[int]) -> Cell:
    """A cell given as any pair of ints (a list, from a message or YAML) as a tuple."""
    return (cell[0], cell[1])


def validate_int32(what: str, value: object) -> Optional[str]:
    if not is_int(value) or not -INT32_MAX - 1 <= value <= INT32_MAX:
        return "%s %r is not an int32" % (what, value)
    return None
