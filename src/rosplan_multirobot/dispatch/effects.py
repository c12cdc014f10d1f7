"""The dispatcher as the owner of the effects (its ~apply_effects, for robots that only report):
what an action interface would write to the knowledge base, written when the feedback that
carries it is one the core accepts, so no effect is applied twice; and, whoever owns them, the
at-start effects of an action whose interface died undone (nobody else is left to).

Pure: the knowledge base is a KnowledgeStore (actions/lifecycle.py) over any KnowledgeBase; the
ROS node (ros/nodes/dispatcher.py) hands the feedback in."""
from __future__ import annotations

from typing import Dict, Iterable, Optional, Protocol, Tuple

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.actions.effects import effect_change, undo_orphaned_start
from rosplan_multirobot.actions.feedback import Feedback
from rosplan_multirobot.actions.lifecycle import Applied, KnowledgeStore, StoreError

from .dispatcher import ACTIVE, PlanDispatcher
from .knowledge import KnowledgeUnavailable
from .plan import ActionStatus, PlanItem


class EffectsLog(Protocol):
    """A logging.Logger, or the ROS node's rospy wrapper."""

    def info(self, text: str, /, *args: object) -> None: ...

    def warning(self, text: str, /, *args: object) -> None: ...

    def error(self, text: str, /, *args: object) -> None: ...


def _atoms_text(atoms: Iterable[Tuple[str, ...]]) -> str:
    return ", ".join("(%s)" % " ".join(a) for a in sorted(atoms))


class DispatcherEffects:
    """Effects the dispatcher writes through `store`. `owns` (~apply_effects): this dispatcher
    applies every action's effects; either way it undoes a dead interface's at-start effects."""

    def __init__(self, store: KnowledgeStore, owns: bool, log: EffectsLog) -> None:
        self.store = store
        self.owns = owns
        self.log = log
        # (plan_id, action_id) -> (item, what its at-start effects changed), until its end
        self.started: Dict[Tuple[int, int], Tuple[PlanItem, Optional[Applied]]] = {}

    def new_plan(self) -> None:
        self.started = {}

    def on_feedback(self, core: PlanDispatcher, plan_id: int, action_id: int,
                    code: Optional[Feedback]) -> None:
        """The effects feedback `code` for (plan_id, 0: the running plan's) action_id calls
        for, before the core sees it: only feedback the core will accept counts (same plan,
        active action, no duplicate); a success without ENABLED gets both halves."""
        if not self.owns:
            return
        plan_id = core.plan_id if plan_id == 0 else plan_id
        key = (plan_id, action_id)
        if key in self.started and code in fb.ENDS:
            rec = core.records[action_id] if plan_id == core.plan_id else None
            if core.finished or rec is None or rec.status not in ACTIVE:   # None: another plan's
                # the answer of an action the dispatcher cancelled or gave up on: what the
                # robot did still goes to the knowledge base the replan reads
                item, applied = self.started.pop(key)
                if code == fb.SUCCEEDED:
                    self.apply(item, "at_end")
                else:
                    self.undo_start(item, applied)
                return
        if core.finished or plan_id != core.plan_id or not 0 <= action_id < len(core.items):
            return
        rec, item = core.records[action_id], core.items[action_id]
        started = rec.enable_time is not None
        if code == fb.ENABLED and rec.status == ActionStatus.DISPATCHED and not started:
            self.started[key] = (item, self.apply(item, "at_start"))
        elif code == fb.SUCCEEDED and rec.status in ACTIVE:
            self.started.pop(key, None)
            if not started:
                self.apply(item, "at_start")
            self.apply(item, "at_end")
        elif code in (fb.FAILED, fb.PRECONDITION_FALSE) and key in self.started:
            # the behaviour did not happen: undo its at-start effects (as the action
            # interfaces that apply effects themselves do)
            self.undo_start(*self.started.pop(key))

    def apply(self, item: PlanItem, when: str) -> Optional[Applied]:
        """Apply item's `when` effects to the state the store reads now (the caller makes sure
        it is fresh); what they changed (None when they could not be: the feedback still
        counts, a dead knowledge base is the core's to judge)."""
        try:
            state = self.store.knowledge.state()
            return self.store.apply(effect_change(item.action, when, state, item.step.duration))
        except (StoreError, KnowledgeUnavailable, ValueError) as e:
            self.log.error("cannot apply the %s effects of action %d: %s", when, item.action_id, e)
            return None

    def undo_start(self, item: PlanItem, applied: Optional[Applied]) -> None:
        """Put back what item's at-start effects changed, nothing else."""
        if applied is None:
            return
        try:
            self.store.revert(applied)
            self.log.info("action %d failed: its at-start effects are rolled back", item.action_id)
        except StoreError as e:
            self.log.error("cannot roll back action %d: %s", item.action_id, e)

    def restore_orphaned(self, core: PlanDispatcher, action_id: int, node: str) -> None:
        """The interface of a started action died before the action ended: nobody will undo its
        at-start effects, so the dispatcher does (a goto's deleted robot_at goes back to the
        waypoint it left: the robot's last known place; actions/effects.undo_orphaned_start)."""
        item = core.items[action_id]
        key = (core.plan_id, action_id)
        if self.owns:
            if key in self.started:     # this dispatcher applied them: it knows what it did
                self.undo_start(*self.started.pop(key))
            return
        try:
            undone = undo_orphaned_start(item.action, self.store)
        except (StoreError, ValueError) as e:
            self.log.error("plan %d: cannot undo the at-start effects of %s (its interface %s is "
                           "dead): %s", core.plan_id, core.describe(item), node, e)
            return
        if undone:
            self.log.warning("plan %d: %s: its interface %s died before it ended; its at-start "
                             "effects are undone: %s put back%s", core.plan_id, core.describe(item),
                             node, _atoms_text(undone.removed) or "nothing",
                             "; %s removed" % _atoms_text(undone.added) if undone.added else "")
