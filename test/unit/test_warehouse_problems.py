"""The generated warehouse problems (domains/warehouse/generate.py): what the knowledge base loads,
and the mission's default planner allocating the stations over the whole fleet."""
import importlib.util
import os

import pytest

from rosplan_multirobot.pddl import load_domain, parse_problem
from rosplan_multirobot.planning import plan_problem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOMAIN = os.path.join(ROOT, "domains", "doors", "domain.pddl")


@pytest.fixture(scope="module")
def generate():
    spec = importlib.util.spec_from_file_location(
        "warehouse_generate", os.path.join(ROOT, "domains", "warehouse", "generate.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("robots", [8, 16])
def test_the_problem_has_a_dock_per_robot_and_two_stations_each(generate, robots):
    world = generate.warehouse_world(robots)
    docks = [w for w in world.waypoints if w.startswith("dock")]
    stations = [w for w in world.waypoints if w.startswith("station")]
    assert (len(docks), len(stations)) == (robots, 2 * robots)
    assert len(set(world.waypoints.values())) == len(world.waypoints)     # one cell each
    assert not any(world.is_wall(c) for c in world.waypoints.values())
    assert len(world.regions()) == 1                                         # all reachable
    problem = parse_problem(generate.warehouse_problem(robots), load_domain(DOMAIN))
    assert len(problem.goal.parts) == 2 * robots
    assert problem.metric == ("minimize", "(total-time)")
    n = len(world.waypoints)
    assert sum(1 for f in problem.init.facts if f[0] == "connected") == n * (n - 1)


def test_the_default_planner_spreads_the_stations_over_the_fleet(generate, tmp_path):
    domain = load_domain(DOMAIN)
    path = tmp_path / "warehouse_8.pddl"
    path.write_text(generate.warehouse_problem(8))
    problem = parse_problem(path.read_text(), domain)
    result = plan_problem(domain, problem, DOMAIN, str(path), "kairos_first", 60.0,
                          str(tmp_path))
    assert result.ok, result.reason
    # 16 stations, 8 robots, 10 s a drive: two drives each is the shortest makespan
    assert result.makespan == pytest.approx(20.0, abs=0.01)
    assert {s.args[0] for s in result.steps} == {"robot%d" % i for i in range(1, 9)}
