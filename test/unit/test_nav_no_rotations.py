"""The grid backend's complete search makes no rotations (nav/grid/complete_bridge.py): robots
moving round a cycle of cells at one step, each into the cell the next leaves, cannot be driven
by the executor's rule (enter a cell once the robot planned there before has left it): each
waits for the next for good. Four robots at the door of a generated 32-robot warehouse stood so
(robot4 waiting for robot28, robot28 for robot3, robot3 for robot2, robot2 for robot4), 30 s
each, until every one of them gave up."""
from rosplan_multirobot.nav.cells import Grid
from rosplan_multirobot.nav.complete.params import CompleteParams
from rosplan_multirobot.nav.grid.complete_bridge import Mover, find_rotation, plan_complete
from rosplan_multirobot.nav.grid.motion import make_model
from rosplan_multirobot.nav.grid.reservations import ReservationTable

BLOCK = [(1, 1), (2, 1), (2, 2), (1, 2)]     # a 2x2 block, round it clockwise in this order


def test_a_rotation_is_found_and_a_chain_is_not():
    turn = {"a": [(1, 1), (2, 1)], "b": [(2, 1), (2, 2)], "c": [(2, 2), (1, 2)],
            "d": [(1, 2), (1, 1)]}
    assert find_rotation(turn, dict.fromkeys(turn, 0)) == \
        "rotation at step 1: a, b, c, d move round a cycle"
    chain = {"a": [(1, 1), (2, 1)], "b": [(2, 1), (2, 2)], "c": [(2, 2), (3, 2)]}
    assert find_rotation(chain, dict.fromkeys(chain, 0)) == ""
    # the same cycle one robot later than the others is a chain, driven one after the other
    assert find_rotation(turn, {"a": 1, "b": 0, "c": 0, "d": 0}) == ""


def test_four_robots_turning_round_a_block_are_planned_without_a_rotation():
    """Each robot of a 2x2 block to the next cell of the block: the rotation is the shortest
    plan, and the plan has to use the free cells round the block instead."""
    model = make_model("four_connected", Grid(4, 4, []))
    table = ReservationTable(16)
    movers = [Mover("r%d" % i, BLOCK[i], 0, (BLOCK[(i + 1) % 4],)) for i in range(4)]
    plan = plan_complete(model.grid, model, table, movers, {}, CompleteParams(), lambda: 0.0)
    assert plan.ok, plan.reason
    paths = {r: [model.grid.cell_of(model.cell_of[s]) for s in seq]
             for r, (_, seq) in plan.paths.items()}
    starts = {r: first for r, (first, _) in plan.paths.items()}
    assert set(paths) == {m.robot for m in movers}
    assert all(paths[m.robot][-1] == m.goals[0] for m in movers)
    assert find_rotation(paths, starts) == ""
    assert any(c not in BLOCK for cells in paths.values() for c in cells)
