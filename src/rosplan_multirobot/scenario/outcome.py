"""What `scenario run` decides and says about a run, without ROS (ros/nodes/scenario_run.py feeds it):
the launch arguments in force, whether a bag is recorded, when the run has taken too long, and
which actions failed and why.

The default timeout follows the plan (RunDeadline): a plan may run, in simulated seconds from its
first dispatch, for what its drives may take by their own path timeouts along the longest chain
of one robot's actions -- its planned makespan x path_timeout_factor + path_timeout_margin per
action of its busiest robot (or that many path_timeout, when fixed) -- plus PLAN_MARGIN. (The
dispatcher's action_timeout_factor is no guide: the generator derives it from the world's longest
path in units of the shortest drive, 200 for the clinic.) Before the first plan and between
plans (the mission waits cancel_wait for cancelled actions, then plans again) the planner gets
PLAN_WAIT wall seconds. Sim time is the monitor's clock, so real_time_factor does not matter;
sim time standing still for STALL wall seconds while a plan runs ends the run too.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence

from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from .progress import ActionRecord, ActionState, MissionProgress, PlanRecord

PLAN_WAIT = 300.0        # wall seconds for a plan to come (start-up and planning)
PLAN_MARGIN = 60.0       # simulated seconds a plan may run beyond makespan x factor
STALL = 120.0            # wall seconds of sim time standing still while a plan runs
TERMINAL = (ActionState.DONE, ActionState.FAILED, ActionState.CANCELLED)


def launch_values(launch_path: str, pairs: Sequence[str] = ()) -> Dict[str, str]:
    """The top-level <arg> defaults of a generated launch file, with NAME:=VALUE pairs applied."""
    root = ET.parse(launch_path).getroot()
    values = {a.get("name", ""): a.get("default", "") for a in root.findall("arg")}
    for pair in pairs:
        name, _, value = pair.partition(":=")
        values[name] = value
    return values


def with_recording(pairs: Sequence[str], scenario_launch: Mapping[str, object]) -> List[str]:
    """The launch pairs with record:=true added unless the scenario's `launch:` section or a pair
    sets record: `run` ends with the analysis of the run's bag."""
    if "record" in scenario_launch or any(p.partition(":=")[0] == "record" for p in pairs):
        return list(pairs)
    return list(pairs) + ["record:=true"]


def makespan(plan: PlanRecord) -> float:
    """The plan's planned makespan: its latest planned start + duration."""
    return max((a.planned_start + a.planned_duration for a in plan.actions.values()), default=0.0)


def plan_over(plan: PlanRecord) -> bool:
    """Whether the plan has ended: an action failed (the dispatcher gives the plan up) or every
    action has ended."""
    states = [a.state for a in plan.actions.values()]
    return ActionState.FAILED in states or bool(states) and all(s in TERMINAL for s in states)


def action_text(rec: ActionRecord, robot_key: str) -> str:
    robot = rec.robot(robot_key)
    return "%s%s" % (rec.text(), " of %s" % robot if robot else "")


@dataclass
class RunDeadline:
    """Whether a run has taken too long: a fixed wall limit (`--timeout`), or by the plan (the
    module doc; path_factor, path_margin and path_timeout are the launch's path_timeout_factor,
    path_timeout_margin and path_timeout). check() is called with the wall and simulated clocks
    at every step of the watch loop; it returns why the run timed out, or None."""
    path_factor: float = 3.0
    path_margin: float = 20.0
    path_timeout: float = 0.0              # a drive's fixed timeout (0: from its duration)
    fixed: Optional[float] = None          # wall seconds, when given
    cancel_wait: float = 0.0               # wall seconds the mission waits after a failed plan
    robot_key: str = DEFAULT_VOCABULARY.robot_key   # the scenario's (scenario_run passes it)
    plan_wait: float = PLAN_WAIT
    margin: float = PLAN_MARGIN
    stall: float = STALL

    def __post_init__(self) -> None:
        self.start: Optional[float] = None
        self.waiting_since: Optional[float] = None   # wall time a plan was first awaited
        self.waiting_for: int = 0                      # plans seen when the wait began
        self.sim_seen: Optional[float] = None
        self.sim_moved_at: Optional[float] = None      # wall time sim time last advanced

    def chain(self, plan: PlanRecord) -> int:
        """Actions of the plan's busiest robot (at least 1)."""
        per: Dict[str, int] = {}
        for a in plan.actions.values():
            robot = a.robot(self.robot_key)
            per[robot] = per.get(robot, 0) + 1
        return max([1] + [n for r, n in per.items() if r])

    def budget(self, plan: PlanRecord) -> float:
        """Simulated seconds plan may run from its first dispatch."""
        span, chain = makespan(plan), self.chain(plan)
        slow = span * max(self.path_factor, 1.0) + chain * self.path_margin
        if self.path_timeout > 0:
            slow = max(slow, span + chain * self.path_timeout)
        return slow + self.margin

    def describe(self) -> str:
        if self.fixed is not None:
            return "a fixed %.0f s (--timeout)" % self.fixed
        return ("by the plan: makespan x %g + %.0f s per action of the busiest robot + %.0f s of "
                "sim time per plan, %.0f s for a plan to come"
                % (max(self.path_factor, 1.0), self.path_margin, self.margin, self.plan_wait))

    def check(self, progress: MissionProgress, wall: float, sim: float) -> Optional[str]:
        if self.start is None:
            self.start = wall
        if self.fixed is not None:
            if wall - self.start > self.fixed:
                return "the mission did not end within %.0f s (--timeout)" % self.fixed
            return None
        plan = progress.history[-1] if progress.history else None
        if plan is None or plan.first_dispatch is None or plan_over(plan):
            if self.waiting_since is None or self.waiting_for != progress.plans:
                self.waiting_since, self.waiting_for = wall, progress.plans
            allowed = self.plan_wait + (self.cancel_wait if plan is not None else 0.0)
            if wall - self.waiting_since > allowed:
                if plan is None or plan.first_dispatch is None:
                    return ("no plan was dispatched within %.0f s (%s)"
                            % (allowed, progress.stage))
                return ("plan %d ended and no new plan was dispatched within %.0f s (%s)"
                        % (plan.index, allowed, progress.stage))
            return None
        self.waiting_since = None
        if self.sim_seen is None or sim > self.sim_seen:
            self.sim_seen, self.sim_moved_at = sim, wall
        assert self.sim_moved_at is not None
        if wall - self.sim_moved_at > self.stall:
            return "simulated time stood still for %.0f s while plan %d ran" % (self.stall, plan.index)
        budget = self.budget(plan)
        if sim - plan.first_dispatch > budget:
            return ("plan %d did not end within %.0f s of sim time (its makespan %.1f s x %g + "
                    "%d action(s) x %.0f s + %.0f s)"
                    % (plan.index, budget, makespan(plan), max(self.path_factor, 1.0),
                       self.chain(plan), self.path_margin, self.margin))
        return None


def arrival_check(goal_ends: Mapping[str, str], arrivals: Mapping[str, Mapping[str, object]],
                  counted: Sequence[str]) -> str:
    """The analysis's word on the scenario's goal waypoints (a robot has arrived when its last
    pose is on a slot of its goal waypoint, which its last drive went to), set against what the
    progress line counted (a drive to the goal waypoint succeeded)."""
    by_pose = sorted(r for r, end in goal_ends.items()
                     if arrivals.get(r, {}).get("goal") == end and arrivals.get(r, {}).get("arrived"))
    line = "goal waypoints reached (on a slot of each, by pose): %d/%d%s" % (
        len(by_pose), len(goal_ends), " (%s)" % ", ".join(by_pose) if by_pose else "")
    if by_pose != sorted(counted):
        line += "; the progress count (drive to it succeeded) said %d/%d%s" % (
            len(counted), len(goal_ends), " (%s)" % ", ".join(sorted(counted)) if counted else "")
    return line


def explain(progress: MissionProgress, now: Optional[float] = None) -> List[str]:
    """Why the mission went wrong, one line each: every failed action of every plan with its
    robot and the interface's reason, then the current plan's actions still running (with how
    long they have run at sim time `now`) or never dispatched."""
    lines = []
    key = progress.robot_key
    for plan in progress.history:
        for rec in sorted(plan.actions.values(), key=lambda r: r.action_id):
            if rec.state == ActionState.FAILED:
                lines.append("failed: plan %d action %d %s: %s" % (
                    plan.index, rec.action_id, action_text(rec, key),
                    rec.reason or "no reason given by its interface"))
    if progress.history and not progress.finished:
        plan = progress.history[-1]
        waiting = []
        for rec in sorted(plan.actions.values(), key=lambda r: r.action_id):
            if rec.state in (ActionState.DISPATCHED, ActionState.RUNNING):
                since = rec.started if rec.started is not None else rec.dispatched
                ran = (" for %.1f s (planned %.1f s)" % (now - since, rec.planned_duration)
                       if now is not None and since is not None else "")
                lines.append("still %s: plan %d action %d %s%s" % (
                    "running" if rec.state == ActionState.RUNNING else "dispatched, not started",
                    plan.index, rec.action_id, action_text(rec, key), ran))
            elif rec.state == ActionState.PLANNED:
                waiting.append(rec.text())
        if waiting:
            lines.append("not dispatched yet: %d action(s) of plan %d, first %s"
                         % (len(waiting), plan.index, waiting[0]))
    if progress.detail and not progress.finished:
        lines.append("mission: %s" % progress.detail)
    return lines
