"""Backend: what the rules every navigation backend shares (nav/core.py and its mixins) need
of a backend -- the state they keep and the hooks a backend implements with its own geometry
and search (nav/grid/navigator.py: cells and a space-time A*; nav/roadmap/navigator.py: timed
poses on a roadmap). A hook without a body raises NotImplementedError; the few with a default
(no complete search, snapshot = a copy of the table) say so.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, FrozenSet, List, Optional, Set, Tuple, Union

from .navigator import Ack, Cell, NavAnswer, Outcome, PathKind, PathStep, PlanRequest, Pose


@dataclass
class Found:
    """A backend's search result."""
    outcome: Outcome
    reason: str = ""
    blocking: Set[str] = field(default_factory=set)
    expansions: int = 0
    path: Any = None             # the backend's own form (grid: states; roadmap: trajectory)
    waited: int = 0

    @property
    def success(self) -> bool:
        return self.outcome is Outcome.PLANNED


class Backend:
    """The state the shared rules keep (set by NavigatorCore.__init__) and the backend's hooks."""
    path_kind: PathKind = PathKind.CELLS
    table: Any                   # the backend's reservation table (copy(), standing_robots)
    world: Any
    slots: Dict[Cell, Tuple[Cell, ...]]
    robot_radius: float
    _robots: Optional[FrozenSet[str]]
    _lock: threading.RLock
    _headings: Dict[str, int]
    _taken: Dict[str, Any]       # what a robot held before its latest plan
    # the current batch: yield moves planned so far (yielder -> the standing it had, and the
    # move's steps) and the robots whose paths were reserved in it
    _soft: Dict[str, Any]
    _yield_steps: Dict[str, List[PathStep]]
    _batch: Set[str]
    clock: Optional[Callable[[], float]]
    max_speed: float
    _since: Dict[str, Tuple[float, int]]
    _reported: Dict[str, int]
    _report_blockers: Tuple[str, ...]
    _doors: Dict[str, Any]
    _open: Set[str]
    doors_passable: bool

    def report_floor(self, robot: str) -> int:
        """The first step at which a new path may move `robot`: after the latest step it
        reported. The robot's heartbeat re-sends that report (cell, step) while it stands; were
        the new path, having left the cell, back on it at that step (a yield move that goes and
        comes back is), every board would take the old report as progress on the new path and
        let the robots behind drive into the cell the robot still stands on. Waiting at its
        start until then, the new path has the robot on that cell at that step: the old report
        says where it is."""
        return self._reported.get(robot, -1) + 1

    def _has_complete_search(self) -> bool:
        """Whether _complete_batch may help (default: the backend has none)."""
        return False

    def _complete_batch(self, requests: Dict[int, PlanRequest]) -> Union[Dict[int, NavAnswer], str]:
        """The batch planned by a complete search, from the current state: answers by request
        index (the state then holds their paths and the yield moves they report), or why there
        are none (the state may be left changed: the caller goes back). Default: no complete
        search."""
        return ""

    @property
    def base_time(self) -> int:
        raise NotImplementedError

    @property
    def step_seconds(self) -> float:
        """Planned seconds per step."""
        raise NotImplementedError

    def _blocked_cell(self, cell: Cell) -> bool:
        """A wall or a closed door."""
        raise NotImplementedError

    def _door_users(self, door: str) -> Set[str]:
        """The robots planned through the door's cells or standing in them."""
        raise NotImplementedError

    def _doors_changed(self) -> None:
        """A door opened or closed (self._open changed): update what the search uses."""

    def _snapshot(self) -> Any:
        """A copy of everything a batch attempt changes: the backend's reservation table (its
        `table`, which has copy()) and the headings."""
        return self.table.copy(), dict(self._headings)

    def _restore(self, snapshot: Any) -> None:
        """Go back to a snapshot (which stays usable for another restore)."""
        table, headings = snapshot
        self.table = table.copy()
        self._headings = dict(headings)
        self._taken = {}

    def _take(self, robot: str) -> Any:
        """Remove the robot's reservation and return it (None when it held none)."""
        raise NotImplementedError

    def _put_back(self, robot: str, taken: Any) -> None:
        raise NotImplementedError

    def _put_back_conflicts(self, robot: str, taken: Any) -> Set[str]:
        """The other robots whose paths or parkings `taken` (what _take returned for `robot`)
        would collide with were it put back now; standings are not counted (they yield)."""
        raise NotImplementedError

    def _start_holders(self, robot: str, start: Cell, start_step: int) -> Set[str]:
        """Other robots holding the start cell between the base time and the start step."""
        raise NotImplementedError

    def _search(self, r: PlanRequest, goal: Cell, start_step: int, overruled: Set[str],
                delay: int = 0) -> Found:
        """The backend's search from `start_step`; with `delay`, the path waits that many steps
        at its start first."""
        raise NotImplementedError

    def _reserve(self, robot: str, found: Found, overruled: Set[str]) -> None:
        raise NotImplementedError

    def _steps(self, robot: str, found: Found, start_step: int, heading: int) -> List[PathStep]:
        raise NotImplementedError

    def _standing_places(self, robot: str) -> Dict[str, Any]:
        """Standing robot (other than `robot`) -> its place in the backend's form."""
        raise NotImplementedError

    def _place_cell(self, place: Any) -> Cell:
        raise NotImplementedError

    def _place_covers(self, place: Any, goal: Cell) -> bool:
        """A robot standing at `place` is in the way of a robot parking on `goal`."""
        raise NotImplementedError

    def _reachable(self, r: PlanRequest, goal: Cell, still: List[Any]) -> bool:
        """The goal can be reached from the start around `still` places and the parked robots."""
        raise NotImplementedError

    def _near_static_path(self, r: PlanRequest, goal: Cell, standing: Dict[str, Any]) -> Set[str]:
        raise NotImplementedError

    def _crosses(self, found: Found, robot: str) -> bool:
        """The found path passes or parks where standing `robot` is."""
        raise NotImplementedError

    def _held_by_other(self, cell: Cell, robot: str) -> bool:
        """Another robot holds `cell` for good (parks or stands there)."""
        raise NotImplementedError

    def _used_by_other(self, cell: Cell, robot: str) -> bool:
        """Another robot's reservation (path, parking or standing) uses `cell`."""
        raise NotImplementedError

    def _users_of_place(self, robot: str) -> Set[str]:
        """Robots whose reservations use the place where `robot` stands."""
        raise NotImplementedError

    def _free_distance(self, r: PlanRequest) -> float:
        raise NotImplementedError

    def _stand(self, robot: str, pose: Pose) -> Set[str]:
        """Forced standing at `pose`; the robots whose reservations use that place."""
        raise NotImplementedError

    def _standing_step(self, robot: str, cell: Cell) -> PathStep:
        raise NotImplementedError

    def _progress(self, robot: str, cell: Cell, step: int) -> Ack:
        raise NotImplementedError

    def _cancel(self, robot: str) -> Ack:
        raise NotImplementedError

    def _travel(self, robot: str, from_step: int, to_step: int) -> float:
        """Metres the robot's reserved path covers between two of its steps."""
        raise NotImplementedError
