"""The grid backend's fallback to the complete search (nav/grid/complete_bridge.py, issue 26):
batches prioritized planning leaves without paths are planned again by LaCAM, standing robots
included as agents, and the answers pass the independent checker."""
import os

import pytest

from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.grid import complete_bridge as grid_bridge
from rosplan_multirobot.nav.grid.checker import find_conflicts
from rosplan_multirobot.nav.grid.complete_bridge import (
    CompleteParams,
    Mover,
    plan_complete,
    timed_states,
    turns_towards,
)
from rosplan_multirobot.nav.grid.motion import make_model
from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.grid.reservations import ReservationTable
from rosplan_multirobot.nav.navigator import Move, Outcome, PlanRequest
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

MODELS = ["heading", "four_connected"]


def conflict_free(nav):
    """Every reservation nav holds now (paths, yield moves, standings) passes the checker."""
    held = nav.reservations()
    paths = {r: [(x, y) for x, y, _ in cells] for r, cells in held.items()
             if not nav.table.reservation(r).standing}
    starts = {r: held[r][0][2] for r in paths}
    for r, cells in held.items():
        if r in paths:
            continue
        for k, (x, y, step) in enumerate(cells):
            paths["%s#%d" % (r, k)] = [(x, y)]
            starts["%s#%d" % (r, k)] = step
    return find_conflicts(paths, starts, is_free=nav.grid.is_free)


def navigator(grid, model, standing, enabled=True):
    nav = GridNavigator(grid, model, robots=sorted(standing))
    nav.complete.enabled = enabled
    for robot, (cell, heading) in standing.items():
        assert nav.park_on(robot, cell, heading).success
    return nav


def assert_moves_of_the_model(nav, steps):
    """Each step of a path is a wait, a 90-degree turn or one cell forward in the heading."""
    for a, b in zip(steps, steps[1:], strict=False):
        assert b.step == a.step + 1
        if b.move is Move.FORWARD:
            dx, dy = b.x - a.x, b.y - a.y
            assert abs(dx) + abs(dy) == 1
            if nav.motion_model == "heading":
                assert (dx, dy) == ((1, 0), (0, 1), (-1, 0), (0, -1))[a.heading] == \
                    ((1, 0), (0, 1), (-1, 0), (0, -1))[b.heading]
        else:
            assert b.cell == a.cell


def pocket_with_a_robot_in_it():
    # . . . . .   a one-lane corridor; its only passing place, the pocket under its middle,
    # # # c # #   is taken by robot c standing there
    grid = Grid(5, 2, [(0, 1), (1, 1), (3, 1), (4, 1)], name="pocket")
    standing = {"a": ((0, 0), 0), "b": ((4, 0), 2), "c": ((2, 1), 1)}
    requests = [PlanRequest("a", (0, 0), 0, (4, 0)), PlanRequest("b", (4, 0), 2, (0, 0))]
    return grid, standing, requests


def test_turns_towards_takes_the_short_way_and_a_half_turn_left_twice():
    assert turns_towards(0, 0) == []
    assert turns_towards(0, 1) == [1]
    assert turns_towards(0, 3) == [3]
    assert turns_towards(1, 3) == [2, 3]


def test_all_agents_move_together_once_the_slowest_has_turned():
    model = make_model("heading", Grid(4, 1, []))
    # agent 0 faces its move, agent 1 must turn round first: the step takes three steps
    states = timed_states(model, [[(0, 0), (1, 0)], [(3, 0), (2, 0)]], [0, 0])
    assert states[0] == [model.state((0, 0), 0)] * 3 + [model.state((1, 0), 0)]
    assert states[1] == [model.state((3, 0), 0), model.state((3, 0), 1), model.state((3, 0), 2),
                         model.state((2, 0), 2)]
    four = make_model("four_connected", Grid(4, 1, []))
    assert [len(s) for s in timed_states(four, [[(0, 0), (1, 0)], [(3, 0), (2, 0)]], [0, 0])] \
        == [2, 2]


@pytest.mark.parametrize("model", MODELS)
def test_a_swap_through_a_pocket_a_standing_robot_holds(model):
    grid, standing, requests = pocket_with_a_robot_in_it()
    prioritized = navigator(grid, model, standing, enabled=False).plan_batch(requests)
    assert not any(a.success for a in prioritized), [a.message for a in prioritized]
    assert "has no yield move" in prioritized[0].message
    nav = navigator(grid, model, standing)
    answers = nav.plan_batch(requests)
    assert [a.outcome for a in answers] == [Outcome.PLANNED] * 2, [a.message for a in answers]
    assert [a.steps[-1].cell for a in answers] == [(4, 0), (0, 0)]
    assert all("complete search over 3 robots" in a.message for a in answers)
    # c had to leave the pocket to let them pass: it is told, as a yield move, and comes back
    moves = [a.yields["c"] for a in answers if "c" in a.yields]
    assert moves and moves[0][0].cell == (2, 1) == moves[0][-1].cell
    assert any(s.cell != (2, 1) for s in moves[0])
    for steps in [a.steps for a in answers] + moves[:1]:
        assert_moves_of_the_model(nav, steps)
    assert conflict_free(nav) == []
    assert nav.last_complete is not None and nav.last_complete.ok


@pytest.mark.parametrize("model", MODELS)
def test_a_robot_standing_on_the_goal_in_a_dead_end_behind_the_requester_moves_out(model):
    # # r1 r0 . . .   r1 stands at the end of a dead end; r0, in its mouth, wants r1's cell:
    # #  #  . # # .   r0 must step aside, r1 come out, r0 go in
    grid = Grid(6, 2, [(0, 0), (0, 1), (1, 0), (3, 0), (4, 0)], name="dead end")
    standing = {"r0": ((2, 1), 2), "r1": ((1, 1), 0)}
    request = PlanRequest("r0", (2, 1), 2, (1, 1))
    before = navigator(grid, model, standing, enabled=False).plan(request)
    assert before.outcome is Outcome.BLOCKED and "held for good" in before.message
    nav = navigator(grid, model, standing)
    answer = nav.plan(request)
    assert answer.success, answer.message
    assert answer.steps[-1].cell == (1, 1)
    assert list(answer.yields) == ["r1"]
    assert answer.yields["r1"][0].cell == (1, 1) != answer.yields["r1"][-1].cell
    assert_moves_of_the_model(nav, answer.steps)
    assert_moves_of_the_model(nav, answer.yields["r1"])
    assert conflict_free(nav) == []
    assert nav.standing_robots == []        # both hold paths now


def test_a_robot_driving_elsewhere_neither_joins_nor_delays_the_complete_search():
    # the pocket corridor, and a lane of its own (row 3) where d drives when the batch is planned
    grid = Grid(5, 4, [(0, 1), (1, 1), (3, 1), (4, 1)] + [(x, 2) for x in range(5)])
    _, standing, requests = pocket_with_a_robot_in_it()
    standing = dict(standing, d=((0, 3), 0))
    nav = navigator(grid, "heading", standing)
    lane = nav.plan(PlanRequest("d", (0, 3), 0, (4, 3)))
    assert lane.success and lane.arrival_step == 4
    answers = nav.plan_batch(requests)
    assert all(a.success for a in answers), [a.message for a in answers]
    assert "complete search over 3 robots" in answers[0].message   # d is no agent: it drives
    assert nav.last_complete.start_step == 0
    assert conflict_free(nav) == []


def test_the_complete_search_waits_for_a_robot_on_its_way_through_its_paths():
    model = make_model("four_connected", Grid(5, 3, []))
    table = ReservationTable(15)
    # d drives along the middle row from (3, 1) to (0, 1), through (2, 1) at step 1
    table.reserve("d", 0, [model.grid.cell_id(c) for c in ((3, 1), (2, 1), (1, 1), (0, 1))])
    movers = [Mover("a", (2, 0), 0, ((2, 2),))]
    plan = plan_complete(model.grid, model, table, movers, {}, CompleteParams(), lambda: 0.0)
    assert plan.ok, plan.reason
    # a would cross (2, 1) at step 1 too: it starts once d has arrived (where d parks is no
    # cell of the search)
    assert plan.start_step == 3
    first, states = plan.paths["a"]
    assert first == 0 and [model.grid.cell_of(model.cell_of[s]) for s in states] == \
        [(2, 0)] * 4 + [(2, 1), (2, 2)]


def test_when_prioritized_planning_succeeds_the_complete_search_is_not_asked(monkeypatch):
    # simulation 2's eight robots on the corridors world, shared waypoints and all
    from seed_sims import SIM2
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    requests = [PlanRequest(r, s, 0 if s[0] < 5 else 2, g) for r, (s, g) in SIM2.items()]

    def make(enabled):
        nav = GridNavigator.from_world(world, robots=sorted(SIM2))
        nav.complete.enabled = enabled
        for r in requests:
            assert nav.park_on(r.robot, r.start, r.heading).success
        return nav

    plain = make(False)
    expected = plain.plan_batch(requests)
    assert all(a.success for a in expected)

    def refuse(*args, **kwargs):
        raise AssertionError("the complete search ran for a batch prioritized planning solved")

    monkeypatch.setattr("rosplan_multirobot.nav.grid.navigator.plan_complete", refuse)
    nav = make(True)
    answers = nav.plan_batch(requests)
    assert [(a.message, a.steps, a.yields) for a in answers] == \
        [(a.message, a.steps, a.yields) for a in expected]
    assert nav.reservations() == plain.reservations() and nav.last_complete is None


def test_a_batch_without_a_solution_keeps_the_prioritized_answers_and_says_why():
    # a line with a pocket at its west end: a cannot pass p to reach the pocket
    grid = Grid(6, 2, [(1, 1), (2, 1), (3, 1), (4, 1), (5, 1)])
    standing = {"a": ((5, 0), 2), "p": ((2, 0), 0)}
    request = PlanRequest("a", (5, 0), 2, (0, 1))
    plain = navigator(grid, "heading", standing, enabled=False)
    expected = plain.plan(request)
    nav = navigator(grid, "heading", standing)
    answer = nav.plan(request)
    assert answer.outcome is expected.outcome is Outcome.BLOCKED
    assert answer.message.startswith(expected.message)
    assert "(complete search: complete search over 2 robots: no solution" in answer.message
    assert nav.reservations() == plain.reservations()


def test_a_failing_complete_search_never_fails_the_batch(monkeypatch):
    grid, standing, requests = pocket_with_a_robot_in_it()
    plain = navigator(grid, "heading", standing, enabled=False)
    expected = plain.plan_batch(requests)

    def broken(*args, **kwargs):
        raise RuntimeError("a fallback bug")

    monkeypatch.setattr("rosplan_multirobot.nav.grid.navigator.plan_complete", broken)
    nav = navigator(grid, "heading", standing)
    answers = nav.plan_batch(requests)
    assert [a.outcome for a in answers] == [a.outcome for a in expected]
    assert all("RuntimeError: a fallback bug" in a.message for a in answers)
    assert nav.reservations() == plain.reservations()


def test_paths_that_fail_the_checker_are_never_handed_out(monkeypatch):
    grid, standing, requests = pocket_with_a_robot_in_it()
    real = grid_bridge.timed_states

    def jumping(model, cell_paths, headings):
        out = real(model, cell_paths, headings)
        out[0][-1] = model.state((4, 0), 0)        # a's last step jumps to its goal
        out[0][-2] = model.state((1, 0), 0)
        return out

    monkeypatch.setattr(grid_bridge, "timed_states", jumping)
    nav = navigator(grid, "heading", standing)
    answers = nav.plan_batch(requests)
    assert not any(a.success for a in answers)
    assert "the complete search's paths fail the checker" in answers[0].message
    assert conflict_free(nav) == []


def test_requesters_share_out_the_slots_and_one_without_any_stays_an_agent():
    model = make_model("four_connected", Grid(5, 2, []))
    table = ReservationTable(10)
    table.stand("z", [4], 0)                       # outside the instance: an obstacle
    movers = [Mover("a", (0, 0), 0, ((2, 0), (3, 0))), Mover("b", (0, 1), 0, ((2, 0), (3, 0))),
              Mover("c", (3, 0), 0, ((4, 0),))]
    plan = plan_complete(model.grid, model, table, movers, {}, CompleteParams(), lambda: 0.0)
    assert plan.ok, plan.reason
    assert plan.goals == {"a": (2, 0), "b": (3, 0), "c": (3, 1)}
    assert "held for good by z" in plan.unplaced["c"]
    # c, without a goal of its own, stood on b's slot: it moves to the nearest free cell
    assert plan.paths["c"][1][-1] == model.state((3, 1))
    assert set(plan.paths) == {"a", "b", "c"}


def test_no_search_when_no_requester_has_a_cell_to_end_on():
    model = make_model("four_connected", Grid(5, 2, []))
    table = ReservationTable(10)
    table.stand("z", [4], 0)
    plan = plan_complete(model.grid, model, table, [Mover("c", (3, 0), 0, ((4, 0),))], {},
                         CompleteParams(), lambda: 0.0)
    assert not plan.ok and plan.explored == 0
    assert plan.reason == "robot c: every cell it may end on is held for good by z"


def test_a_batch_past_its_prioritized_budget_goes_to_the_complete_search():
    """Prioritized planning may spend prioritized_time_limit seconds of the planning clock on a
    batch: what it has not planned by then is answered at once and the complete search plans
    the batch (32 robots on a roadmap took minutes of prioritized planning)."""
    from seed_sims import SIM2
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    requests = [PlanRequest(r, s, 0 if s[0] < 5 else 2, g) for r, (s, g) in SIM2.items()]
    nav = GridNavigator.from_world(world, robots=sorted(SIM2))
    for r in requests:
        assert nav.park_on(r.robot, r.start, r.heading).success
    ticks = iter(range(1000))
    # one second per look at the clock, until it stops at 5 s (the complete search's own
    # 2 s are then never spent)
    nav.planning_clock = lambda: float(min(next(ticks), 5))
    nav.prioritized_time_limit = 2.5
    answers = nav.plan_batch(requests)
    assert all(a.success for a in answers), [a.message for a in answers]
    assert all("by the complete search over 8 robots" in a.message for a in answers)
    assert nav.last_complete is not None and nav.last_complete.ok
    assert conflict_free(nav) == []


def test_the_prioritized_budget_is_shared_out_by_request_with_a_floor():
    grid, standing, _ = pocket_with_a_robot_in_it()
    nav = navigator(grid, "heading", standing)
    nav.planning_clock = lambda: 0.0
    budgets = {}
    for limit, per_request, n in [(10.0, 0.1, 32), (10.0, 0.1, 5), (1.0, 0.1, 32),
                                  (10.0, 0.0, 32), (0.0, 0.1, 64)]:
        nav.prioritized_time_limit, nav.prioritized_time_per_request = limit, per_request
        nav._start_budget(n)
        budgets[(limit, per_request, n)] = nav._deadline
    assert budgets == {(10.0, 0.1, 32): pytest.approx(3.2), (10.0, 0.1, 5): 2.0,
                       (1.0, 0.1, 32): 1.0, (10.0, 0.0, 32): 10.0,
                       (0.0, 0.1, 64): pytest.approx(6.4)}


def test_a_spent_budget_goes_to_the_complete_search_without_finishing_the_batch(monkeypatch):
    grid, standing, requests = pocket_with_a_robot_in_it()
    nav = navigator(grid, "heading", standing)
    # the planning clock jumps 3 s once the budget (the 2 s floor) is set: spent at once
    nav.planning_clock = lambda: 0.0 if nav._deadline is None else 3.0
    finished = []
    real = type(nav)._finish_batch
    monkeypatch.setattr(type(nav), "_finish_batch",
                        lambda self, *a: (finished.append(1), real(self, *a))[1])
    answers = nav.plan_batch(requests)
    assert [a.outcome for a in answers] == [Outcome.PLANNED] * 2, [a.message for a in answers]
    assert all("complete search over 3 robots" in a.message for a in answers)
    assert finished == []          # the unfinished prioritized order was dropped, not completed
    assert conflict_free(nav) == []
