"""Knowledge base fixtures shared by the core tests, the live tests and the campaign: the doors
domain with seed simulation 1, and a snapshot of everything a knowledge base holds."""
import os

from rosplan_multirobot.knowledge import KnowledgeBase, Update
from rosplan_multirobot.pddl import load_domain, load_problem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOORS = os.path.join(ROOT, "domains", "doors", "domain.pddl")
SIM1 = os.path.join(ROOT, "domains", "doors", "sim1.pddl")


def doors_kb(problem: str = SIM1) -> KnowledgeBase:
    domain = load_domain(DOORS)
    return KnowledgeBase(domain, load_problem(problem, domain))


def snapshot(kb: KnowledgeBase) -> tuple:
    """Everything an update may change, as comparable plain data."""
    return (sorted(kb.instances.items()), sorted(kb.current.facts), sorted(kb.current.fluents.items()),
            list(kb.goals), kb.metric(), kb.problem_text())


def fact(op: str, name: str, *args: str, negative: bool = False, keys=None) -> Update:
    keys = keys or [""] * len(args)
    return Update(op=op, kind="fact", name=name, values=list(zip(keys, args, strict=True)),
                  is_negative=negative)


def instance(op: str, name: str, type_name: str = "waypoint") -> Update:
    return Update(op=op, kind="instance", instance_name=name, instance_type=type_name)
