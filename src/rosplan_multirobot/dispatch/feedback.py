"""Feedback status codes, the values of ActionFeedback's constants (the core does not import messages)."""

PRECONDITION_FALSE = 0
ENABLED = 1
SUCCEEDED = 2
FAILED = 10

NAMES = {PRECONDITION_FALSE: "ACTION_PRECONDITION_FALSE", ENABLED: "ACTION_ENABLED",
         SUCCEEDED: "ACTION_SUCCEEDED_TO_GOAL_STATE", FAILED: "ACTION_FAILED"}

# Old (kinetic) interfaces send strings; accept them too.
LEGACY = {"action enabled": ENABLED, "action achieved": SUCCEEDED, "action failed": FAILED}


def status_code(status):
    """Integer code for an int or a legacy string status; None when unknown."""
    if isinstance(status, str):
        return LEGACY.get(status.strip().lower())
    return status if status in NAMES else None
