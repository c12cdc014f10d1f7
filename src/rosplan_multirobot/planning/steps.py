"""Turn read plan lines into PlanSteps in the domain's spelling, sorted by start time."""
from typing import List, Sequence

from rosplan_multirobot.pddl import Domain, PlanStep, Problem

from .readers import PlanLine, PlanReadError, parse_plan_line, read_plan_output


def to_plan_steps(domain: Domain, problem: Problem, lines: Sequence[PlanLine]) -> List[PlanStep]:
    """Match each line to an operator and objects (case-insensitively); raise PlanReadError."""
    actions = {name.lower(): action for name, action in domain.actions.items()}
    objects = {name.lower(): name for name in problem.objects}
    objects.update({name.lower(): name for name in getattr(domain, "constants", {}) or {}})
    steps = []
    for line in lines:
        where = f"plan line {line.line_number} ({line.name} {' '.join(line.args)})"
        action = actions.get(line.name.lower())
        if action is None:
            raise PlanReadError(f"{where}: the domain has no action {line.name!r}")
        if len(line.args) != len(action.parameters):
            raise PlanReadError(f"{where}: {action.name} takes {len(action.parameters)} parameters, "
                                f"the plan gives {len(line.args)}")
        unknown = [arg for arg in line.args if arg.lower() not in objects]
        if unknown:
            raise PlanReadError(f"{where}: unknown object(s) {', '.join(unknown)}")
        if line.duration is None and action.durative:
            raise PlanReadError(f"{where}: durative action {action.name} has no [duration]")
        if line.start < 0:
            raise PlanReadError(f"{where}: negative start time {line.start}")
        args = tuple(objects[arg.lower()] for arg in line.args)
        steps.append((line.start, line.line_number,
                      PlanStep(line.start, action.name, args, line.duration or 0.0)))
    # LPG lists a plan grouped by robot, not by time; ties keep the planner's order
    return [step for _, _, step in sorted(steps, key=lambda item: (item[0], item[1]))]


def makespan(steps: Sequence[PlanStep]) -> float:
    return max((step.start + step.duration for step in steps), default=0.0)


MAX_PLAN_BYTES = 4_000_000
MAX_PLAN_ACTIONS = 10_000


def read_plan_steps(domain: Domain, problem: Problem, text: str, plan_format: str = "auto",
                    max_bytes: int = MAX_PLAN_BYTES,
                    max_actions: int = MAX_PLAN_ACTIONS) -> List[PlanStep]:
    """The plan in a planner's text as PlanSteps. A text without plan lines is the empty plan
    when the problem's goal holds in its initial state (the planner had nothing to do), and
    PlanReadError ("no plan found") otherwise. A text over max_bytes or a plan of more than
    max_actions actions is refused before anything is built from it."""
    size = len(text.encode("utf-8", errors="replace")) if len(text) * 4 > max_bytes else len(text)
    if size > max_bytes:
        raise PlanReadError(f"the plan text has {size} bytes, more than the limit of {max_bytes}")
    try:
        lines = read_plan_output(text, plan_format)
    except PlanReadError:
        if problem.goal.holds(problem.init) and not _has_plan_line(text):
            return []
        raise
    if len(lines) > max_actions:
        raise PlanReadError(f"the plan has {len(lines)} actions, more than the limit of {max_actions}")
    return to_plan_steps(domain, problem, lines)


def _has_plan_line(text: str) -> bool:
    for number, line in enumerate(text.splitlines(), 1):
        try:
            if parse_plan_line(line, number) is not None:
                return True
        except PlanReadError:
            return True
    return False
