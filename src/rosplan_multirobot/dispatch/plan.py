"""A plan as the dispatcher sees it: numbered steps with their ground actions, and the robot
rule: the robot of an action is the value of its parameter named by the robot parameter key
(ROSPlan's ~robot_param_key, `v` by default), never a guess from the parameter order."""
from dataclasses import dataclass, field
from enum import Enum, StrEnum
from typing import Callable, List, Mapping, Optional, Sequence, Tuple

from rosplan_multirobot.pddl import Domain, GroundAction, PlanStep
from rosplan_multirobot.pddl.grounding import HasObjects
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.planning.graph import EdgeKind

# the vocabulary's (pddl/vocabulary.py): the one place that knows the names
DEFAULT_ROBOT_KEY = DEFAULT_VOCABULARY.robot_key


def robot_of(parameters: Mapping[str, str], robot_key: str = DEFAULT_ROBOT_KEY) -> Optional[str]:
    """The robot of a dispatched action (its parameters by name, as in ActionDispatch), or None
    when the action has no parameter named robot_key (it belongs to no robot)."""
    return parameters.get(robot_key)


def robot_of_args(operator_parameters: Sequence[Tuple[str, str]], args: Sequence[str],
                  robot_key: str = DEFAULT_ROBOT_KEY) -> Optional[str]:
    """robot_of for positional args of an operator with (name, type) parameters."""
    for (name, _), arg in zip(operator_parameters, args, strict=False):
        if name.lstrip("?") == robot_key:
            return arg
    return None


def operators_for_robot(domain: Domain, robot_type: str, robot_key: str = DEFAULT_ROBOT_KEY) -> List[str]:
    """Operators a robot of PDDL type robot_type can execute: those with a parameter named
    robot_key whose type robot_type is (a subtype of), in the domain's order."""
    names: List[str] = []
    for name, action in domain.actions.items():
        for pname, ptype in action.parameters:
            if pname.lstrip("?") == robot_key and domain.is_subtype(robot_type, ptype):
                names.append(name)
                break
    return names


@dataclass
class PlanItem:
    """One action of the plan being dispatched.

    action_id is the index in this plan (ROSPlan numbers actions 0..n-1 per plan); origin is a
    caller's key that survives replanning (the simulator uses the index in the original plan).
    """
    action_id: int
    step: PlanStep
    action: GroundAction
    origin: object = None
    robot_key: str = DEFAULT_ROBOT_KEY

    @property
    def robot(self) -> Optional[str]:
        """The value of the operator parameter named robot_key; None if it has none."""
        return robot_of_args(self.action.action.parameters, self.step.args, self.robot_key)


class ActionEvent(StrEnum):
    """The happenings of a dispatched action another one can wait for."""
    START = "start"         # accepted (ACTION_ENABLED)
    END = "end"             # succeeded


@dataclass
class Precedence:
    """The start of `sink` waits for the start or the end of `source` (a plan-graph edge)."""
    source: int
    source_event: ActionEvent
    sink: int
    kind: EdgeKind = EdgeKind.CONDITION     # CONDITION or INTERFERENCE


GroundingFunction = Callable[[Domain, HasObjects, str, Sequence[str]], GroundAction]


def make_items(domain: Domain, problem: HasObjects, steps: Sequence[PlanStep],
               ground_action: GroundingFunction, origins: Optional[Sequence[object]] = None,
               robot_key: str = DEFAULT_ROBOT_KEY) -> List[PlanItem]:
    """PlanItems for steps (sorted by start), grounding each with the PDDL core's ground_action."""
    items = []
    for i, step in enumerate(steps):
        action = ground_action(domain, problem, step.name, list(step.args))
        items.append(PlanItem(i, step, action, origins[i] if origins is not None else i,
                              robot_key))
    return items


class ActionStatus(str, Enum):
    """Where one action of the plan being dispatched is in its life."""
    WAITING = "waiting"
    DISPATCHED = "dispatched"     # sent, no ACTION_ENABLED yet
    EXECUTING = "executing"       # ACTION_ENABLED received
    DONE = "done"
    FAILED = "failed"
    TIMED_OUT = "timed_out"
    CANCELLED = "cancelled"


@dataclass
class ActionRecord:
    """What happened to one dispatched action (times on the dispatcher's clock)."""
    status: ActionStatus = ActionStatus.WAITING
    dispatch_time: Optional[float] = None
    enable_time: Optional[float] = None
    end_time: Optional[float] = None
    reason: str = ""
    log: List[str] = field(default_factory=list)
