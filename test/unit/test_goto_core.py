"""The goto core (execution/goto.py) on simulated ports: a unicycle robot integrated at each control
tick, a nav that answers straight paths along a row (or refuses, or is slow), no ROS. What a goto
decides: drive and arrive, refuse a dispatch whose `from` the robot is not at (and recover its
location), repair a refused path, drop a stale yield move."""
import math
import threading
from typing import Any, Callable, List, Optional, Sequence, Tuple

from rosplan_multirobot.execution.controller import ControllerGains
from rosplan_multirobot.execution.goto import GotoCore, GotoSettings, PlanAnswer, Standing
from rosplan_multirobot.execution.repair import DriveFailure, RepairPolicy
from rosplan_multirobot.execution.sync import PlanBoard, Step
from rosplan_multirobot.nav.navigator import Outcome, PathKind
from rosplan_multirobot.world import load_world

WORLD = """name: row
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "#######"
  - "#.....#"
  - "#######"
waypoints:
  a: [1, 1]
  b: [3, 1]
  c: [5, 1]
"""
DT = 0.05


class Goal:
    def __init__(self, action_id: int = 7) -> None:
        self.action_id = action_id
        self.cancelled = threading.Event()

    def wait(self, seconds: float) -> bool:
        return not self.cancelled.is_set()


class SimPorts:
    """A robot on the row: commands integrate its pose every tick; nav plans straight along y."""

    def __init__(self, world: Any, start: str, refusals: int = 0) -> None:
        self.world = world
        x, y = world.cell_center(world.waypoints[start])
        self.pose_now = (x, y, 0.0)
        self.t = 0.0
        self.cmd = (0.0, 0.0)
        self.refusals = refusals         # the first requests nav refuses
        self.requests: List[Tuple[Tuple[int, int], Tuple[int, int]]] = []
        self.parked: List[Tuple[float, float, float]] = []
        self.paths: List[int] = []
        self.logs: List[Tuple[str, str]] = []

    def now(self) -> float:
        return self.t

    def wall(self) -> float:
        return self.t

    def shutdown(self) -> bool:
        return self.t > 120.0

    def pose(self) -> Tuple[Optional[Tuple[float, float, float]], Optional[float]]:
        return self.pose_now, self.t

    def current_pose(self, timeout: float = 5.0) -> Optional[Tuple[float, float, float]]:
        return self.pose_now

    def pose_at_rest(self, timeout: float = 3.0) -> Optional[Tuple[float, float, float]]:
        return self.pose_now

    def plan(self, start: Tuple[int, int], heading: int, goal: Tuple[int, int]) -> PlanAnswer:
        self.requests.append((start, goal))
        if self.refusals > 0:
            self.refusals -= 1
            return PlanAnswer(outcome=Outcome.BLOCKED, failure=DriveFailure.NO_PATH, why="no path: blocked")
        direction = 1 if goal[0] >= start[0] else -1
        cells = [(x, start[1]) for x in range(start[0], goal[0] + direction, direction)]
        base = int(self.t / 0.5) + 1
        steps = [Step(base + i, x, y, 0 if direction > 0 else 2, time=float(i)) for i, (x, y) in enumerate(cells)]
        return PlanAnswer(steps=steps, wire=list(steps), reserved=True)

    def park(self, pose: Tuple[float, float, float]) -> Tuple[bool, Optional[Standing]]:
        self.parked.append(pose)
        cell = self.world.cell_of(pose[0], pose[1])
        return True, Standing(Step(0, cell[0], cell[1], 0), "standing")

    def publish_path(self, action_id: int, wire: Sequence[Any]) -> None:
        self.paths.append(action_id)

    def command(self, linear: float, angular: float) -> None:
        self.cmd = (linear, angular)

    def report(self, step: Optional[Step]) -> None:
        pass

    def merge_reservations(self, board: PlanBoard, lock: threading.Lock) -> None:
        pass

    def settle(self) -> None:
        pass

    def ticker(self) -> Callable[[], None]:
        def tick() -> None:
            x, y, yaw = self.pose_now
            v, w = self.cmd
            self.pose_now = (x + v * math.cos(yaw) * DT, y + v * math.sin(yaw) * DT, yaw + w * DT)
            self.t += DT
        return tick

    def path_kind(self) -> PathKind:
        return PathKind.CELLS

    def log(self, level: str, text: str) -> None:
        self.logs.append((level, text))


def make(tmp_path: Any, start: str = "a", refusals: int = 0) -> Tuple[GotoCore, SimPorts, Any]:
    path = tmp_path / "row.yaml"
    path.write_text(WORLD)
    world = load_world(str(path))
    ports = SimPorts(world, start, refusals)
    settings = GotoSettings(ControllerGains(max_linear=0.5, max_angular=2.5), tolerance=0.25,
                            policy=RepairPolicy(max_attempts=4))
    return GotoCore("robot1", world, settings, ports, start), ports, world


def test_a_goto_drives_to_the_target_and_records_it(tmp_path: Any) -> None:
    core, ports, world = make(tmp_path)
    moved: List[str] = []
    ok, why = core.goto(Goal(), "a", "c", 0.0, 10.0, lambda where, _: moved.append(where))
    assert (ok, why) == (True, "")
    assert world.cell_of(ports.pose_now[0], ports.pose_now[1]) == world.waypoints["c"]
    assert core.location == "c" and moved == [] and ports.paths == [7]
    assert ports.cmd == (0.0, 0.0)      # stopped at the end


def test_a_dispatch_from_elsewhere_is_refused_and_the_location_recovered(tmp_path: Any) -> None:
    core, ports, _ = make(tmp_path, start="b")
    moved: List[Tuple[str, str]] = []
    ok, why = core.goto(Goal(), "a", "c", 0.0, 10.0, lambda where, w: moved.append((where, w)))
    assert not ok and why == "robot robot1 is not at a (the dispatch's from): it is at b"
    assert [m[0] for m in moved] == ["b"] and core.location == "b"
    assert ports.requests == []         # nothing was planned


def test_a_refused_path_is_repaired_by_asking_again(tmp_path: Any) -> None:
    core, ports, world = make(tmp_path, refusals=2)
    ok, _ = core.goto(Goal(), "a", "b", 0.0, 0.0, lambda where, _: None)
    assert ok and len(ports.requests) == 3
    assert ports.parked == []          # a refused path left the robot where nav holds it
    assert sum(1 for level, text in ports.logs if level == "warn" and "local repair" in text) == 2


def test_the_repair_gives_up_after_the_attempts_and_recovers(tmp_path: Any) -> None:
    core, ports, _ = make(tmp_path, refusals=10)
    moved: List[str] = []
    ok, why = core.goto(Goal(), "a", "b", 0.0, 0.0, lambda where, _: moved.append(where))
    assert not ok and why.startswith("no path: blocked (")
    assert len(ports.requests) == 4 and moved == ["a"] and core.location == "a"


def test_a_yield_move_older_than_the_robot_s_latest_path_is_dropped(tmp_path: Any) -> None:
    core, ports, world = make(tmp_path)
    core.goto(Goal(), "a", "b", 0.0, 0.0, lambda where, _: None)
    steps = [Step(0, 3, 1, 0), Step(1, 4, 1, 0)]
    core.on_yield("robot1", steps, steps, stamp=core.reserved_at - 1.0)
    assert core.yield_pending()
    before = ports.pose_now
    core.drive_pending_yield()
    assert ports.pose_now == before and not core.yield_pending()
    assert any("dropped" in text for _, text in ports.logs)


def test_another_robot_s_yield_goes_on_the_board_only(tmp_path: Any) -> None:
    core, ports, _ = make(tmp_path)
    steps = [Step(0, 3, 1, 0)]
    core.on_yield("robot2", steps, steps, stamp=1.0)
    assert not core.yield_pending() and "robot2" in core.board.paths


def test_no_odometry_at_the_from_check_refuses_without_recovering(tmp_path: Any) -> None:
    core, ports, _ = make(tmp_path)
    ports.current_pose = lambda timeout=5.0: None     # type: ignore[method-assign]
    moved: List[str] = []
    ok, why = core.goto(Goal(), "a", "b", 0.0, 0.0, lambda where, _: moved.append(where))
    assert (ok, why, moved) == (False, "no odometry on odom", [])
    assert ports.requests == []


class FrozenOdometry(SimPorts):
    """The robot moves with its commands, but its odometry stops coming between two sim times
    (a starved odometry callback): pose() gives the last pose and its old stamp meanwhile."""

    def __init__(self, world: Any, start: str, frozen: Tuple[float, float]) -> None:
        super().__init__(world, start)
        self.frozen = frozen
        self.seen: Optional[Tuple[Tuple[float, float, float], float]] = None
        self.while_stale: List[Tuple[float, Tuple[float, float], Tuple[float, float, float]]] = []

    def pose(self) -> Tuple[Optional[Tuple[float, float, float]], Optional[float]]:
        if self.seen is None or not self.frozen[0] <= self.t < self.frozen[1]:
            self.seen = (self.pose_now, self.t)
        return self.seen

    def command(self, linear: float, angular: float) -> None:
        super().command(linear, angular)
        assert self.seen is not None
        if self.t - self.seen[1] > 0.25:
            self.while_stale.append((self.t, (linear, angular), self.pose_now))


def test_a_robot_on_stale_odometry_stops_holds_and_drives_on_when_it_is_fresh(tmp_path: Any) -> None:
    # odometry silent from 1 s to 4 s of a drive a -> c (4 s at 0.5 m/s): the robot stops once it
    # is older than ~max_pose_age (0.25 s), stands still, says so once, and arrives afterwards
    core, _, world = make(tmp_path)
    ports = FrozenOdometry(world, "a", (1.0, 4.0))
    core.ports = ports
    ok, why = core.goto(Goal(), "a", "c", 0.0, 10.0, lambda where, _: None)
    assert (ok, why) == (True, "")
    assert world.cell_of(ports.pose_now[0], ports.pose_now[1]) == world.waypoints["c"]
    held = ports.while_stale
    assert held and held[0][0] < 1.35 and held[-1][0] > 3.9       # the whole episode
    assert all(cmd == (0.0, 0.0) for _, cmd, _ in held)
    assert held[-1][2] == held[0][2]                                # it stood where it stopped
    stale = [text for level, text in ports.logs if "odometry on odom" in text]
    assert len(stale) == 2, stale                                   # once when held, once freed
    assert "s old (~max_pose_age 0.25 s): the robot stops" in stale[0] and "fresh again" in stale[1]
    assert [level for level, text in ports.logs if "odometry on odom" in text] == ["warn", "info"]


def test_a_yield_move_wakes_the_worker_and_an_action_ending_with_one_pending_wakes_it_again(tmp_path: Any) -> None:
    core, ports, world = make(tmp_path)
    assert not core.yield_ready.is_set()
    tick = ports.ticker()

    def yield_arrives_while_driving() -> None:
        if not core.yield_pending() and core.yield_ready.is_set() is False and ports.t > 0.5:
            core.take_yield([Step(0, 0, 0, 0)], [], 1.0)
            assert core.yield_ready.is_set()
            core.yield_ready.clear()    # the worker woke, found the robot busy and waits again
        tick()
    ports.ticker = lambda: yield_arrives_while_driving  # type: ignore[method-assign]
    assert core.goto(Goal(), None, "b", 0.0, 0.0, lambda where, why: None)[0]
    assert core.yield_pending()
    assert core.yield_ready.is_set(), "the ended action must wake the worker for the pending yield"
