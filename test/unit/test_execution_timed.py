"""Timed-pose execution (roadmap backend): the ordering rule of execution/timed_sync.py and the
follower of execution/timed.py on the kinematic unicycles of test_execution (robots 30 % slower
or faster than planned)."""
import math
import os

import pytest
from test_execution import RADIUS, Unicycle

from rosplan_multirobot.execution.controller import RUNNING, SUCCEEDED
from rosplan_multirobot.execution.repair import DriveFailure
from rosplan_multirobot.execution.sync import PlanBoard, Step
from rosplan_multirobot.execution.timed import TimedPathFollower
from rosplan_multirobot.execution.timed_sync import mid_segment_step, timed_blockers, without_mutual_waits

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def timed(poses, tick=0.2):
    """Steps of a timed-pose path from (step, x, y, yaw); time counts from the first pose."""
    first = poses[0][0]
    return [Step(s, int(x // 0.5), int(y // 0.5), 0, 0, (s - first) * tick, (x, y, yaw))
            for s, x, y, yaw in poses]


# robot "a" drives east along y = 1 from step 10 to 50 (4 m at 0.5 m/s), at x = 2 at step 30;
# robot "b" crosses that line going north at x = 2 at step 15 (the plans stay > 1 m apart).
A = timed([(10, 0.0, 1.0, 0.0), (30, 2.0, 1.0, 0.0), (50, 4.0, 1.0, 0.0)])
B_EARLY = timed([(0, 2.0, -0.5, math.pi / 2), (10, 2.0, 0.5, math.pi / 2),
                 (20, 2.0, 1.5, math.pi / 2), (30, 2.0, 2.5, math.pi / 2)])


D = 0.44   # the follower's default sync distance


def board_with(**paths):
    board = PlanBoard()
    for name, steps in paths.items():
        board.set_path(name, steps)
    return board


def test_a_robot_crossing_earlier_must_pass_first():
    # b's plan is at the crossing (2, 1) at step 15, a's at step 30: a waits at its first pose
    # until b is more than D past the crossing (step 15 + 4.2)
    board = board_with(a=A, b=B_EARLY)
    blockers = timed_blockers(board, "a", A[0], A[1], D)
    assert [name for name, _ in blockers] == ["b"]
    assert 18.5 < blockers[0][1] < 19.5
    # b reports its pose of step 20 (0.5 m north of a's line) but may still be a tick short of
    # it (within D of the line): a waits; one report later b is surely past, a may go
    board.report("b", 20)
    assert [name for name, _ in timed_blockers(board, "a", A[0], A[1], D)] == ["b"]
    board.report("b", 21)
    assert timed_blockers(board, "a", A[0], A[1], D) == []


def test_a_robot_crossing_later_waits_for_me_not_i_for_it():
    board = board_with(a=A, b=B_EARLY)
    # b's segment from step 10 to 20 crosses a's line at step 15, before a gets there at 30
    assert timed_blockers(board, "b", B_EARLY[1], B_EARLY[2], D) == []


def test_a_robot_parked_at_its_goal_asks_nothing():
    parked = timed([(0, 2.0, 0.5, 0.0)])
    board = board_with(a=A, b=parked)
    assert timed_blockers(board, "a", A[0], A[1], D) == []


def test_a_robot_far_away_is_no_blocker():
    far = timed([(0, 2.0, 4.0, 0.0), (20, 4.0, 4.0, 0.0)])
    board = board_with(a=A, c=far)
    assert timed_blockers(board, "a", A[0], A[1], D) == []


def run(paths, factors, until=200.0, dt=0.02, sync_distance=D, block_timeout=60.0,
        watch=None, period=None, delay=0.0, pose_delay=0.0, starts=None, **follower_options):
    """Every robot follows its path on one board; `watch(name, body, follower)` sees every
    tick. With `period`, the followers tick only that often (the command holds in between)
    and what they reach reaches the board `delay` s later: the ROS loop and topic. With
    `pose_delay`, each tick sees the pose of that many s before, stamped then (odometry late).
    Returns followers, bodies, the smallest centre distance and (step, t) reached."""
    board = board_with(**paths)
    bodies = {}
    for n, s in paths.items():
        u = Unicycle((0, 0), 0, factors.get(n, 1.0))
        u.x, u.y, u.yaw = (starts or {}).get(n, s[0].pose)
        bodies[n] = u
    followers = {n: TimedPathFollower(n, s, board, block_timeout=block_timeout,
                                      sync_distance=sync_distance, **follower_options)
                 for n, s in paths.items()}
    reached = {n: [] for n in paths}
    commands = {n: (0.0, 0.0) for n in paths}
    pending = []                       # (due, robot, step, cell)
    history = {n: [] for n in paths}   # (t, pose) of each body, for late odometry
    every = 1 if period is None else max(1, int(round(period / dt)))
    t, gap, k = 0.0, float("inf"), 0
    while t < until:
        for _, n, step, cell in [p for p in pending if p[0] <= t]:
            board.report(n, step, cell)
        pending = [p for p in pending if p[0] > t]
        for n, f in followers.items():
            history[n].append((t, bodies[n].pose))
            if k % every == 0:
                if pose_delay > 0.0:
                    seen = [h for h in history[n] if h[0] <= t - pose_delay + 1e-9]
                    stamp, pose = seen[-1] if seen else history[n][0]
                    tick = f.tick(pose, t, stamp)
                else:
                    tick = f.tick(bodies[n].pose, t)
                for s in tick.reached:
                    pending.append((t + delay, n, s.step, s.cell))
                    reached[n].append((s.step, t))
                commands[n] = (tick.linear, tick.angular)
                if delay <= 0.0:               # reported at once, as before the loop went on
                    for _, m, step, cell in pending:
                        board.report(m, step, cell)
                    pending = []
            bodies[n].step(*commands[n], dt)
            if watch:
                watch(n, bodies[n], f)
        names = sorted(bodies)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                gap = min(gap, math.hypot(bodies[a].x - bodies[b].x, bodies[a].y - bodies[b].y))
        t += dt
        k += 1
        if all(f.status is not RUNNING for f in followers.values()):
            break
    return followers, bodies, gap, reached


def test_one_robot_follows_its_timed_poses_on_time():
    path = timed([(0, 0.0, 1.0, 0.0), (20, 2.0, 1.0, 0.0), (30, 2.0, 1.0, math.pi / 2),
                  (40, 2.0, 2.0, math.pi / 2)])
    followers, bodies, _, reached = run({"a": path}, {})
    assert followers["a"].status == SUCCEEDED
    assert [s for s, _ in reached["a"]] == [0, 20, 30, 40]
    assert math.hypot(bodies["a"].x - 2.0, bodies["a"].y - 2.0) < 0.08
    # planned arrival at 8 s; the acceleration limit costs a little
    assert 8.0 <= reached["a"][-1][1] < 9.5


def test_a_slow_robot_is_waited_for_at_the_crossing():
    # b is planned through the crossing first but is 40 % slower: a holds until b passed
    followers, _, gap, _ = run({"a": A, "b": B_EARLY}, {"b": 0.6})
    assert all(f.status == SUCCEEDED for f in followers.values())
    assert followers["a"].total_blocked > 0.5
    assert gap > 2 * RADIUS + 0.05


def test_without_the_rule_the_slow_robot_is_hit():
    """The test can fail: with the rule switched off the same plans collide."""
    _, _, gap, _ = run({"a": A, "b": B_EARLY}, {"b": 0.6}, sync_distance=0.0)
    assert gap < 2 * RADIUS


def sim2_timed_paths(tmp_path):
    pytest.importorskip("ompl")
    from test_roadmap import SAFETY, plan_sim2

    from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator
    from rosplan_multirobot.world import load_world
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    nav = RoadmapNavigator(world, cache=RoadmapCache(str(tmp_path)), safety_distance=SAFETY)
    answers = plan_sim2(nav, world)
    assert all(a.success for a in answers.values())
    return {r: [Step(s.step, s.x, s.y, s.heading, s.move, s.time, s.pose) for s in a.steps]
            for r, a in answers.items()}


FACTORS = {"robot1": 1.3, "robot2": 0.7, "robot3": 1.15, "robot4": 0.85, "robot5": 0.7,
           "robot6": 1.3, "robot7": 0.925, "robot8": 1.225}   # sim2.launch's +-30 %


def test_sim2_batch_plan_with_a_slow_loop_and_late_reports_keeps_robots_apart(tmp_path):
    """nav_multirobot's batch plan for sim2 as the ROS stack drives it: a 10 Hz loop and
    progress 0.1 s late. Without braking before stops and clean turns, robot6 swung past its
    heading at a turn and drove into robot5 parked at its goal (0.31 m between centres)."""
    pytest.importorskip("ompl")
    from seed_sims import SIM2

    from rosplan_multirobot.nav.roadmap import PlanRequest, RoadmapCache, RoadmapNavigator
    from rosplan_multirobot.world import load_world
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    nav = RoadmapNavigator(world, cache=RoadmapCache(str(tmp_path)), safety_distance=0.46)
    heading = {r: 0 if s[0] == 1 else 2 for r, (s, _) in SIM2.items()}
    for r, (s, _) in SIM2.items():
        nav.park_on(r, s, heading[r])
    robots = sorted(SIM2)
    answers = nav.plan_batch([PlanRequest(r, SIM2[r][0], heading[r], SIM2[r][1]) for r in robots])
    paths = {r: [Step(s.step, s.x, s.y, s.heading, s.move, s.time, s.pose) for s in a.steps]
             for r, a in zip(robots, answers, strict=True)}
    followers, _, gap, _ = run(paths, FACTORS, period=0.1, delay=0.1)
    assert {n: f.status for n, f in followers.items()} == {n: SUCCEEDED for n in FACTORS}
    assert gap > 2 * RADIUS + 0.02


def test_sim2_roadmap_paths_with_speeds_perturbed_keep_robots_apart(tmp_path):
    followers, _, gap, _ = run(sim2_timed_paths(tmp_path), FACTORS)
    assert {n: f.status for n, f in followers.items()} == {n: SUCCEEDED for n in FACTORS}
    assert gap > 2 * RADIUS + 0.025     # the rule keeps D apart, less the tracking errors


LEADER = timed([(0, 1.0, 1.0, 0.0), (40, 5.0, 1.0, 0.0)])


def test_mid_segment_step_interpolates_the_tick():
    here = mid_segment_step(LEADER[0], LEADER[1], 2.0, (1.5, 1.0, 0.0))
    assert here.step == pytest.approx(10.0) and here.pose == (1.5, 1.0, 0.0)


def test_no_robot_waits_on_itself_or_on_a_robot_held_by_it():
    # a's path on the board under its own name must not block a
    board = board_with(a=A, b=B_EARLY)
    assert all(name != "a" for name, _ in timed_blockers(board, "a", A[0], A[1], D))
    # b (progress 0, crossing a's line at step 15) would wait for nothing; make a held by b and
    # b held by a: b planned through the crossing later than a's path there -> mutual edge dropped
    b_late = timed([(0, 2.0, -0.5, math.pi / 2), (40, 2.0, 1.5, math.pi / 2)])
    board = board_with(b=b_late)
    blockers = [("b", 31.0)]
    assert without_mutual_waits(board, "a", A, A[0].step, blockers, D) == []
    # b far away and not held by a: the wait stays
    board = board_with(b=timed([(0, 2.0, 4.0, 0.0), (20, 4.0, 4.0, 0.0)]))
    assert without_mutual_waits(board, "a", A, A[0].step, blockers, D) == blockers
    # and a robot never keeps itself as a blocker
    assert without_mutual_waits(board, "a", A, A[0].step, [("a", 12.0)], D) == []


# a's drive along y = 1 with a pose every tick (as the roadmap backend sends it); b, planned
# through the crossing at x = 2 long before a, never moves
A_DENSE = timed([(10 + k, 0.1 * k, 1.0, 0.0) for k in range(41)])


def furthest_x_while_held(deceleration):
    furthest = {"x": 0.0, "held_at": None}

    def watch(name, body, follower):
        if name == "a" and follower.blocked_since is not None:
            furthest["held_at"] = follower.steps[follower.index].pose[0]
            furthest["x"] = max(furthest["x"], body.x)
    followers, _, _, _ = run({"a": A_DENSE, "b": B_EARLY}, {"a": 1.3, "b": 0.0}, until=15.0,
                             watch=watch, deceleration=deceleration)
    assert followers["a"].status is RUNNING and furthest["held_at"] is not None
    return furthest["x"] - furthest["held_at"]


def test_a_fast_robot_stops_on_the_pose_where_it_is_held_not_past_it():
    # held before the crossing (b's trajectory within D of a's next pose); at 0.65 m/s the
    # drive needs ~0.2 m to stop: the follower brakes in time, within its arrive tolerance
    assert furthest_x_while_held(deceleration=0.7) < 0.08
    # the test can fail: a follower that counts on stopping at once overshoots
    assert furthest_x_while_held(deceleration=1e6) > 0.12


def test_a_turn_on_the_spot_ends_on_the_planned_heading_and_the_drive_after_it_stays_on_line():
    path = timed([(0, 0.0, 1.0, 0.0), (20, 2.0, 1.0, 0.0), (24, 2.0, 1.0, math.pi / 2),
                  (34, 2.0, 2.0, math.pi / 2)])
    worst = {"yaw": 0.0, "off_line": 0.0}

    def watch(name, body, follower):
        if follower.index >= 1:
            worst["yaw"] = max(worst["yaw"], body.yaw)
        if follower.index >= 2:
            worst["off_line"] = max(worst["off_line"], abs(body.x - 2.0))
    followers, _, _, _ = run({"a": path}, {}, watch=watch)
    assert followers["a"].status == SUCCEEDED
    assert worst["yaw"] < math.pi / 2 + 0.1        # the turn does not swing past the heading
    assert worst["off_line"] < 0.06                # so the drive north stays near its line


@pytest.mark.parametrize("factor", [0.7, 1.0, 1.3])
def test_a_robot_turns_on_the_planned_corner_so_the_drive_after_it_keeps_to_its_line(factor):
    """Where the plan turns on the spot the robot first comes within 2 cm of the pose: reached
    8 cm short, it turned there and drove the next edge 7 cm beside its line (the plan keeps
    3 cm from a rack corner)."""
    path = timed([(0, 0.0, 1.0, 0.0), (20, 2.0, 1.0, 0.0), (24, 2.0, 1.0, math.pi / 2),
                  (34, 2.0, 2.0, math.pi / 2)])
    worst = {"off_line": 0.0}

    def watch(name, body, follower):
        if follower.index >= 2:
            worst["off_line"] = max(worst["off_line"], abs(body.x - 2.0))
    followers, _, _, _ = run({"a": path}, {"a": factor}, watch=watch, period=0.05, delay=0.1)
    assert followers["a"].status == SUCCEEDED
    assert worst["off_line"] < 0.03


def test_a_path_that_starts_away_from_the_robot_is_not_driven():
    # a yield move planned when the robot stood at (0, 1), driven after it went on to (3, 1):
    # tracking it would drive the robot straight back across whatever stands between
    from rosplan_multirobot.execution.controller import FAILED
    from rosplan_multirobot.execution.repair import DriveFailure
    stale = timed([(0, 0.0, 1.0, 0.0), (10, 1.0, 1.0, 0.0)])
    follower = TimedPathFollower("a", stale, board_with(a=stale))
    tick = follower.tick((3.0, 1.0, 0.0), 0.0)
    assert tick.status == FAILED and (tick.linear, tick.angular) == (0.0, 0.0)
    assert follower.failure is DriveFailure.OFF_START
    assert tick.reached == []           # nothing reported: the robot is not on this path
    # from where it starts (within the robot's cell), the same path is driven
    follower = TimedPathFollower("a", stale, board_with(a=stale))
    tick = follower.tick((0.2, 1.1, 0.0), 0.0)
    assert tick.status == RUNNING and [s.step for s in tick.reached] == [0]


def test_a_pose_just_behind_the_robot_is_reached_backwards_not_driven_away_from():
    # the drive ends where the plan turns on the spot (reached within turn_tolerance); the robot
    # coasted 6 cm past it, facing on: it settles back onto it (before, the speed took the sign
    # of the turn's angle: the robot turned its back to the pose and drove away from it)
    path = timed([(0, 1.0, 1.0, 0.0), (10, 2.0, 1.0, 0.0), (15, 2.0, 1.0, -math.pi / 2),
                  (25, 2.0, 0.5, -math.pi / 2)])
    follower = TimedPathFollower("a", path, board_with(a=path))
    follower._started, follower.moving, follower.plan_time = True, True, path[1].time
    body = Unicycle((0, 0), 0)
    body.x, body.y, body.yaw = 2.06, 1.0, 0.0
    farthest = 0.0
    for k in range(100):
        tick = follower.tick(body.pose, k * 0.05)
        if follower.index >= 1:
            break
        body.step(tick.linear, tick.angular, 0.05)
        farthest = max(farthest, math.hypot(body.x - 2.0, body.y - 1.0))
    assert follower.index >= 1, "the pose where the plan turns is never reached"
    assert farthest < 0.065 and math.hypot(body.x - 2.0, body.y - 1.0) < 0.02


def test_a_robot_is_done_only_within_a_few_centimetres_of_its_last_pose():
    # 6 cm short of its goal: reached (reported), but settled on before the path is done --
    # robots on neighbouring slots are planned 0.5 m apart, 0.14 m more than two discs
    path = timed([(0, 1.0, 1.0, 0.0), (10, 2.0, 1.0, 0.0)])
    follower = TimedPathFollower("a", path, board_with(a=path))
    follower._started, follower.index = True, 1
    body = Unicycle((0, 0), 0)
    body.x, body.y, body.yaw = 1.94, 1.0, 0.0
    tick = follower.tick(body.pose, 0.0)
    assert tick.status == RUNNING and tick.linear > 0.0
    for k in range(1, 200):
        body.step(tick.linear, tick.angular, 0.05)
        tick = follower.tick(body.pose, k * 0.05)
        if tick.status != RUNNING:
            break
    assert follower.status == SUCCEEDED
    assert math.hypot(body.x - 2.0, body.y - 1.0) < 0.03


@pytest.mark.parametrize("factor", [1.0, 1.3])
def test_a_robot_whose_odometry_comes_late_still_turns_on_the_planned_corner(factor):
    """Odometry 0.2 s old (the loaded machine): a robot reaching a turn at 0.45 m/s is 9 cm
    further than its pose says. It started the turn 12 cm past the corner of the north aisle,
    6 mm from a robot kept 0.46 m from the corner. The follower counts the pose's age."""
    path = timed([(0, 0.0, 1.0, 0.0), (20, 2.0, 1.0, 0.0), (24, 2.0, 1.0, math.pi / 2),
                  (34, 2.0, 2.0, math.pi / 2)])
    worst = {"past": 0.0, "off_line": 0.0}

    def watch(name, body, follower):
        worst["past"] = max(worst["past"], body.x - 2.0)
        if follower.index >= 2:
            worst["off_line"] = max(worst["off_line"], abs(body.x - 2.0))
    followers, _, _, _ = run({"a": path}, {"a": factor}, watch=watch, period=0.05, delay=0.1,
                             pose_delay=0.2)
    assert followers["a"].status == SUCCEEDED
    assert worst["past"] < 0.03 and worst["off_line"] < 0.03, worst


def test_a_robot_ahead_of_its_poses_on_a_straight_run_does_not_drive_back_to_them():
    """A robot stopped 0.2 m past its pose (its odometry had been held) turned round to settle
    on it and drove back into the robot following it."""
    path = timed([(k, 0.1 * k, 1.0, 0.0) for k in range(31)])
    worst = {"furthest": 0.25, "back": 0.0}

    def watch(name, body, follower):
        worst["furthest"] = max(worst["furthest"], body.x)
        worst["back"] = max(worst["back"], worst["furthest"] - body.x)
    followers, bodies, _, _ = run({"a": path}, {}, watch=watch, period=0.05, delay=0.1,
                                  starts={"a": (0.25, 1.0, 0.0)})
    assert followers["a"].status == SUCCEEDED
    assert worst["back"] < 0.02, worst


def test_a_robot_behind_a_moving_one_waits_until_that_one_is_surely_past():
    """b reported pose 20 (x = 2.0) but may still be up to its arrive tolerance short of it.
    a's drive to x = 1.54, 0.46 m behind the reported pose, waits for b to report one more pose
    (robot1 followed robot2 down an aisle 0.44 m behind the poses robot2 reported, touching it)."""
    b = timed([(k, 0.1 * k, 1.0, 0.0) for k in range(41)])
    a = timed([(30, 1.44, 1.0, 0.0), (31, 1.54, 1.0, 0.0)])
    board = board_with(a=a, b=b)
    board.report("b", 20)
    waits = timed_blockers(board, "a", a[0], a[1], D)
    assert [name for name, _ in waits] == ["b"] and 19.0 < waits[0][1] < 21.0
    board.report("b", 22)                                                # b has moved on
    assert timed_blockers(board, "a", a[0], a[1], D) == []


def test_a_robot_already_where_the_plan_has_me_first_holds_me_out_of_plan_order():
    # b is planned across a's line at step 15, a there at step 30; but a's report says it
    # already stands at the crossing (b's path was planned from a base time that had passed).
    # The order lets b go first and would drive it into a: it is held as by a parked robot,
    # and mid-segment too (a robot held by b would otherwise be dropped as a mutual wait).
    b = B_EARLY[1:]
    board = board_with(a=A, b=b)
    assert board.report("a", 30, None)
    assert timed_blockers(board, "b", b[0], b[1], D) == [("a", math.inf)]
    here = mid_segment_step(b[0], b[1], 0.5, (2.0, 0.6, math.pi / 2))
    assert without_mutual_waits(board, "b", b, 10, timed_blockers(board, "b", here, b[1], D), D) \
        == [("a", math.inf)]
    body = Unicycle((4, 1), 1)
    body.x, body.y = 2.0, 0.5
    follower = TimedPathFollower("b", b, board, parked_timeout=3.0)
    t, nearest = 0.0, math.inf
    while follower.status is RUNNING and t < 30.0:
        tick = follower.tick(body.pose, t)
        body.step(tick.linear, tick.angular, 0.02)
        nearest = min(nearest, math.hypot(body.x - 2.0, body.y - 1.0))
        t += 0.02
    assert follower.failure is DriveFailure.PARKED_IN_THE_WAY and nearest > D
    # a robot behind the crossing, reported before b's segment: no blocker of this kind
    board = board_with(a=A, b=b)
    assert board.report("a", 10, None)
    assert all(not math.isinf(tick) for _, tick in timed_blockers(board, "b", b[0], b[1], D))
