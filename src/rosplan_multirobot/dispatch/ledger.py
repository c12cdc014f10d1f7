"""Which dispatched actions have not ended yet, from the dispatch and feedback topics alone.

The mission loop consults it after a failed plan: the dispatcher has sent cancel_action for
every action still running, and the problem is regenerated only once each of them has answered
(ACTION_FAILED after undoing or restoring its effects, or a late success) or a wait has expired,
so the replan starts from a knowledge base that shows what the robots really did.
"""
from typing import List, Optional, Set, Tuple, Union

from rosplan_multirobot.actions import feedback as fb

CANCEL_ACTION = "cancel_action"

_Key = Tuple[int, int]      # (plan_id, action_id)


class ActionLedger:
    def __init__(self, keep_plans: int = 4) -> None:
        self.keep_plans = keep_plans
        self._running: Set[_Key] = set()
        self._ended: Set[_Key] = set()      # ended before their dispatch was seen (other publisher)
        self._plans: List[int] = []         # plan ids seen, oldest first

    def on_dispatch(self, plan_id: int, action_id: int, name: str) -> None:
        if name == CANCEL_ACTION:
            return
        key = (plan_id, action_id)
        self._note_plan(plan_id)
        if key not in self._ended:
            self._running.add(key)

    def on_feedback(self, plan_id: int, action_id: int, status: Union[int, str]) -> None:
        if fb.status_code(status) not in fb.ENDS:
            return
        key = (plan_id, action_id)
        self._note_plan(plan_id)
        self._running.discard(key)
        self._ended.add(key)

    @property
    def latest_plan(self) -> Optional[int]:
        """The plan id seen last (None before any)."""
        return self._plans[-1] if self._plans else None

    def unfinished(self, plan_id: Optional[int] = None) -> List[_Key]:
        """(plan_id, action_id) dispatched and not ended, of plan_id or of every plan."""
        return sorted(k for k in self._running if plan_id is None or k[0] == plan_id)

    def _note_plan(self, plan_id: int) -> None:
        if plan_id in self._plans:
            return
        self._plans.append(plan_id)
        if len(self._plans) > self.keep_plans:   # forget old plans: bounded memory
            old = self._plans.pop(0)
            self._running = {k for k in self._running if k[0] != old}
            self._ended = {k for k in self._ended if k[0] != old}
