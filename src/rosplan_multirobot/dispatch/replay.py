"""Replay a run's dispatches and feedback on the PDDL semantics: did any action start while one of
its conditions was false?

The state starts as the problem's initial state and changes as the effects' owner changes the
knowledge base: an action's at-start effects when its ACTION_ENABLED arrives, its at-end effects
with its ACTION_SUCCEEDED_TO_GOAL_STATE, and an ACTION_FAILED after ACTION_ENABLED undoes exactly
what its start changed. At every ACTION_ENABLED the action's at-start and over-all conditions are
evaluated in the state just before its effects: each false one is a violation. Feedback with
plan_id 0 (upstream's interfaces) belongs to the latest plan that dispatched that action id.
"""
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.pddl import Domain, GroundAction, Problem, State, ground_action

from .ledger import CANCEL_ACTION


@dataclass(frozen=True)
class Violation:
    time: float
    plan_id: int
    action_id: int
    action: str
    false_conditions: Tuple[str, ...]


@dataclass
class ReplayResult:
    starts: int = 0                  # ACTION_ENABLED replayed
    successes: int = 0
    violations: List[Violation] = field(default_factory=list)
    unknown: List[str] = field(default_factory=list)    # feedback that matched no dispatch
    state: Optional[State] = None    # the state at the end of the run


@dataclass
class _Running:
    action: GroundAction
    duration: float
    text: str
    before: Optional[State] = None      # state copies around the at-start effects
    after: Optional[State] = None


# (time, 'dispatch' | 'feedback', message with ActionDispatch / ActionFeedback fields: a ROS
# message or a bag reader's record, so not typed here)
RecordedEvent = Tuple[float, str, Any]


def replay(domain: Domain, problem: Problem, events: Iterable[RecordedEvent]) -> ReplayResult:
    """events: (time, 'dispatch' | 'feedback', message) in the order they happened."""
    state = problem.init.copy()
    result = ReplayResult()
    dispatched: Dict[Tuple[int, int], _Running] = {}
    latest_plan_of: Dict[int, int] = {}
    for t, kind, msg in events:
        if kind == "dispatch":
            if msg.name == CANCEL_ACTION:
                continue
            values = {kv.key: kv.value for kv in msg.parameters}
            operator = domain.actions.get(msg.name.lower())
            if operator is None:
                result.unknown.append("dispatch of unknown action %r" % msg.name)
                continue
            args = [values.get(name, "") for name, _ in operator.parameters]
            try:
                action = ground_action(domain, problem, msg.name, args)
            except ValueError as e:
                result.unknown.append("dispatch %d of plan %d: %s" % (msg.action_id, msg.plan_id, e))
                continue
            text = "(%s)" % " ".join([msg.name] + args)
            dispatched[(msg.plan_id, msg.action_id)] = _Running(action, float(msg.duration), text)
            latest_plan_of[msg.action_id] = msg.plan_id
            continue
        plan_id = msg.plan_id or latest_plan_of.get(msg.action_id, 0)
        run = dispatched.get((plan_id, msg.action_id))
        code = fb.status_code(msg.status)
        if run is None or code is None:
            result.unknown.append("feedback %s for action %d of plan %d"
                                  % (fb.status_text(msg.status), msg.action_id, plan_id))
            continue
        if code == fb.ENABLED and run.before is None:
            result.starts += 1
            missing = run.action.unsatisfied("at_start", state) + run.action.unsatisfied("over_all", state)
            if missing:
                result.violations.append(Violation(t, plan_id, msg.action_id, run.text,
                                                   tuple(missing)))
            run.before = state.copy()
            run.action.apply("at_start", state, run.duration)
            run.after = state.copy()
        elif code == fb.SUCCEEDED:
            if run.before is None:       # a success without ENABLED gets both halves
                run.action.apply("at_start", state, run.duration)
            run.action.apply("at_end", state, run.duration)
            result.successes += 1
            dispatched.pop((plan_id, msg.action_id))
        elif code in (fb.FAILED, fb.PRECONDITION_FALSE):
            if run.before is not None and run.after is not None:   # set together at ENABLED
                _undo(state, run.before, run.after)
            dispatched.pop((plan_id, msg.action_id))
    result.state = state
    return result


def _undo(state: State, before: State, after: State) -> None:
    """Put back what the start changed (before -> after), nothing else."""
    for atom in after.facts - before.facts:
        state.facts.discard(atom)
    for atom in before.facts - after.facts:
        state.facts.add(atom)
    for key, value in before.fluents.items():
        if after.fluents.get(key) != value:
            state.fluents[key] = value


def events_of(dispatches: Sequence[Tuple[float, Any]],
              feedback: Sequence[Tuple[float, Any]]) -> List[RecordedEvent]:
    """(time, kind, message) of recorded dispatches and feedback, in record order (a dispatch
    before feedback recorded at the same instant)."""
    merged = [(t, 0, i, "dispatch", m) for i, (t, m) in enumerate(dispatches)]
    merged += [(t, 1, i, "feedback", m) for i, (t, m) in enumerate(feedback)]
    merged.sort(key=lambda e: (e[0], e[1], e[2]))
    return [(t, kind, m) for t, _, _, kind, m in merged]
