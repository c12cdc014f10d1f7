"""Mission progress from the plan, dispatch, feedback and mission-status messages, without ROS:
the ROS monitor (ros/nodes/scenario_gui.py) feeds plain values in, the CLI prints `line()`, the GUI
shows `snapshot()`. Time comes in as an argument (the ROS clock), never read here.

The counts are the current plan's; every plan of the mission stays in the snapshot (the GUI's
timeline shows replans). The robot of an action is its parameter named by the dispatcher's robot
parameter key (dispatch/plan.py's rule).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Dict, List, Optional

from ..dispatch.ledger import CANCEL_ACTION
from ..dispatch.plan import DEFAULT_ROBOT_KEY, robot_of
from ..pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY

# ActionFeedback status codes (rosplan_dispatch_msgs/msg/ActionFeedback.msg).
ACTION_PRECONDITION_FALSE = 0
ACTION_ENABLED = 1
ACTION_SUCCEEDED = 2
ACTION_FAILED = 10


def parse_door_states(text: str) -> Dict[str, bool]:
    """The simulator's /door_states text, "a=closed,b=open", as door -> open; malformed parts
    are skipped."""
    states = {}
    for part in text.split(","):
        name, _, state = part.strip().partition("=")
        if name and state in ("open", "closed"):
            states[name] = state == "open"
    return states


class ActionState(str, Enum):
    PLANNED = "planned"
    DISPATCHED = "dispatched"
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"
    CANCELLED = "cancelled"


@dataclass
class ActionRecord:
    action_id: int
    name: str
    params: Dict[str, str]
    planned_start: float = 0.0
    planned_duration: float = 0.0
    dispatched: Optional[float] = None
    started: Optional[float] = None
    ended: Optional[float] = None
    state: ActionState = ActionState.PLANNED
    cancel_requested: bool = False
    reason: str = ""          # the interface's reason for a failure (its feedback's `reason`)

    def robot(self, robot_key: str = DEFAULT_ROBOT_KEY) -> str:
        return robot_of(self.params, robot_key) or ""

    def text(self) -> str:
        return "(%s %s)" % (self.name, " ".join(self.params.values()))


@dataclass
class PlanRecord:
    plan_id: int
    index: int                                      # 1, 2, ... in the order plans arrived
    actions: Dict[int, ActionRecord] = field(default_factory=dict)
    first_dispatch: Optional[float] = None
    spliced: int = 0            # plans spliced into it


@dataclass
class MissionProgress:
    goal_ends: Dict[str, str]                       # robot -> end waypoint of the scenario
    robot_key: str = DEFAULT_ROBOT_KEY
    plan_id: Optional[int] = None
    # the scenario's drive operator and its destination parameter (its vocabulary's): a
    # robot has arrived when a drive to its end point succeeded
    drive: str = DEFAULT_VOCABULARY.drive
    to_key: str = DEFAULT_VOCABULARY.to_key
    history: List[PlanRecord] = field(default_factory=list)
    arrived: Dict[str, float] = field(default_factory=dict)
    doors: Dict[str, bool] = field(default_factory=dict)   # door -> open, as the simulator says
    stage: str = "waiting for a plan"
    orders: List[Dict[str, Any]] = field(default_factory=list)    # goal orders, as ~status has them
    finished: bool = False
    goal_achieved: bool = False
    detail: str = ""

    @property
    def plans(self) -> int:
        return len(self.history)

    @property
    def actions(self) -> Dict[int, ActionRecord]:
        """The current plan's actions."""
        return self.history[-1].actions if self.history else {}

    def on_plan(self, plan_id: int, actions: List[Dict[str, Any]]) -> None:
        """A new plan (each action: action_id, name, params, dispatch_time, duration). A replan
        starts the count afresh; robots that already arrived stay arrived."""
        self.plan_id = plan_id
        self.history.append(PlanRecord(plan_id, len(self.history) + 1, {a["action_id"]: ActionRecord(
            a["action_id"], a["name"], dict(a["params"]), float(a.get("dispatch_time", 0.0)),
            float(a.get("duration", 0.0))) for a in actions}))
        self.stage = "dispatching plan %d" % plan_id

    def _plan(self, plan_id: int) -> Optional[PlanRecord]:
        for plan in reversed(self.history):
            if plan.plan_id == plan_id:
                return plan
        return None

    def on_dispatch(self, plan_id: int, action_id: int, name: str, params: Dict[str, str],
                    now: float, planned_start: float = 0.0, planned_duration: float = 0.0) -> None:
        """An action dispatched; planned_start and planned_duration: the dispatch message's
        dispatch_time and duration, the planned times of an action no plan message listed (one
        spliced into the running plan, dispatch/splice.py: its start moved to the splice's
        moment; or one of a plan whose message was missed)."""
        plan = self._plan(plan_id)
        if name == CANCEL_ACTION:
            rec = plan.actions.get(action_id) if plan else None
            if rec is not None:
                rec.cancel_requested = True
            return
        if plan is None:
            # dispatched without a plan message seen (joined late, or the message was lost):
            # a new plan all the same
            self.on_plan(plan_id, [])
            plan = self.history[-1]
        elif plan is not self.history[-1] and action_id not in plan.actions:
            self._spliced(plan)
        rec = plan.actions.get(action_id)
        if rec is None:
            rec = plan.actions[action_id] = ActionRecord(action_id, name, dict(params),
                                                         planned_start, planned_duration)
        if plan.first_dispatch is None:
            plan.first_dispatch = now
        rec.dispatched, rec.state = now, ActionState.DISPATCHED

    def _spliced(self, plan: PlanRecord) -> None:
        """A new action of an earlier plan: the plans parsed since, never dispatched under their
        own ids, were spliced into it (goal orders, docs/goal-orders.md); it is current again."""
        later = self.history[self.history.index(plan) + 1:]
        if any(p.first_dispatch is not None for p in later):
            return
        self.history = [p for p in self.history if p not in later and p is not plan] + [plan]
        for i, p in enumerate(self.history):
            p.index = i + 1
        self.plan_id = plan.plan_id
        self.stage = "dispatching plan %d (%d plans spliced in)" % (plan.plan_id, len(later) + plan.spliced)
        plan.spliced += len(later)

    def on_goals(self, goals: List[Dict[str, Any]]) -> None:
        """Every goal order and its state (MissionStatus.goals)."""
        self.orders = list(goals)

    def on_feedback(self, plan_id: int, action_id: int, status: int, now: float,
                    reason: str = "") -> None:
        """An action's feedback; reason: the interface's for a failure."""
        plan = self._plan(plan_id)
        rec = plan.actions.get(action_id) if plan else None
        if rec is None:
            return
        if status == ACTION_ENABLED:
            if rec.state in (ActionState.PLANNED, ActionState.DISPATCHED):
                rec.started, rec.state = now, ActionState.RUNNING
        elif status == ACTION_SUCCEEDED:
            rec.ended, rec.state = now, ActionState.DONE
            if plan is not self.history[-1]:
                return  # a late success of an earlier plan says nothing about the goal now
            robot, to = rec.robot(self.robot_key), rec.params.get(self.to_key)
            if rec.name == self.drive and robot in self.goal_ends:
                if self.goal_ends[robot] == to:
                    self.arrived[robot] = now
                else:
                    self.arrived.pop(robot, None)  # left its end point again
        elif status in (ACTION_FAILED, ACTION_PRECONDITION_FALSE):
            superseded = plan is not self.history[-1]
            rec.ended, rec.reason = now, reason
            rec.state = (ActionState.CANCELLED if rec.cancel_requested or superseded
                         else ActionState.FAILED)

    def on_status(self, stage: str, ok: bool, goal_achieved: bool, final: bool,
                  detail: str) -> None:
        self.stage = "%s %s" % (stage, "ok" if ok else "failed")
        self.detail = detail
        if final:
            self.finished, self.goal_achieved = True, goal_achieved

    def on_doors(self, text: str) -> None:
        """The simulator's /door_states text (parse_door_states)."""
        self.doors.update(parse_door_states(text))

    def counts(self) -> Dict[str, int]:
        c = {"total": len(self.actions), "done": 0, "running": 0, "failed": 0}
        for rec in self.actions.values():
            if rec.state == ActionState.DONE:
                c["done"] += 1
            elif rec.state in (ActionState.DISPATCHED, ActionState.RUNNING):
                c["running"] += 1
            elif rec.state in (ActionState.FAILED, ActionState.CANCELLED):
                c["failed"] += 1
        return c

    def line(self) -> str:
        c = self.counts()
        arrived = sorted(self.arrived)
        text = ("actions %d/%d done, %d running, %d failed | robots arrived %d/%d%s | %s"
                % (c["done"], c["total"], c["running"], c["failed"], len(arrived),
                   len(self.goal_ends), (" (%s)" % ", ".join(arrived)) if arrived else "",
                   self.stage))
        if self.plans > 1:
            text += " | plan %d" % self.plans
        if self.orders:
            states = Counter(str(o.get("state")) for o in self.orders)
            text += " | orders %d/%d achieved%s" % (states.pop("achieved", 0), len(self.orders), "".join(
                ", %d %s" % (n, state) for state, n in sorted(states.items())))
        return text

    def snapshot(self) -> Dict[str, Any]:
        """JSON-ready state for the GUI's live view: the current plan's counts, every plan's
        actions (the timeline), door states."""
        actions, plans = [], []
        for plan in self.history:
            plans.append({"plan": plan.index, "plan_id": plan.plan_id,
                          "first_dispatch": plan.first_dispatch})
            for r in sorted(plan.actions.values(), key=lambda r: r.action_id):
                actions.append({
                    "plan": plan.index, "plan_id": plan.plan_id, "id": r.action_id,
                    "name": r.name, "text": r.text(), "robot": r.robot(self.robot_key),
                    "planned_start": r.planned_start, "planned_duration": r.planned_duration,
                    "dispatched": r.dispatched, "started": r.started, "ended": r.ended,
                    "state": r.state.value, "reason": r.reason})
        return {
            "counts": self.counts(), "arrived": sorted(self.arrived), "robots": sorted(self.goal_ends),
            "stage": self.stage, "finished": self.finished, "goal_achieved": self.goal_achieved,
            "detail": self.detail, "plans": plans, "actions": actions, "robot_key": self.robot_key,
            "doors": {d: ("open" if o else "closed") for d, o in sorted(self.doors.items())},
            "orders": [dict(o) for o in self.orders],
        }
