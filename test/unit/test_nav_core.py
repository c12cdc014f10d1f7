"""Grid, motion models, heuristics, reservation table, space-time A*, conflict checker."""
import pytest

from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.grid.astar import SpaceTimeAStar
from rosplan_multirobot.nav.grid.checker import find_conflicts
from rosplan_multirobot.nav.grid.motion import FORWARD, TURN_LEFT, TURN_RIGHT, UNREACHABLE, WAIT, make_model
from rosplan_multirobot.nav.grid.reservations import ReservationConflict, ReservationTable


def corridor(length=5):
    """One row of free cells (y = 0), x = 0 .. length-1."""
    return Grid(length, 1, [])


def cells(grid, model, states):
    return [grid.cell_of(model.cell_of[s]) for s in states]


def test_heading_heuristic_counts_turns():
    grid = corridor(4)
    model = make_model("heading", grid)
    dist, _ = model.distances_to((3, 0))
    assert dist[model.state((0, 0), 0)] == 3          # facing the goal: 3 forwards
    assert dist[model.state((0, 0), 1)] == 4          # one turn first
    assert dist[model.state((0, 0), 2)] == 5          # two turns first
    assert dist[model.state((3, 0), 2)] == 0          # any heading at the goal


def test_four_connected_heuristic_marks_walled_off_cells_unreachable():
    grid = Grid(3, 1, [(1, 0)])
    model = make_model("four_connected", grid)
    dist, _ = model.distances_to((2, 0))
    assert dist[model.state((0, 0))] == UNREACHABLE


def test_move_kinds_follow_the_heading_convention():
    model = make_model("heading", corridor(3))
    east, north, south = (model.state((0, 0), h) for h in (0, 1, 3))
    assert model.move_kind(east, north) == TURN_LEFT
    assert model.move_kind(east, south) == TURN_RIGHT
    assert model.move_kind(east, east) == WAIT
    assert model.move_kind(east, model.state((1, 0), 0)) == FORWARD


def test_astar_waits_for_a_robot_crossing_its_corridor():
    grid = Grid(3, 3, [(0, 0), (2, 0), (0, 2), (2, 2)])   # a plus-shaped crossing
    model = make_model("four_connected", grid)
    table = ReservationTable(grid.num_cells)
    # robot a goes south to north through the centre (1, 1) at step 1 and parks at (1, 2)
    table.reserve("a", 0, [grid.cell_id(c) for c in [(1, 0), (1, 1), (1, 2)]])
    found = SpaceTimeAStar(model).plan(table, model.state((0, 1)), grid.cell_id((2, 1)), 0)
    path = cells(grid, model, found.states)
    assert path[0] == (0, 1) and path[-1] == (2, 1)
    assert path[1] != (1, 1)                     # not into the centre while a is there
    assert len(path) == 4                        # one wait, then two moves
    assert find_conflicts({"a": [(1, 0), (1, 1), (1, 2)], "b": path}) == []


def test_astar_never_swaps_with_a_reserved_move():
    grid = Grid(3, 2, [(2, 1)])                  # row y=0 plus a pocket (0, 1), (1, 1)
    model = make_model("four_connected", grid)
    table = ReservationTable(grid.num_cells)
    table.reserve("a", 0, [grid.cell_id(c) for c in [(1, 0), (0, 0), (0, 1)]])
    found = SpaceTimeAStar(model).plan(table, model.state((0, 0)), grid.cell_id((2, 0)), 0)
    path = cells(grid, model, found.states)
    assert path[1] == (0, 1)  # (1, 0) would swap with a between steps 0 and 1
    assert find_conflicts({"a": [(1, 0), (0, 0), (0, 1)], "b": path}) == []


def test_parked_robot_blocks_cell_for_good():
    grid = corridor(4)
    model = make_model("four_connected", grid)
    table = ReservationTable(grid.num_cells)
    table.reserve("a", 0, [grid.cell_id((2, 0))])      # parked on (2, 0) from step 0
    found = SpaceTimeAStar(model).plan(table, model.state((0, 0)), grid.cell_id((3, 0)), 0)
    assert found.states is None
    assert "block every way" in found.reason


def test_goal_is_reached_only_after_the_last_crossing():
    grid = Grid(3, 2, [])
    model = make_model("four_connected", grid)
    table = ReservationTable(grid.num_cells)
    # a passes through b's goal (2, 0) at step 4 and parks elsewhere
    a_path = [(0, 1), (1, 1), (2, 1), (2, 1), (2, 0), (1, 0)]
    table.reserve("a", 0, [grid.cell_id(c) for c in a_path])
    found = SpaceTimeAStar(model).plan(table, model.state((0, 0)), grid.cell_id((2, 0)), 0)
    assert found.arrival_step > 4
    assert find_conflicts({"a": a_path, "b": cells(grid, model, found.states)}) == []


def test_reservation_table_release_arrival_and_base_time():
    grid = corridor(5)
    table = ReservationTable(grid.num_cells)
    table.reserve("a", 0, [0, 1, 2, 3])
    table.reserve("b", 0, [4])
    assert table.owner_at(1, 1) == "a"
    assert table.owner_at(3, 99) == "a"              # parked
    table.release_before("a", 2)
    assert table.owner_at(1, 1) is None and table.owner_at(2, 2) == "a"
    assert table.owner_at(2, 0) == "a"               # it is there now: held from the base time
    assert table.base_time == 0                      # b still holds step 0
    table.release_before("b", 3)                     # b has arrived: it stands on its goal
    assert table.standing_robots == ["b"] and table.owner_at(4, 0) == "b"
    assert table.base_time == 2                      # a standing does not pin the base
    table.release_before("a", 3)
    assert table.standing_robots == ["a", "b"] and table.owner_at(3, 2) == "a"
    assert table.base_time == 3
    assert table.remove("a") and table.owner_at(3, 99) is None
    table.reserve("c", 3, [0])
    assert table.base_time == 3


def test_reserve_rejects_conflicts_and_keeps_previous():
    table = ReservationTable(5)
    table.reserve("a", 0, [0, 1, 2])
    table.reserve("b", 0, [4, 3])
    with pytest.raises(ReservationConflict):
        table.reserve("b", 0, [4, 3, 2])             # would park where a parks
    assert table.reservation("b").cells == [4, 3]
    with pytest.raises(ReservationConflict):
        table.reserve("c", 1, [2, 1])                # on a's cell 1 at step 1
    with pytest.raises(ReservationConflict):
        table.reserve("c", 0, [2, 1, 0])


def test_checker_finds_vertex_swap_parked_and_jump():
    assert "vertex conflict" in find_conflicts({"a": [(0, 0), (1, 0)], "b": [(2, 0), (1, 0)]})[0]
    assert "swap conflict" in find_conflicts({"a": [(0, 0), (1, 0)], "b": [(1, 0), (0, 0)]})[0]
    parked = find_conflicts({"a": [(1, 0)], "b": [(0, 0), (0, 0), (1, 0), (2, 0)]})
    assert parked and "vertex conflict" in parked[0] and "step 2" in parked[0]
    assert "jumps" in find_conflicts({"a": [(0, 0), (2, 0)]})[0]
    assert find_conflicts({"a": [(0, 0), (1, 0)], "b": [(1, 1), (2, 1)]}) == []
