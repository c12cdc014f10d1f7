"""Seed problems and plans for the dispatcher tests."""
import os

from rosplan_multirobot.dispatch.graph_order import precedences_from_plan_graph
from rosplan_multirobot.dispatch.simulation import DispatchSimulation
from rosplan_multirobot.pddl import ground_action, load_domain, load_problem
from rosplan_multirobot.planning.graph import build_plan_graph
from rosplan_multirobot.planning.readers import read_plan_output
from rosplan_multirobot.planning.steps import to_plan_steps

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SEEDS = {
    "sim1": ("doors/domain.pddl", "doors/sim1.pddl", "doors_sim1_popf.plan"),
    "blocks": ("blocks2/domain.pddl", "blocks2/problem.pddl", "blocks2_popf.plan"),
    "rover": ("rover/domain.pddl", "rover/problem.pddl", "rover_lpg_seed1.plan"),
    "rover_quality": ("rover/domain.pddl", "rover/problem.pddl", "rover_lpg_quality_seed1.plan"),
}


def load_seed(name):
    domain_file, problem_file, plan_file = SEEDS[name]
    domain = load_domain(os.path.join(ROOT, "domains", domain_file))
    problem = load_problem(os.path.join(ROOT, "domains", problem_file), domain)
    with open(os.path.join(ROOT, "test", "unit", "data", "plans", plan_file)) as f:
        steps = to_plan_steps(domain, problem, read_plan_output(f.read()))
    return domain, problem, steps


def precedences_for(domain, problem, steps):
    return precedences_from_plan_graph(build_plan_graph(domain, problem, steps))


def simulate(name, mode, factors=None, **options):
    domain, problem, steps = load_seed(name)
    return DispatchSimulation(domain, problem, steps, mode, ground_action, factors=factors,
                              precedences_for=precedences_for, **options).run()
