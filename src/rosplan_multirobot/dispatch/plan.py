"""A plan as the dispatcher sees it: numbered steps with their ground actions."""
from dataclasses import dataclass, field


@dataclass
class PlanItem:
    """One action of the plan being dispatched.

    action_id is the index in this plan (ROSPlan numbers actions 0..n-1 per plan); origin is a
    caller's key that survives replanning (the simulator uses the index in the original plan).
    """
    action_id: int
    step: object            # PlanStep: start, name, args, duration
    action: object          # GroundAction
    origin: object = None

    @property
    def robot(self):
        """ROSPlan's convention: the first operator parameter is the executing robot (key `v`)."""
        return self.step.args[0] if self.step.args else None


@dataclass
class Precedence:
    """The start of `sink` waits for the start or the end of `source` (a plan-graph edge)."""
    source: int
    source_event: str       # 'start' | 'end'
    sink: int
    kind: str = "condition"  # 'condition' | 'interference'


def make_items(domain, problem, steps, ground_action, origins=None):
    """PlanItems for steps (sorted by start), grounding each with the PDDL core's ground_action."""
    items = []
    for i, step in enumerate(steps):
        action = ground_action(domain, problem, step.name, list(step.args))
        items.append(PlanItem(i, step, action, origins[i] if origins is not None else i))
    return items


@dataclass
class ActionRecord:
    """What happened to one dispatched action (times on the dispatcher's clock)."""
    status: str = "waiting"   # waiting, dispatched, executing, done, failed, timed_out,
                              # cancelled
    dispatch_time: float = None
    enable_time: float = None
    end_time: float = None
    reason: str = ""
    log: list = field(default_factory=list)
