"""bench/mapf_complete: our complete search and LaCAM3's output judged by the same checker.

LaCAM3 itself is not part of the project: a stand-in script plays the binary, writing the
result file format LaCAM3 writes, so that a wrong peer solution is seen to count as a failure."""
import os
import stat
import sys
import textwrap

from rosplan_multirobot.bench.mapf_complete import judge, parse_lacam3_result, run_lacam3, run_ours
from rosplan_multirobot.nav.cells import Grid

MAPF = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "mapf")
MAP = os.path.join(MAPF, "random-32-32-10.map")
SCEN = os.path.join(MAPF, "random-32-32-10-random-1.scen")


def fake_lacam3(tmp_path, solution_lines, solved=1):
    """An executable that writes a LaCAM3 result file (-o) with these solution lines."""
    body = "\n".join(["agents=2", "map_file=x.map", "solver=planner", "solved=%d" % solved,
                      "soc=0", "soc_lb=0", "makespan=0", "comp_time=12", "seed=0",
                      "starts=(0,0),(2,0),", "goals=(2,0),(0,0),", "solution="] + solution_lines) + "\n"
    script = tmp_path / "lacam3"
    script.write_text(textwrap.dedent("""\
        #!%s
        import sys
        out = sys.argv[sys.argv.index("-o") + 1]
        open(out, "w").write(%r)
        """) % (sys.executable, body))
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    return str(script)


def test_ours_solves_and_is_checked():
    row = run_ours(MAP, SCEN, 60, budget=30.0)
    assert row["success"] and row["conflicts"] == []
    assert row["soc_ratio"] >= 1.0
    assert row["makespan"] >= 1
    assert row["status"] == "solved"


def test_judge_counts_conflicts_and_wrong_endpoints_as_failures():
    grid = Grid(3, 1, [], name="line")
    starts, goals = [(0, 0), (2, 0)], [(1, 0), (2, 0)]
    good = judge([[(0, 0), (1, 0)], [(2, 0)]], starts, goals, grid, 1)
    assert good["success"] and good["sum_of_costs"] == 1 and good["makespan"] == 1
    clash = judge([[(0, 0), (1, 0)], [(2, 0), (1, 0), (2, 0)]], starts, goals, grid, 1)
    assert not clash["success"] and "vertex conflict" in clash["conflicts"][0]
    short = judge([[(0, 0)], [(2, 0)]], starts, goals, grid, 1)      # never reaches its goal
    assert not short["success"] and "agent 0" in short["conflicts"][0]
    assert short["sum_of_costs"] is None


def test_parse_lacam3_result_reads_one_cell_per_agent_and_step():
    fields, paths = parse_lacam3_result("solved=1\ncomp_time=5\nsolution=\n0:(0,0),(2,1),\n1:(1,0),(2,1),\n", 2)
    assert fields["comp_time"] == "5"
    assert paths == [[(0, 0), (1, 0)], [(2, 1), (2, 1)]]
    assert parse_lacam3_result("solved=1\nsolution=\n0:(0,0),\n", 2)[1] is None   # agent missing


def test_a_peer_solution_that_fails_the_check_is_a_failure(tmp_path):
    # the first two agents of the scenario: the stand-in answers with a jump to the goal
    from rosplan_multirobot.bench.movingai import read_scen
    a, b = read_scen(SCEN)[:2]
    jump = ["0:(%d,%d),(%d,%d)," % (a.start + b.start), "1:(%d,%d),(%d,%d)," % (a.goal + b.goal)]
    row = run_lacam3(fake_lacam3(tmp_path, jump), MAP, SCEN, 2, budget=5.0)
    assert row["time_s"] == 0.012
    assert not row["success"]
    assert any("jumps" in c for c in row["conflicts"])


def test_a_peer_that_reports_no_solution_is_a_failure(tmp_path):
    row = run_lacam3(fake_lacam3(tmp_path, [], solved=0), MAP, SCEN, 2, budget=5.0)
    assert not row["success"] and "not solved" in row["error"]
