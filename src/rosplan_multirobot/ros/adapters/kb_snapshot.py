"""What a PDDL problem needs of the knowledge base, read through its client in one go (the problem
interface writes it; the parsing interface grounds a plan in it before any problem arrived)."""
from typing import Dict, List, Optional, Tuple

from rosplan_multirobot.knowledge.base import GoalLiteral
from rosplan_multirobot.pddl import Domain, State
from rosplan_multirobot.pddl.state import AtomKey
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient

Snapshot = Tuple[Domain, Dict[str, str], State, List[GoalLiteral], Optional[Tuple[str, str]], List[AtomKey]]


def snapshot(kb: KnowledgeBaseClient) -> Snapshot:
    """What a problem needs of the knowledge base now: (domain stub, objects and their most
    specific types, state, goal literals, metric, the facts in the order the knowledge base
    added them); KnowledgeBaseError when it cannot be read."""
    domain = kb.domain()
    parents = {t: s or "object" for t, s in domain.types.items()}
    objects: Dict[str, str] = {}
    # Most specific type wins: ask from the root down, deeper types overwrite.
    for t in sorted(["object"] + list(parents), key=lambda t: _depth(parents, t)):
        for o in kb.instances_of(t, include_subtypes=False, include_constants=False):
            objects[o] = t
    facts = kb.facts(in_kb_order=True)
    state = State(set(facts), dict(kb.function_values()))
    return domain, objects, state, kb.goal_literals(), kb.metric(), facts


def _depth(parents: Dict[str, str], t: str) -> int:
    d = 0
    while t in parents and d < 100:
        t = parents[t]
        d += 1
    return d
