"""Mission progress from the plan, dispatch, feedback and mission-status messages, without ROS:
the ROS monitor (ros/scenario_gui.py) feeds plain values in, the CLI prints `line()`, the GUI
shows `snapshot()`. Time comes in as an argument (the ROS clock), never read here.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional

# ActionFeedback status codes (msg/ActionFeedback.msg).
ACTION_ENABLED = 1
ACTION_SUCCEEDED = 2
ACTION_FAILED = 10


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
    state: str = "planned"           # planned, dispatched, running, done, failed

    @property
    def robot(self) -> str:
        return self.params.get("v", "")

    def text(self) -> str:
        return "(%s %s)" % (self.name, " ".join(self.params.values()))


@dataclass
class MissionProgress:
    goal_ends: Dict[str, str]                       # robot -> end waypoint of the scenario
    plan_id: Optional[int] = None
    actions: Dict[int, ActionRecord] = field(default_factory=dict)
    arrived: Dict[str, float] = field(default_factory=dict)
    plans: int = 0
    stage: str = "waiting for a plan"
    finished: bool = False
    goal_achieved: bool = False
    detail: str = ""

    def on_plan(self, plan_id: int, actions: List[dict]) -> None:
        """A new plan (each action: action_id, name, params, dispatch_time, duration). A replan
        starts the count afresh; robots that already arrived stay arrived."""
        self.plan_id = plan_id
        self.plans += 1
        self.actions = {a["action_id"]: ActionRecord(
            a["action_id"], a["name"], dict(a["params"]), float(a.get("dispatch_time", 0.0)),
            float(a.get("duration", 0.0))) for a in actions}
        self.stage = "dispatching plan %d" % plan_id

    def _record(self, plan_id: int, action_id: int) -> Optional[ActionRecord]:
        if self.plan_id is not None and plan_id != self.plan_id:
            return None  # a message of an earlier plan
        return self.actions.get(action_id)

    def on_dispatch(self, plan_id: int, action_id: int, name: str, params: Dict[str, str],
                    now: float) -> None:
        rec = self._record(plan_id, action_id)
        if rec is None and (self.plan_id is None or plan_id == self.plan_id):
            # dispatched without a plan message seen (joined late): track it anyway
            rec = self.actions[action_id] = ActionRecord(action_id, name, dict(params))
            self.plan_id = plan_id
        if rec is not None:
            rec.dispatched, rec.state = now, "dispatched"

    def on_feedback(self, plan_id: int, action_id: int, status: int, now: float) -> None:
        rec = self._record(plan_id, action_id)
        if rec is None:
            return
        if status == ACTION_ENABLED:
            rec.started, rec.state = now, "running"
        elif status == ACTION_SUCCEEDED:
            rec.ended, rec.state = now, "done"
            robot, to = rec.params.get("v"), rec.params.get("to")
            if rec.name == "goto_waypoint" and robot in self.goal_ends:
                if self.goal_ends[robot] == to:
                    self.arrived[robot] = now
                else:
                    self.arrived.pop(robot, None)  # left its end point again
        elif status == ACTION_FAILED:
            rec.ended, rec.state = now, "failed"

    def on_status(self, stage: str, ok: bool, goal_achieved: bool, final: bool,
                  detail: str) -> None:
        self.stage = "%s %s" % (stage, "ok" if ok else "failed")
        self.detail = detail
        if final:
            self.finished, self.goal_achieved = True, goal_achieved

    def counts(self) -> Dict[str, int]:
        c = {"total": len(self.actions), "done": 0, "running": 0, "failed": 0}
        for rec in self.actions.values():
            if rec.state == "done":
                c["done"] += 1
            elif rec.state in ("dispatched", "running"):
                c["running"] += 1
            elif rec.state == "failed":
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
        return text

    def snapshot(self) -> dict:
        """JSON-ready state for the GUI's live view (the action timeline)."""
        return {
            "counts": self.counts(), "arrived": sorted(self.arrived), "robots": sorted(self.goal_ends),
            "stage": self.stage, "finished": self.finished, "goal_achieved": self.goal_achieved,
            "detail": self.detail, "plans": self.plans,
            "actions": [{"id": r.action_id, "name": r.name, "text": r.text(), "robot": r.robot,
                         "planned_start": r.planned_start, "planned_duration": r.planned_duration,
                         "dispatched": r.dispatched, "started": r.started, "ended": r.ended,
                         "state": r.state}
                        for r in sorted(self.actions.values(), key=lambda r: r.action_id)],
        }
