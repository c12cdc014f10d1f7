"""The complete MAPF search (nav/complete): LaCAM over PIBT on grids and general graphs.

Every solution is checked by the project's independent checker (nav/grid/checker.py)."""
import itertools
import os
from collections import deque

import pytest

from rosplan_multirobot.bench.movingai import read_map, read_scen
from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.complete import (
    CompleteSearchError,
    DistanceTables,
    GraphError,
    MapfGraph,
    SearchParams,
    SearchStatus,
    solve,
)
from rosplan_multirobot.nav.grid.batch import BatchAgent, plan_batch
from rosplan_multirobot.nav.grid.checker import check_result_paths, find_conflicts
from rosplan_multirobot.nav.grid.motion import make_model

MAPF = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "mapf")


def solve_cells(grid, starts, goals, params=None):
    graph = MapfGraph.from_grid(grid)
    result = solve(graph, [graph.vertex(c) for c in starts], [graph.vertex(c) for c in goals], params)
    cells = None if result.paths is None else [graph.cells(p) for p in result.paths]
    return result, cells


def assert_valid(grid, cells, starts, goals):
    assert check_result_paths(cells, grid.is_free) == []
    assert [p[0] for p in cells] == list(starts)
    assert [p[-1] for p in cells] == list(goals)


def pocket_corridor():
    # . . . . .   a one-lane corridor whose only passing place is the pocket under its middle
    # # # . # #
    return Grid(5, 2, [(0, 1), (1, 1), (3, 1), (4, 1)], name="pocket")


def test_swap_through_a_pocket_where_prioritized_planning_fails():
    grid = pocket_corridor()
    starts, goals = [(0, 0), (4, 0)], [(4, 0), (0, 0)]
    prioritized = plan_batch(make_model("four_connected", grid),
                             [BatchAgent(s, g) for s, g in zip(starts, goals, strict=True)], restarts=10)
    assert not prioritized.success
    result, cells = solve_cells(grid, starts, goals)
    assert result.status is SearchStatus.SOLVED
    assert_valid(grid, cells, starts, goals)
    # one of them has to step into the pocket to let the other pass
    assert any((2, 1) in p for p in cells)
    assert result.sum_of_costs == sum(len(p) - 1 for p in cells)
    assert result.makespan == max(len(p) - 1 for p in cells)


def test_full_ring_rotates():
    # the eight cells around a blocked centre, every one occupied: only a simultaneous rotation moves
    grid = Grid(3, 3, [(1, 1)], name="ring")
    ring = [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    goals = ring[2:] + ring[:2]
    result, cells = solve_cells(grid, ring, goals)
    assert result.status is SearchStatus.SOLVED
    assert_valid(grid, cells, ring, goals)
    assert result.makespan == 2
    assert result.sum_of_costs == 16 == result.lower_bound


def rotations(cells):
    """The steps at which three or more agents move round a cycle, each into the cell the next
    one leaves."""
    found = []
    length = max(len(p) for p in cells)
    at = lambda p, t: p[min(t, len(p) - 1)]
    for t in range(length - 1):
        now = {at(p, t): a for a, p in enumerate(cells)}
        follows = {a: now.get(at(p, t + 1)) for a, p in enumerate(cells) if at(p, t + 1) != at(p, t)}
        for a in follows:
            seen, b = [], a
            while b is not None and b not in seen:
                seen.append(b)
                b = follows.get(b)
            if b == a and len(seen) >= 3:
                found.append(t)
                break
    return found


def test_full_ring_without_rotations_has_no_solution_and_a_roomier_one_is_solved_without():
    grid = Grid(3, 3, [(1, 1)], name="ring")
    ring = [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    result, _ = solve_cells(grid, ring, ring[2:] + ring[:2], SearchParams(rotations=False))
    assert result.status is SearchStatus.NO_SOLUTION
    # four agents round a 2x2 block, each to the next cell: PIBT rotates them in one step,
    # and without rotations they still get there through the free row
    grid = Grid(2, 3, [], name="block")
    starts = [(0, 0), (1, 0), (1, 1), (0, 1)]
    goals = starts[1:] + starts[:1]
    result, cells = solve_cells(grid, starts, goals)
    assert result.status is SearchStatus.SOLVED and rotations(cells)
    result, cells = solve_cells(grid, starts, goals, SearchParams(rotations=False))
    assert result.status is SearchStatus.SOLVED
    assert_valid(grid, cells, starts, goals)
    assert rotations(cells) == [] and result.makespan > 1


def test_general_adjacency_graph_ring_and_branch():
    # a ring of six vertices with a spur 6 off vertex 0, laid out on cells so the checker applies
    cells_of = [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1), (0, 2)]
    cell_set = {c: v for v, c in enumerate(cells_of)}
    neighbours = [[cell_set[(x + dx, y + dy)] for dx, dy in ((1, 0), (0, 1), (-1, 0), (0, -1))
                   if (x + dx, y + dy) in cell_set and not {(x, y), (x + dx, y + dy)} == {(1, 0), (1, 1)}]
                  for x, y in cells_of]
    graph = MapfGraph(neighbours, name="ring+spur")
    starts, goals = [0, 1, 2, 3, 4], [3, 4, 5, 6, 0]
    result = solve(graph, starts, goals)
    assert result.status is SearchStatus.SOLVED
    paths = [[cells_of[v] for v in p] for p in result.paths]
    for p in result.paths:     # every move is an edge of the graph or a wait
        assert all(b == a or b in graph.neighbours[a] for a, b in itertools.pairwise(p))
    assert find_conflicts({str(i): p for i, p in enumerate(paths)}) == []
    assert [p[-1] for p in result.paths] == goals


def test_no_solution_two_agents_swapping_on_two_cells():
    grid = Grid(2, 1, [], name="line")
    result, cells = solve_cells(grid, [(0, 0), (1, 0)], [(1, 0), (0, 0)])
    assert result.status is SearchStatus.NO_SOLUTION
    assert cells is None and not result.success
    assert result.explored == 1


def test_no_solution_when_a_goal_is_in_another_component():
    grid = Grid(3, 1, [(1, 0)], name="split")
    result, _ = solve_cells(grid, [(0, 0)], [(2, 0)])
    assert result.status is SearchStatus.NO_SOLUTION
    assert result.unreachable == [0]


def test_deterministic_for_a_seed():
    grid = read_map(os.path.join(MAPF, "random-32-32-10.map"))
    scen = read_scen(os.path.join(MAPF, "random-32-32-10-random-1.scen"))[:80]
    starts, goals = [a.start for a in scen], [a.goal for a in scen]
    first, cells1 = solve_cells(grid, starts, goals, SearchParams(seed=7))
    second, cells2 = solve_cells(grid, starts, goals, SearchParams(seed=7))
    assert first.status is SearchStatus.SOLVED
    assert cells1 == cells2
    assert (first.explored, first.iterations) == (second.explored, second.iterations)
    assert_valid(grid, cells1, starts, goals)


def test_movingai_dense_room_instance_solved_and_checked():
    grid = read_map(os.path.join(MAPF, "room-32-32-4.map"))
    scen = read_scen(os.path.join(MAPF, "room-32-32-4-random-1.scen"))[:120]
    starts, goals = [a.start for a in scen], [a.goal for a in scen]
    result, cells = solve_cells(grid, starts, goals)
    assert result.status is SearchStatus.SOLVED
    assert_valid(grid, cells, starts, goals)
    assert result.sum_of_costs >= result.lower_bound


def test_pibt_without_swap_emulation_still_complete_on_the_pocket():
    grid = pocket_corridor()
    result, cells = solve_cells(grid, [(0, 0), (4, 0)], [(4, 0), (0, 0)], SearchParams(swap=False))
    assert result.status is SearchStatus.SOLVED
    assert_valid(grid, cells, [(0, 0), (4, 0)], [(4, 0), (0, 0)])


def test_refinement_never_worse_than_the_first_solution():
    grid = Grid(6, 3, [(0, 1), (1, 1), (3, 1), (5, 1), (0, 2), (1, 2), (5, 2)], name="bay")
    starts, goals = [(0, 0), (5, 0), (2, 2)], [(5, 0), (0, 0), (4, 2)]
    plain, _ = solve_cells(grid, starts, goals)
    refined, cells = solve_cells(grid, starts, goals, SearchParams(refine=True, max_nodes=20000))
    assert refined.status is SearchStatus.SOLVED
    assert_valid(grid, cells, starts, goals)
    assert refined.first_sum_of_costs == plain.sum_of_costs
    assert refined.sum_of_costs <= refined.first_sum_of_costs


def test_node_limit_stops_the_search_with_budget_exhausted():
    grid = read_map(os.path.join(MAPF, "empty-32-32.map"))
    scen = read_scen(os.path.join(MAPF, "empty-32-32-even-1.scen"))[:50]
    result, cells = solve_cells(grid, [a.start for a in scen], [a.goal for a in scen],
                                SearchParams(max_nodes=3))
    assert result.status is SearchStatus.BUDGET_EXHAUSTED
    assert cells is None


def test_time_limit_uses_the_injected_clock():
    ticks = itertools.count()
    graph = MapfGraph.from_grid(read_map(os.path.join(MAPF, "empty-32-32.map")))
    scen = read_scen(os.path.join(MAPF, "empty-32-32-even-1.scen"))[:50]
    result = solve(graph, [graph.vertex(a.start) for a in scen], [graph.vertex(a.goal) for a in scen],
                   SearchParams(time_limit=1.0), clock=lambda: float(next(ticks)))
    assert result.status is SearchStatus.BUDGET_EXHAUSTED
    with pytest.raises(CompleteSearchError):
        solve(graph, [0], [1], SearchParams(time_limit=1.0))     # a limit without a clock


def test_lazy_distance_tables_are_exact_and_shared():
    grid = read_map(os.path.join(MAPF, "room-32-32-4.map"))
    graph = MapfGraph.from_grid(grid)
    tables = DistanceTables(graph)
    goal = graph.vertex((5, 5))
    table = tables.table(goal)
    assert tables.table(goal) is table
    near = graph.neighbours[goal][0]
    assert table.get(near) == 1 and not table.complete      # grown only as far as asked
    full = [-1] * graph.size
    full[goal] = 0
    queue = deque([goal])
    while queue:
        v = queue.popleft()
        for u in graph.neighbours[v]:
            if full[u] < 0:
                full[u] = full[v] + 1
                queue.append(u)
    for v in range(graph.size):
        assert table.get(v) == (full[v] if full[v] >= 0 else graph.size)
    table.ensure_around(max(range(graph.size), key=full.__getitem__))   # one level past the farthest
    assert table.complete


def test_bad_instances_raise_specific_errors():
    graph = MapfGraph.from_grid(pocket_corridor())
    with pytest.raises(CompleteSearchError):
        solve(graph, [0, 0], [1, 2])            # shared start
    with pytest.raises(CompleteSearchError):
        solve(graph, [0, 1], [2, 2])            # shared goal
    with pytest.raises(CompleteSearchError):
        solve(graph, [0], [graph.size])         # no such vertex
    with pytest.raises(CompleteSearchError):
        solve(graph, [0, 1], [2])               # lengths differ
    with pytest.raises(CompleteSearchError):
        solve(graph, [0], [1], SearchParams(refine=True))    # refinement without a limit
    with pytest.raises(CompleteSearchError):
        solve(graph, [0], [1], tables=DistanceTables(MapfGraph([[1], [0]])))


def test_bad_graphs_and_cells_raise_graph_errors():
    with pytest.raises(GraphError):
        MapfGraph([[1], []])                    # one-way edge
    with pytest.raises(GraphError):
        MapfGraph([[0]])                        # self loop
    with pytest.raises(GraphError):
        MapfGraph([[5], [0]])                   # neighbour out of range
    graph = MapfGraph.from_grid(pocket_corridor())
    with pytest.raises(GraphError):
        graph.vertex((0, 1))                    # blocked cell
    with pytest.raises(GraphError):
        graph.vertex((9, 9))                    # off the grid
    with pytest.raises(GraphError):
        MapfGraph([[1], [0]]).cell(0)           # not a grid graph


def test_distance_matrix_matches_bfs_on_grids_and_general_graphs():
    # grid graphs take the direction-column BFS; a general adjacency (here a star, where one
    # vertex is the first neighbour of many) takes the de-duplicating one
    grid = read_map(os.path.join(MAPF, "room-32-32-4.map"))
    graph = MapfGraph.from_grid(grid)
    star = MapfGraph([[1, 2, 3, 4], [0, 5], [0], [0], [0], [1]], name="star")
    for g, goals in ((graph, [0, graph.size // 2, graph.size - 1, 0]), (star, [5, 0, 2])):
        tables = DistanceTables(g)
        matrix = tables.matrix(goals)
        assert matrix.shape == (len(goals), g.size + 1)
        for k, goal in enumerate(goals):
            table = DistanceTables(g).table(goal)
            assert [int(d) for d in matrix[k, :g.size]] == [table.get(v) for v in range(g.size)]
            assert matrix[k, g.size] == g.size + 1         # the sentinel column
        assert (tables.matrix(goals[:1]) == matrix[:1]).all()   # rows kept and reused
    split = MapfGraph.from_grid(Grid(3, 1, [(1, 0)], name="split"))
    assert DistanceTables(split).matrix([0])[0, 1] == split.size       # unreachable
    with pytest.raises(ValueError):
        DistanceTables(split).matrix([split.size])
