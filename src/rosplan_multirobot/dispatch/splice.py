"""A plan for new goals spliced into the plan being dispatched (issue 30), without stopping it.

The new plan is planned from the state the running plan will leave: `projected_state` applies
the effects of every action of it that has not ended (the at-start effects of those not yet
accepted, then the at-end effects of all, in the order of their planned happenings). Its actions
are appended to the running plan's (`splice`): numbered after them, their planned times moved to
the moment of the splice, and ordered in the plan graph after every unfinished action they
depend on: one of the same robot (a robot finishes what it was doing first), or one whose
effects touch an atom or fluent the new action reads or changes (what the new plan assumed is
what the running plan makes). Robots with nothing left to do start at once; the dispatcher's
condition checks make the others wait for their own running actions to end.

Pure: no clock is read (the shift is given), nothing is changed in place.
"""
from dataclasses import replace
from typing import Dict, FrozenSet, Iterable, List, Optional, Sequence, Set, Tuple

from rosplan_multirobot.pddl import State
from rosplan_multirobot.pddl.state import AtomKey
from rosplan_multirobot.planning.graph import (
    ACTION_END,
    INTERFERENCE,
    PLAN_START_ID,
    PlanEdge,
    PlanGraph,
    PlanNode,
    end_node_id,
    start_node_id,
)

from .interference import WHENS, conditions_of, effects_of
from .plan import ActionRecord, ActionStatus, PlanItem

UNFINISHED = (ActionStatus.WAITING, ActionStatus.DISPATCHED, ActionStatus.EXECUTING)


def unfinished(items: Sequence[PlanItem], records: Sequence[ActionRecord]) -> List[PlanItem]:
    return [i for i in items if records[i.action_id].status in UNFINISHED]


def busy_robots(items: Sequence[PlanItem], records: Sequence[ActionRecord]) -> Set[str]:
    """The robots with an action of the plan that has not ended."""
    return {i.robot for i in unfinished(items, records) if i.robot is not None}


def projected_state(items: Sequence[PlanItem], records: Sequence[ActionRecord], state: State) -> State:
    """`state` after every unfinished action of the plan has run to its end."""
    happenings: List[Tuple[float, int, int, PlanItem, str]] = []
    for item in unfinished(items, records):
        end = item.step.start + item.step.duration
        # an action not yet accepted (waiting, or dispatched without ACTION_ENABLED) has not
        # written its at-start effects: a robot would otherwise stand at both ends of a drive
        if records[item.action_id].enable_time is None:
            happenings.append((item.step.start, 1, item.action_id, item, "at_start"))
        happenings.append((end, 0, item.action_id, item, "at_end"))   # ends first at one time
    after = state.copy()
    for _, _, _, item, when in sorted(happenings, key=lambda h: h[:3]):
        item.action.apply(when, after, item.step.duration)
    return after


def state_delta(before: State, after: State) -> Tuple[List[AtomKey], List[AtomKey]]:
    """(facts added, facts deleted) from `before` to `after`, sorted."""
    return sorted(after.facts - before.facts), sorted(before.facts - after.facts)


def _touched(item: PlanItem) -> Tuple[FrozenSet[AtomKey], FrozenSet[AtomKey]]:
    """(atoms, fluents) the action's conditions or effects name."""
    effect_lits, effect_fluents = effects_of(item.action)
    cond_lits, cond_fluents = conditions_of(item.action, WHENS)
    return (frozenset(atom for _, atom in effect_lits | cond_lits),
            frozenset(effect_fluents | cond_fluents))


def _written(item: PlanItem) -> Tuple[FrozenSet[AtomKey], FrozenSet[AtomKey]]:
    lits, fluents = effects_of(item.action)
    return frozenset(atom for _, atom in lits), frozenset(fluents)


def after_which(running: Sequence[PlanItem], new: Sequence[PlanItem]) -> Dict[int, List[int]]:
    """new item's action id -> the running actions it must follow (same robot, or effects that
    touch what it reads or changes)."""
    written = {o.action_id: _written(o) for o in running}
    out: Dict[int, List[int]] = {}
    for n in new:
        atoms, fluents = _touched(n)
        out[n.action_id] = [o.action_id for o in running
                            if (n.robot is not None and o.robot == n.robot)
                            or not written[o.action_id][0].isdisjoint(atoms)
                            or not written[o.action_id][1].isdisjoint(fluents)]
    return out


def renumbered(items: Sequence[PlanItem], offset: int, shift: float) -> List[PlanItem]:
    """`items` numbered from `offset` on, their planned starts moved by `shift` seconds."""
    return [replace(i, action_id=i.action_id + offset, step=replace(i.step, start=i.step.start + shift))
            for i in items]


def splice(items: Sequence[PlanItem], records: Sequence[ActionRecord], graph: Optional[PlanGraph],
           new_items: Sequence[PlanItem], new_graph: Optional[PlanGraph],
           shift: float) -> Tuple[List[PlanItem], Optional[PlanGraph]]:
    """(the new items renumbered after `items`, the graph of both plans) — None for the graph
    when either plan has none (the dispatcher then orders by the list alone)."""
    offset = len(items)
    if [i.action_id for i in new_items] != list(range(len(new_items))):
        raise ValueError("the plan to splice must number its actions 0..%d in order" % (len(new_items) - 1))
    added = renumbered(new_items, offset, shift)
    if graph is None or new_graph is None:
        return added, None
    nodes: List[PlanNode] = list(graph.nodes)
    for node in new_graph.nodes:
        if node.action_index < 0:
            continue        # the new plan's start is the running plan's: node 0 stands for both
        index = node.action_index + offset
        node_id = end_node_id(index) if node.kind == ACTION_END else start_node_id(index)
        nodes.append(replace(node, node_id=node_id, action_index=index, time=node.time + shift))

    def moved(node_id: int) -> int:
        return PLAN_START_ID if node_id == PLAN_START_ID else node_id + 2 * offset

    edges = [replace(e, edge_id=k) for k, e in enumerate(graph.edges)]
    for e in new_graph.edges:
        edges.append(replace(e, edge_id=len(edges), source=moved(e.source), sink=moved(e.sink),
                             reasons=list(e.reasons)))
    for sink, sources in after_which(unfinished(items, records), added).items():
        for source in sources:
            edges.append(PlanEdge(len(edges), INTERFERENCE, end_node_id(source), start_node_id(sink),
                                  reasons=["spliced after action %d" % source]))
    return added, PlanGraph(list(graph.steps) + [i.step for i in added], nodes, edges)


def fact_texts(facts: Iterable[AtomKey]) -> List[str]:
    """Facts as the problem interface's ~assumed_facts / ~excluded_facts take them."""
    return [" ".join(f) for f in facts]
