"""ActionLedger: which dispatched actions have not ended, from dispatch and feedback alone."""
from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.dispatch.ledger import ActionLedger


def test_an_action_is_unfinished_from_dispatch_to_its_end():
    ledger = ActionLedger()
    ledger.on_dispatch(1, 0, "goto_waypoint")
    ledger.on_dispatch(1, 1, "open_door")
    ledger.on_feedback(1, 0, fb.ENABLED)
    assert ledger.unfinished() == [(1, 0), (1, 1)]
    ledger.on_feedback(1, 0, fb.SUCCEEDED)
    ledger.on_dispatch(1, 1, "cancel_action")      # a cancel is not a new action
    assert ledger.unfinished() == [(1, 1)]
    ledger.on_feedback(1, 1, fb.FAILED)
    assert ledger.unfinished() == []


def test_feedback_seen_before_its_dispatch_still_ends_the_action():
    ledger = ActionLedger()
    ledger.on_feedback(2, 3, fb.FAILED)            # another publisher's message came first
    ledger.on_dispatch(2, 3, "goto_waypoint")
    assert ledger.unfinished() == []


def test_unfinished_of_one_plan_and_the_latest_plan():
    ledger = ActionLedger()
    ledger.on_dispatch(1, 0, "goto_waypoint")      # a dead robot's action of plan 1
    ledger.on_dispatch(2, 0, "goto_waypoint")
    assert ledger.latest_plan == 2
    assert ledger.unfinished(2) == [(2, 0)]
    assert ledger.unfinished(ledger.latest_plan) == [(2, 0)]


def test_old_plans_are_forgotten():
    ledger = ActionLedger(keep_plans=2)
    for plan in (1, 2, 3):
        ledger.on_dispatch(plan, 0, "goto_waypoint")
    assert ledger.unfinished() == [(2, 0), (3, 0)]


def test_legacy_string_status_ends_an_action():
    ledger = ActionLedger()
    ledger.on_dispatch(1, 0, "goto_waypoint")
    ledger.on_feedback(1, 0, "action failed")
    assert ledger.unfinished() == []
