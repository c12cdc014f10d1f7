"""Before the first dispatch: does a live action interface serve every action of the plan, its
robot and its operator (issue 27, item 4)?

Without this check an action no interface takes (open_door for a robot that has only a goto
interface) is refused by every interface as "other robot" and then waits out the action timeout,
and 60 s more after the cancel, plan after plan. With it the plan is refused at once, the report
naming the missing (robot, operator) pairs.

The interfaces announce nothing of their own (no message says "I serve robot1's goto"). What is
known is the ROS graph and the parameters each node already has, and the ROS layer
(ros/nodes/dispatcher.py) feeds them here:
- an *action interface* is a node that subscribes the dispatch topic and publishes on the feedback
  topic (a recorder, the GUI or a monitor only subscribes, the dispatcher does the opposite); a
  node that is gone from the master is no interface, which is what "live" means here;
- its private parameters say what it serves: `robot_name` with `pddl_action_name` (or
  `served_actions`, else `actions` unless `auto`, for simulated_action_interface) mean that robot's
  actions of those operators, the robot read from the parameter `robot_param_key` (default `v`),
  exactly as the interface's ActionLifecycle matches a dispatch; a fleet_host's `served` names
  the hosted nodes, each read the same way;
- `pddl_action_name` without `robot_name` is how ROSPlan's own interfaces are configured, and they
  take their operator whatever robot it names: that operator, any robot;
- a node whose parameters say none of this may serve anything: the check cannot know, and an
  interface that cannot be judged makes every action served (the default for upstream-style or
  hand-written interfaces is the behaviour before the check: nothing is refused).
"""
from dataclasses import dataclass
from typing import Any, Callable, Dict, FrozenSet, Iterable, List, Mapping, Optional, Sequence, Set, Tuple

from .plan import DEFAULT_ROBOT_KEY, PlanItem

# Parameters of a node whose private parameters cannot be read: none.
Params = Mapping[str, Any]
ParamsOf = Callable[[str], Params]
# At most this many hosted nodes of one fleet host are read (a fleet, not a flood).
MAX_HOSTED = 4096


@dataclass(frozen=True)
class Offer:
    """What one live interface node takes: robot None = any robot, operators None = any operator
    (a node whose parameters do not say)."""
    node: str
    robot: Optional[str] = None
    operators: Optional[FrozenSet[str]] = None
    robot_key: str = DEFAULT_ROBOT_KEY

    @property
    def known(self) -> bool:
        return self.operators is not None

    def serves(self, operator: str, parameters: Mapping[str, str]) -> bool:
        """Whether it would take a dispatch of operator with these parameters (by name)."""
        if self.operators is not None and operator.lower() not in self.operators:
            return False
        return self.robot is None or parameters.get(self.robot_key) == self.robot


@dataclass(frozen=True)
class Missing:
    """A (robot, operator) of the plan no live interface serves, and the actions that need it;
    robot None: the operator has no robot parameter."""
    robot: Optional[str]
    operator: str
    action_ids: Tuple[int, ...]

    def text(self) -> str:
        ids = ", ".join(str(i) for i in self.action_ids)
        return "%s %s (action%s %s)" % (self.robot or "(no robot)", self.operator,
                                        "s" if len(self.action_ids) > 1 else "", ids)


def _words(value: Any) -> List[str]:
    if isinstance(value, str):
        return value.split()
    if isinstance(value, (list, tuple)):
        return [str(v) for v in value]
    return []


def _operators(params: Params) -> Optional[FrozenSet[str]]:
    """The operators a node's parameters say it serves, None when they do not say."""
    for key in ("served_actions", "actions"):
        names = _words(params.get(key))
        if names and names != ["auto"]:
            return frozenset(n.lower() for n in names)
    name = params.get("pddl_action_name")
    if isinstance(name, str) and name.strip():
        return frozenset([name.strip().lower()])
    return None


def _offer(node: str, params: Params) -> Offer:
    """One interface node's offer from its own parameters."""
    operators = _operators(params)
    robot = params.get("robot_name")
    robot = robot.strip() if isinstance(robot, str) and robot.strip() else None
    key = params.get("robot_param_key")
    key = key.strip() if isinstance(key, str) and key.strip() else DEFAULT_ROBOT_KEY
    return Offer(node, robot if operators is not None else None, operators, key)


def node_offers(node: str, params: Params, params_of: ParamsOf) -> List[Offer]:
    """What a node that subscribes dispatches and publishes feedback serves (see the module doc)."""
    if "served" in params and "pddl_action_name" not in params:     # a fleet host
        # a hosted node answers as its host: the host is the node the dispatcher sees
        offers = [Offer(node, o.robot, o.operators, o.robot_key)
                  for o in (_offer(name, params_of(name))
                            for name in _words(params.get("served"))[:MAX_HOSTED])]
        return offers or [Offer(node)]   # a host serving nothing (yet): unknown
    return [_offer(node, params)]


def interface_nodes(dispatch_subscribers: Iterable[str], feedback_publishers: Iterable[str],
                    exclude: Iterable[str] = ()) -> List[str]:
    """The nodes that subscribe the dispatch topic and publish feedback, sorted."""
    return sorted((set(dispatch_subscribers) & set(feedback_publishers)) - set(exclude))


def offers_from_graph(dispatch_subscribers: Iterable[str], feedback_publishers: Iterable[str],
                      params_of: ParamsOf, exclude: Iterable[str] = ()) -> List[Offer]:
    """Every live interface's offers, from the ROS graph and the nodes' parameters."""
    offers: List[Offer] = []
    for node in interface_nodes(dispatch_subscribers, feedback_publishers, exclude):
        offers += node_offers(node, params_of(node), params_of)
    return offers


def item_parameters(item: PlanItem) -> Dict[str, str]:
    """An action's parameters by name, as its ActionDispatch carries them."""
    return {name.lstrip("?"): arg for (name, _), arg in
            zip(item.action.action.parameters, item.step.args, strict=False)}


def unserved(items: Sequence[PlanItem], offers: Sequence[Offer]) -> List[Missing]:
    """The (robot, operator) pairs of the plan no offer serves, in the order of their first
    action; empty when every action is served (or some interface cannot be judged)."""
    if any(not o.known for o in offers):
        return []
    needs: Dict[Tuple[Optional[str], str], List[int]] = {}
    for item in items:
        operator = item.step.name.lower()
        if not any(o.serves(operator, item_parameters(item)) for o in offers):
            needs.setdefault((item.robot, operator), []).append(item.action_id)
    return [Missing(robot, operator, tuple(ids)) for (robot, operator), ids in needs.items()]


def served_by_robot(offers: Sequence[Offer]) -> Dict[str, List[str]]:
    """robot -> the operators its live interfaces serve (for the message)."""
    out: Dict[str, Set[str]] = {}
    for o in offers:
        if o.robot is not None and o.operators is not None:
            out.setdefault(o.robot, set()).update(o.operators)
    return {r: sorted(ops) for r, ops in out.items()}


def missing_text(missing: Sequence[Missing], offers: Sequence[Offer], waited: float = 0.0) -> str:
    """Why the plan is not dispatched: the pairs no live interface serves, and what each of
    their robots does have."""
    served = served_by_robot(offers)
    robots = []
    for m in missing:
        if m.robot is not None and m.robot not in robots:
            robots.append(m.robot)
    has = "; ".join("%s has %s" % (r, ", ".join(served[r]) if r in served else "no interface")
                    for r in robots)
    return ("no live action interface serves %s%s%s: start an interface for each, or plan "
            "without them (a scenario's robots.<robot>.capabilities are the interfaces its robot "
            "has, and the planner gives it no other action)"
            % (", ".join(m.text() for m in missing),
               " after %.1f s" % waited if waited else "", ("; " + has) if has else ""))
