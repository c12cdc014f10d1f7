"""The path executor on a kinematic model: unicycles with acceleration limits whose real speed is
the commanded one times a per-robot factor (the seed's weakness: robots are not equally fast)."""
import math

import pytest

from rosplan_multirobot.angles import HEADING_YAW
from rosplan_multirobot.execution.controller import FAILED, RUNNING, SUCCEEDED, ControllerGains, PathFollower
from rosplan_multirobot.execution.repair import DriveFailure
from rosplan_multirobot.execution.sync import PlanBoard, Step

RES = 0.5
RADIUS = 0.18


def centre(cell):
    return ((cell[0] + 0.5) * RES, (cell[1] + 0.5) * RES)


def steps_of(cells_headings, start=0):
    return [Step(start + i, x, y, h) for i, (x, y, h) in enumerate(cells_headings)]


class Unicycle:
    def __init__(self, cell, heading, speed_factor=1.0, accel=1.0):
        self.x, self.y = centre(cell)
        self.yaw = HEADING_YAW[heading]
        self.v = self.w = 0.0
        self.k = speed_factor
        self.accel = accel

    def step(self, v, w, dt):
        v, w = v * self.k, w * self.k
        self.v += max(-self.accel * dt, min(self.accel * dt, v - self.v))
        self.w += max(-4.0 * dt, min(4.0 * dt, w - self.w))
        self.yaw = math.atan2(math.sin(self.yaw + self.w * dt), math.cos(self.yaw + self.w * dt))
        self.x += self.v * math.cos(self.yaw) * dt
        self.y += self.v * math.sin(self.yaw) * dt

    @property
    def pose(self):
        return (self.x, self.y, self.yaw)


def run(paths, factors, until=120.0, dt=0.02, block_timeout=30.0):
    """Every robot follows its path against one shared board; returns followers, the smallest
    centre distance between any two robots, and the time all were done."""
    board = PlanBoard()
    for name, steps in paths.items():
        board.set_path(name, steps)
    bodies = {n: Unicycle(s[0].cell, s[0].heading, factors.get(n, 1.0)) for n, s in paths.items()}
    followers = {n: PathFollower(n, s, centre, board, block_timeout=block_timeout)
                 for n, s in paths.items()}
    t, gap = 0.0, float("inf")
    while t < until:
        for n, f in followers.items():
            tick = f.tick(bodies[n].pose, t)
            for s in tick.reached:
                board.report(n, s.step)
            bodies[n].step(tick.linear, tick.angular, dt)
        names = list(bodies)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                gap = min(gap, math.hypot(bodies[a].x - bodies[b].x, bodies[a].y - bodies[b].y))
        t += dt
        if all(f.status is not RUNNING for f in followers.values()):
            break
    return followers, bodies, gap, t


def test_single_robot_turns_and_reaches_goal_centre():
    path = steps_of([(1, 1, 0), (2, 1, 0), (2, 1, 1), (2, 2, 1), (2, 3, 1), (2, 3, 1)])
    followers, bodies, _, _ = run({"r1": path}, {})
    assert followers["r1"].status == SUCCEEDED
    gx, gy = centre((2, 3))
    assert math.hypot(bodies["r1"].x - gx, bodies["r1"].y - gy) < 0.06
    assert abs(bodies["r1"].yaw - math.pi / 2) < 0.1


def test_blockers_wait_for_earlier_robot_to_leave():
    board = PlanBoard()
    board.set_path("a", steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0)]))
    # b plans through (2, 1) at step 3, after a was there at step 1: waits for a's step 2.
    assert board.blockers("b", (2, 1), 3) == [("a", 2)]
    board.report("a", 1)
    assert board.blockers("b", (2, 1), 3) == [("a", 2)]
    board.report("a", 2)
    assert board.blockers("b", (2, 1), 3) == []
    # a is planned at (2, 1) only before step 3; a cell it never visits does not block.
    assert board.blockers("b", (5, 5), 3) == []


def test_follower_on_same_corridor_keeps_distance_when_leader_is_slow():
    # The leader is planned one step ahead of the follower along one row; the leader runs at 60 %
    # speed, the follower at 130 %: without synchronisation the follower would run into it.
    leader = steps_of([(2, 1, 0), (3, 1, 0), (4, 1, 0), (5, 1, 0), (6, 1, 0)])
    follower = steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0), (4, 1, 0), (5, 1, 0)], start=1)
    follower = [Step(0, 1, 1, 0)] + follower        # waits at (1, 1) during step 0 -> 1
    followers, _, gap, _ = run({"lead": leader, "follow": follower},
                               {"lead": 0.6, "follow": 1.3})
    assert followers["lead"].status == followers["follow"].status == SUCCEEDED
    assert gap > 2 * RADIUS


def test_unsynchronised_follower_would_collide():
    # Control for the test above: the same run with an empty board (no knowledge of the leader)
    # comes closer than two radii, so the synchronisation is what keeps them apart.
    leader = steps_of([(2, 1, 0), (3, 1, 0), (4, 1, 0), (5, 1, 0), (6, 1, 0)])
    follower = [Step(0, 1, 1, 0)] + steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0), (4, 1, 0),
                                               (5, 1, 0)], start=1)
    board = PlanBoard()
    lead_body, follow_body = Unicycle((2, 1), 0, 0.6), Unicycle((1, 1), 0, 1.3)
    f_lead = PathFollower("lead", leader, centre, PlanBoard())
    f_follow = PathFollower("follow", follower, centre, board)
    gap, t = float("inf"), 0.0
    while t < 30:
        for f, body in ((f_lead, lead_body), (f_follow, follow_body)):
            tick = f.tick(body.pose, t)
            body.step(tick.linear, tick.angular, 0.02)
        gap = min(gap, math.hypot(lead_body.x - follow_body.x, lead_body.y - follow_body.y))
        t += 0.02
    assert gap < 2 * RADIUS


def test_blocked_robot_fails_after_timeout_with_reason():
    # "gone" was planned through (3, 1) before r1 but never moves (a dead node).
    board_paths = {"gone": steps_of([(3, 1, 0), (4, 1, 0)]),
                   "r1": steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0)], start=0)}
    board_paths["r1"] = [Step(0, 1, 1, 0), Step(1, 2, 1, 0), Step(2, 2, 1, 0), Step(3, 3, 1, 0)]
    board = PlanBoard()
    board.set_path("gone", board_paths["gone"])
    body = Unicycle((1, 1), 0)
    f = PathFollower("r1", board_paths["r1"], centre, board, block_timeout=5.0)
    t = 0.0
    while t < 20 and f.status is RUNNING:
        tick = f.tick(body.pose, t)
        body.step(tick.linear, tick.angular, 0.02)
        t += 0.02
    assert f.status == FAILED
    assert "gone" in f.reason and "(3, 1)" in f.reason
    assert 5.0 < t < 9.0
    assert f.current.cell == (2, 1)          # it did move as far as it was allowed


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sim2_paths_with_speeds_perturbed_30_percent_keep_robots_apart(seed):
    nav = pytest.importorskip("rosplan_multirobot.nav.grid.batch")
    import os
    import random

    from rosplan_multirobot.nav.cells import Grid
    from rosplan_multirobot.nav.grid.motion import HeadingModel
    from rosplan_multirobot.world import load_world
    world = load_world(os.path.join(os.path.dirname(__file__), "..", "..", "worlds",
                                    "corridors.yaml"))
    model = HeadingModel(Grid.from_world(world))
    starts = [((1, 1), (9, 8)), ((1, 3), (9, 6)), ((1, 4), (9, 4)), ((1, 7), (9, 2)),
              ((9, 1), (1, 6)), ((9, 3), (1, 8)), ((9, 5), (1, 4)), ((9, 7), (1, 2))]
    agents = [nav.BatchAgent(s, g, 0 if s[0] == 1 else 2) for s, g in starts]
    order = [2, 3, 0, 4, 6, 5, 1, 7]
    result = nav.plan_batch(model, agents, order=order)
    assert result.success
    paths = {"robot%d" % (i + 1): [Step(t, x, y, h) for t, (x, y, h) in enumerate(p)]
             for i, p in enumerate(result.paths)}
    rng = random.Random(seed)
    factors = {n: rng.uniform(0.7, 1.3) for n in paths}
    followers, bodies, gap, t = run(paths, factors, until=200.0)
    assert all(f.status == SUCCEEDED for f in followers.values()), \
        {n: f.reason for n, f in followers.items()}
    for i, (_, g) in enumerate(starts):
        b = bodies["robot%d" % (i + 1)]
        assert math.hypot(b.x - centre(g)[0], b.y - centre(g)[1]) < 0.12   # a quarter cell, overshoot at 130 %
    assert gap > 2 * RADIUS


def test_a_new_path_resets_progress_to_its_first_step():
    # robot a finished its first path at step 10; its next path is planned from the base time
    # 3 of the reservations: the old progress 10 must not let b into a's cells at steps 3..5
    board = PlanBoard()
    board.set_path("a", [Step(9, 1, 1, 0), Step(10, 2, 1, 0)])
    board.report("a", 10, (2, 1))
    board.set_path("a", [Step(3, 2, 1, 1), Step(4, 2, 2, 1), Step(5, 2, 3, 1)])
    assert board.progress["a"] == 3
    assert board.blockers("b", (2, 2), 6) == [("a", 5)]


def test_a_report_not_on_the_current_path_is_ignored():
    board = PlanBoard()
    board.set_path("a", [Step(3, 2, 1, 1), Step(4, 2, 2, 1), Step(5, 2, 3, 1)])
    assert board.report("a", 10, (2, 1)) is False        # late report of the old path
    assert board.report("a", 4, (7, 7)) is False         # wrong cell for step 4
    assert board.progress["a"] == 3
    assert board.report("a", 4, (2, 2)) is True
    assert board.blockers("b", (2, 1), 6) == []          # a left (2, 1) when it reached step 4


def test_the_same_path_again_keeps_the_progress():
    board = PlanBoard()
    path = [Step(3, 2, 1, 1), Step(4, 2, 2, 1)]
    board.set_path("a", path)
    board.report("a", 4, (2, 2))
    board.set_path("a", list(path))
    assert board.progress["a"] == 4


def test_a_slow_control_loop_still_settles_its_turns():
    # At a high real-time factor the loop runs every 0.4 simulated seconds and sees a pose one
    # period old: with the full turn gain (4/s) the heading oscillates around the target and
    # never gets within tolerance. The capped gains must finish a 90-degree turn and a cell.
    board = PlanBoard()
    path = [Step(0, 1, 1, 0), Step(1, 1, 1, 1), Step(2, 1, 2, 1)]
    board.set_path("r", path)
    body = Unicycle((1, 1), 0)
    f = PathFollower("r", path, centre, board)
    _delayed_run(f, body, board, 0.4, until=60.0, age_known=False)
    assert f.status == SUCCEEDED, f.reason
    assert math.hypot(body.x - centre((1, 2))[0], body.y - centre((1, 2))[1]) < 0.15


def _drive_until(follower, body, board, until, stop, dt=0.02, t=0.0):
    """Tick one follower on `body` until stop(follower) or `until`; returns the time and the
    position of the body at each step the follower reported."""
    at_report = {}
    while t < until and not stop(follower):
        tick = follower.tick(body.pose, t)
        for s in tick.reached:
            board.report(follower.robot, s.step)
            at_report[s.step] = (body.x, body.y)
        body.step(tick.linear, tick.angular, dt)
        t += dt
    return t, at_report


def test_a_robot_that_reports_a_cell_driving_straight_on_has_left_the_cell_behind():
    # The report of a cell lets the next robot into the cell behind: by then the reporting
    # robot's disc must lie wholly in its new cell (it may still be short of the centre).
    board = PlanBoard()
    path = steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0), (4, 1, 0), (5, 1, 0)])
    board.set_path("r1", path)
    follower = PathFollower("r1", path, centre, board)
    _, at_report = _drive_until(follower, Unicycle((1, 1), 0, accel=4.0), board, 30.0,
                                lambda f: f.status is not RUNNING)
    assert follower.status == SUCCEEDED
    for step in (1, 2, 3):
        x, _ = at_report[step]
        cell_behind_edge = (path[step].x) * RES          # west edge of the reported cell
        assert x - RADIUS >= cell_behind_edge, (step, x)


def test_a_robot_held_after_driving_into_a_cell_settles_on_its_centre():
    # r1 drives straight on along a row; once it has reached (3, 1) a new path of "z" takes
    # (4, 1) first, and z never moves: r1 is held in (3, 1). It must not stand where the hold
    # began, short of the centre and near the robots around (3, 1), but drive on to the centre.
    board = PlanBoard()
    path = steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0), (4, 1, 0), (5, 1, 0)])
    board.set_path("r1", path)
    follower = PathFollower("r1", path, centre, board, block_timeout=100.0)
    body = Unicycle((1, 1), 0, accel=8.0)
    t, _ = _drive_until(follower, body, board, 30.0, lambda f: f.index >= 2)
    board.set_path("z", steps_of([(4, 1, 2), (4, 1, 2)]))
    _drive_until(follower, body, board, t + 5.0, lambda f: False, t=t)
    assert follower.status == RUNNING
    cx, _ = centre((3, 1))
    assert abs(body.x - cx) < 0.045, body.x


def test_a_stale_pose_is_not_driven_on():
    # A command holds until the next one: a follower fed the same old pose would keep the
    # robot at full speed through the cell where it has to stop. Older than max_pose_age, the
    # pose holds the robot; fresh again, it drives on.
    board = PlanBoard()
    path = steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0)])
    board.set_path("r1", path)
    follower = PathFollower("r1", path, centre, board)
    pose = Unicycle((1, 1), 0).pose
    assert follower.tick(pose, 0.0, 0.0).linear > 0.0
    stale = follower.tick(pose, 1.0, 1.0 - follower.max_pose_age - 0.05)
    assert stale.linear == 0.0 and stale.angular == 0.0 and stale.status is RUNNING
    assert follower.tick(pose, 1.1, 1.1).linear > 0.0


def test_the_age_of_the_pose_adds_to_the_loop_delay_that_caps_the_gains():
    board = PlanBoard()
    path = steps_of([(1, 1, 0), (2, 1, 0)])
    board.set_path("r1", path)
    fresh, aged = (PathFollower(n, path, centre, board) for n in ("r1", "r2"))
    pose = Unicycle((1, 1), 0).pose
    for k in range(5):
        fresh.tick(pose, 0.1 * k, 0.1 * k)
        aged.tick(pose, 0.1 * k, 0.1 * k - 0.2)
    assert fresh.gain_cap() == pytest.approx(0.5 / 0.1)
    assert aged.gain_cap() == pytest.approx(0.5 / 0.3)


def test_a_turn_brakes_for_its_heading_even_when_the_loop_is_slower_than_it_knows():
    # The loop runs every 0.15 s but sees a pose one period old without knowing it (a starved
    # node: twice the delay it measures); the drive brakes turns at 4 rad/s^2. Commanded
    # proportionally up to 2.5 rad/s, a 90-degree turn reached its heading still turning fast
    # and swung 39 degrees past it; slowed in time to stop within the braking and the delay it
    # knows, it swings past by less than 15 degrees.
    board = PlanBoard()
    path = [Step(0, 1, 1, 0), Step(1, 1, 1, 1), Step(2, 1, 2, 1)]
    board.set_path("r", path)
    body = Unicycle((1, 1), 0)
    f = PathFollower("r", path, centre, board)
    swing = [0.0]

    def watch(b):
        swing[0] = max(swing[0], b.yaw - math.pi / 2)

    _delayed_run(f, body, board, 0.15, until=20.0, on_step=watch, age_known=False)
    assert f.status == SUCCEEDED, f.reason
    assert swing[0] < math.radians(15), math.degrees(swing[0])


def _delayed_run(follower, body, board, period, until=30.0, on_step=None, age_known=True):
    """Tick `follower` every `period` s on the pose of one period before (a loaded loop; the
    odometry stamps say so when age_known), the command held in between; on_step(body) after
    every integration step."""
    t, seen = 0.0, body.pose
    while t < until and follower.status is RUNNING:
        tick = follower.tick(seen, t, max(0.0, t - period) if age_known else None)
        for s in tick.reached:
            board.report(follower.robot, s.step, s.cell)
        seen = body.pose
        for _ in range(10):
            body.step(tick.linear, tick.angular, period / 10)
            if on_step is not None:
                on_step(body)
        t += period
    return t


def test_a_stop_before_a_turn_brakes_within_what_the_drive_can_do():
    # A robot 30 % faster than nominal drives two cells east and turns north in the third.
    # The drive brakes at 1 m/s^2; the loop runs every 0.2 s and sees a pose one period old
    # without knowing it (a starved node). Slowing only in proportion to the distance left
    # (2/s x 0.3 m still asks for full speed), the robot stopped 9 cm past the centre, its
    # disc 4 cm from a robot in the next cell east.
    board = PlanBoard()
    path = steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0), (3, 1, 1), (3, 2, 1)])
    board.set_path("r", path)
    gains = ControllerGains(max_linear=0.65)
    follower = PathFollower("r", path, centre, board, gains=gains)
    body = Unicycle((1, 1), 0, accel=1.0)
    cx = centre((3, 1))[0]
    past = [0.0]

    def watch(b):
        if abs(b.yaw) < 0.2:                           # before the turn north
            past[0] = max(past[0], b.x - cx)

    _delayed_run(follower, body, board, 0.2, on_step=watch, age_known=False)
    assert follower.status is SUCCEEDED, follower.reason
    assert past[0] < 0.05, past[0]


@pytest.mark.parametrize("lapse_at", [0.35, 0.3, 0.25, 0.2, 0.15, 0.1, 0.05])
def test_a_command_that_lapses_before_a_stop_leaves_the_robot_within_its_overshoot(lapse_at):
    # The loop goes quiet `lapse_at` m before the centre of the cell where the robot stops (its
    # goal; a robot stands in the next): its last command holds 0.5 s, then the base brakes at
    # 1 m/s^2. At 100 robots on two cores that coasted a robot 15 cm past its stop, into the
    # robot standing in the next cell (their discs touch at 14.6 cm past the centre).
    board = PlanBoard()
    path = steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0)])
    board.set_path("r", path)
    follower = PathFollower("r", path, centre, board)
    body = Unicycle((1, 1), 0, accel=1.0)
    cx, t, dt = centre((3, 1))[0], 0.0, 0.01
    command, last = (0.0, 0.0), False
    while not last and t < 20.0:
        if round(t / dt) % 5 == 0:                      # a 20 Hz loop
            last = cx - body.x <= lapse_at              # its last tick: then it starves
            tick = follower.tick(body.pose, t)
            for st in tick.reached:
                board.report("r", st.step)
            command = (tick.linear, tick.angular)
        body.step(*command, dt)
        t += dt
    assert last
    lapsed = t - dt + 0.5
    while t < lapsed:                                   # the last command holds 0.5 s
        body.step(*command, dt)
        t += dt
    while body.v > 1e-6:                                # the watchdog: brake at 1 m/s^2
        body.step(0.0, 0.0, dt)
    past = body.x - cx
    assert past <= follower.gains.lapse_overshoot + 0.01, past


def test_a_robot_past_the_centre_of_its_turn_cell_backs_onto_it_before_turning():
    # Stopped 12 cm past the centre of (2, 1) heading east, with a turn north next: turning
    # there sends the robot diagonally at the walls of (2, 2); it must first back onto the
    # centre, and never reach on towards (3, 1).
    board = PlanBoard()
    path = [Step(0, 2, 1, 0), Step(1, 2, 1, 1), Step(2, 2, 2, 1)]
    board.set_path("r", path)
    follower = PathFollower("r", path, centre, board)
    body = Unicycle((2, 1), 0)
    body.x += 0.12
    cx = centre((2, 1))[0]
    at_turn, furthest = [], [body.x]

    def watch(b):
        furthest[0] = max(furthest[0], b.x)
        if not at_turn and abs(b.yaw) > 0.2:
            at_turn.append(b.x)

    _delayed_run(follower, body, board, 0.05, on_step=watch)
    assert follower.status is SUCCEEDED, follower.reason
    assert at_turn and abs(at_turn[0] - cx) < 0.045, at_turn
    assert furthest[0] < cx + 0.125, furthest[0]


def test_a_grid_path_that_starts_away_from_the_robot_is_not_driven():
    # a yield move planned for (1, 1), driven after the robot went on to (4, 1): following it
    # would drive the robot straight back across the cells between
    from rosplan_multirobot.execution.repair import DriveFailure
    board = PlanBoard()
    path = steps_of([(1, 1, 0), (1, 1, 1), (1, 2, 1)])
    board.set_path("r", path)
    follower = PathFollower("r", path, centre, board)
    tick = follower.tick(Unicycle((4, 1), 0).pose, 0.0)
    assert tick.status is FAILED and (tick.linear, tick.angular) == (0.0, 0.0)
    assert follower.failure is DriveFailure.OFF_START and tick.reached == []
    # a robot stopped between two cells stands within its start cell's reach: driven
    follower = PathFollower("r", path, centre, board)
    body = Unicycle((1, 1), 0)
    body.x += 0.2
    tick = follower.tick(body.pose, 0.0)
    assert tick.status is RUNNING and [s.step for s in tick.reached] == [0]


def test_a_robot_that_stands_in_the_next_cell_out_of_plan_order_holds_the_robot():
    # nav planned "late" through the crossing (8, 4) at step 3, before its planning took in
    # "early"'s report of standing there at step 4 (a base time that had passed): by the plan
    # order late goes first and nothing held it, so it drove into early. It is held as by a
    # robot parked in the way: released when early drives on, failed (for a repair) when not.
    early = steps_of([(6, 4, 0), (7, 4, 0), (8, 4, 0), (9, 4, 0)], start=2)
    late = steps_of([(8, 2, 1), (8, 3, 1), (8, 4, 1), (8, 5, 1)], start=1)
    for early_leaves in (2.0, None):
        board = PlanBoard()
        board.set_path("early", early)
        board.set_path("late", late)
        assert board.report("early", 4, (8, 4))
        assert board.blockers("late", (8, 4), 3) == [("early", math.inf)]
        body = Unicycle((8, 2), 1)
        follower = PathFollower("late", late, centre, board, block_timeout=30.0, parked_timeout=3.0)
        t, nearest = 0.0, math.inf
        while follower.status is RUNNING and t < 30.0:
            if early_leaves is not None and t >= early_leaves:
                board.report("early", 5, (9, 4))
            tick = follower.tick(body.pose, t)
            body.step(tick.linear, tick.angular, 0.02)
            if early_leaves is None or t < early_leaves:
                nearest = min(nearest, math.hypot(body.x - centre((8, 4))[0], body.y - centre((8, 4))[1]))
            t += 0.02
        assert nearest > 0.45               # never nearer the crossing than its own cell's centre
        if early_leaves is None:
            assert follower.status is FAILED and follower.failure is DriveFailure.PARKED_IN_THE_WAY
            assert "early, which stands there" in follower.reason
        else:
            assert follower.status is SUCCEEDED


def test_a_replaced_path_no_longer_blocks_the_cells_only_its_old_path_visited():
    board = PlanBoard()
    board.set_path("a", steps_of([(1, 1, 0), (2, 1, 0), (3, 1, 0)]))
    assert board.blockers("b", (2, 1), 5) == [("a", 2)]
    assert board.blockers("b", (3, 1), 5) == [("a", 3)]
    board.set_path("a", steps_of([(1, 1, 1), (1, 2, 1), (1, 3, 1), (2, 3, 0), (3, 3, 0)]))
    assert board.blockers("b", (2, 1), 5) == []
    assert board.blockers("b", (3, 1), 5) == []
    assert board.blockers("b", (1, 2), 5) == [("a", 2)]
    # the cell both paths visit is still held by the new path's visit
    assert board.blockers("b", (1, 1), 5) == [("a", 1)]
    assert board.blockers("a", (1, 2), 5) == []          # never by its own path
