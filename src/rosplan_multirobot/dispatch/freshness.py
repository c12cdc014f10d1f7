"""Is the plan the dispatcher holds the last one parsed? (issue 31: a plan the parser could not
publish left the one before it on the plan topic, and dispatch_plan ran that one).

The parsing interface gives every plan an id larger than the last (ActionDispatch.plan_id of
each action) and keeps the latest in a parameter beside its plan topic; the dispatcher refuses a
plan whose id is smaller than that (or, when the parameter is unset, than the id of a plan it
has already received: plans published by hand may carry any id, the parameter decides). Id 0 is
upstream's "not set" (plans published by hand or by ROSPlan's own parser): such a plan is not
compared, and neither is an empty plan (it has no action to carry an id).
"""
from typing import Iterable, Optional

PLAN_ID_MAX = 2**31 - 1    # ActionDispatch.plan_id is an int32


def parsed_plan_id(value: object) -> Optional[int]:
    """The parser's last_plan_id parameter as an id, None when unset or not an id (a bool, a
    float, a negative or too large number, text)."""
    if isinstance(value, bool) or not isinstance(value, int):
        return None
    return value if 0 < value <= PLAN_ID_MAX else None


def held_plan_id(action_plan_ids: Iterable[int]) -> Optional[int]:
    """The id of a plan from its actions' plan_id fields: None for an empty plan or one of
    upstream's (id 0); ValueError when its actions disagree (no parser of ours sends that)."""
    ids = set(action_plan_ids)
    if not ids or ids == {0}:
        return None
    if len(ids) > 1:
        raise ValueError("the plan's actions carry different plan ids (%s)"
                         % ", ".join(str(i) for i in sorted(ids)[:5]))
    return ids.pop()


def stale_plan(held: Optional[int], last_parsed: Optional[int], newest_received: Optional[int] = None) -> str:
    """Why the held plan must not be dispatched ("" when it may): its id is older than the last
    plan parsed or, with no parser's id to go by, than a plan already received."""
    if held is None:
        return ""
    if last_parsed is not None:
        if held >= last_parsed:
            return ""
        return ("the plan held (id %d) is older than plan %d, the last one the parsing interface "
                "parsed: plan %d never arrived (it was not published, or is still on its way); "
                "parse the plan again" % (held, last_parsed, last_parsed))
    if newest_received is not None and held < newest_received:
        return ("the plan held (id %d) is older than plan %d, which arrived before it: a stale "
                "plan message; parse the plan again" % (held, newest_received))
    return ""
