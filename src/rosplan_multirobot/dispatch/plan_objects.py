"""The objects of a parsed plan, for grounding its steps without the problem file."""
from typing import Dict, Optional, Sequence

from rosplan_multirobot.pddl import Domain, PlanStep, State


class PlanObjects:
    """Just enough of a Problem to ground a parsed plan: each object's most specific type as the
    operators' parameters use it (the planner and the parser have type-checked the plan), and
    an initial state (the knowledge base's, for the plan graph's duration bounds)."""

    def __init__(self, domain: Domain, steps: Sequence[PlanStep], init: Optional[State] = None) -> None:
        self.objects: Dict[str, str] = {}
        self.init: State = init if init is not None else State()
        for step in steps:
            action = domain.actions.get(step.name.lower())
            if action is None:
                continue
            for (_, ptype), arg in zip(action.parameters, step.args, strict=False):
                old = self.objects.get(arg)
                if old is None or domain.is_subtype(ptype, old):
                    self.objects[arg] = ptype
