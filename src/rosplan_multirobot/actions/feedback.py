"""Feedback status codes, the values of ActionFeedback's constants (the core does not import messages)."""
from enum import IntEnum
from typing import Optional, Union


class Feedback(IntEnum):
    """ActionFeedback.status as ROSPlan master defines it (ACTION_DISPATCHED_TO_GOAL_STATE is
    ACTION_ENABLED's alias, 1)."""
    PRECONDITION_FALSE = 0
    ENABLED = 1
    SUCCEEDED = 2
    FAILED = 10

    @property
    def message_name(self) -> str:
        return NAMES[self]


PRECONDITION_FALSE = Feedback.PRECONDITION_FALSE
ENABLED = Feedback.ENABLED
SUCCEEDED = Feedback.SUCCEEDED
FAILED = Feedback.FAILED

NAMES = {PRECONDITION_FALSE: "ACTION_PRECONDITION_FALSE", ENABLED: "ACTION_ENABLED",
         SUCCEEDED: "ACTION_SUCCEEDED_TO_GOAL_STATE", FAILED: "ACTION_FAILED"}
# the ends of an action: after one of these the action runs no more
ENDS = (SUCCEEDED, FAILED, PRECONDITION_FALSE)

# Old (kinetic) interfaces send strings; accept them too.
LEGACY = {"action enabled": ENABLED, "action achieved": SUCCEEDED, "action failed": FAILED}


def status_code(status: Union[int, str]) -> Optional[Feedback]:
    """The Feedback of an int or a legacy string status; None when unknown."""
    if isinstance(status, str):
        return LEGACY.get(status.strip().lower())
    try:
        return Feedback(status)
    except ValueError:
        return None


def status_text(status: Union[int, str]) -> str:
    """How a status is named in logs: its constant's name, or 'unknown status N'."""
    code = status_code(status)
    return NAMES[code] if code is not None else "unknown status %r" % (status,)
