"""The dispatcher as the owner of the effects (dispatch/effects.py), offline: a PlanDispatcher over
a State, the feedback an interface that only reports would send, and what the knowledge (the same
State, through a StateStore) holds after each; and a dead interface's at-start effects undone
whoever owns them (actions/effects.py)."""
import logging

from dispatch_helpers import load_seed

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.actions.effects import effect_change, undo_orphaned_start
from rosplan_multirobot.actions.lifecycle import StateStore
from rosplan_multirobot.dispatch import ManualClock, PlanDispatcher, StateKnowledge, make_items
from rosplan_multirobot.dispatch.effects import DispatcherEffects
from rosplan_multirobot.pddl import ground_action


def make(owns=True):
    domain, problem, steps = load_seed("sim1")
    state = problem.init.copy()
    sent = []
    items = make_items(domain, problem, steps, ground_action)
    core = PlanDispatcher(items, "multirobot", StateKnowledge(state), sent.append, ManualClock(),
                          goal=problem.goal)
    effects = DispatcherEffects(StateStore(state), owns, logging.getLogger("effects"))
    return core, effects, state, sent


def feedback(core, effects, item, code):
    """What the node does with one feedback: effects first, then the core."""
    effects.on_feedback(core, 0, item.action_id, code)
    return core.feedback(item.action_id, code)


def test_enabled_then_succeeded_writes_the_start_then_the_end_effects():
    core, effects, state, sent = make()
    core.start()
    item = sent[0]
    start = effect_change(item.action, "at_start", state, item.step.duration)
    assert start.deletes and all(a in state.facts for a in start.deletes)
    assert feedback(core, effects, item, fb.ENABLED)
    assert not any(a in state.facts for a in start.deletes) and start.adds <= state.facts
    assert (core.plan_id, item.action_id) in effects.started
    end = effect_change(item.action, "at_end", state, item.step.duration)
    assert feedback(core, effects, item, fb.SUCCEEDED)
    assert end.adds <= state.facts and (core.plan_id, item.action_id) not in effects.started


def test_a_failure_after_enabled_puts_back_exactly_what_the_start_changed():
    core, effects, state, sent = make()
    core.start()
    before = state.copy()
    item = sent[0]
    feedback(core, effects, item, fb.ENABLED)
    assert state != before
    feedback(core, effects, item, fb.FAILED)
    assert state == before


def test_a_success_without_enabled_gets_both_halves_and_a_duplicate_nothing():
    core, effects, state, sent = make()
    core.start()
    item = sent[0]
    start = effect_change(item.action, "at_start", state, item.step.duration)
    feedback(core, effects, item, fb.SUCCEEDED)
    after = state.copy()
    assert start.adds <= after.facts and not any(a in after.facts for a in start.deletes)
    feedback(core, effects, item, fb.SUCCEEDED)     # the core refuses it: nothing applied again
    assert state == after


def test_an_interface_that_owns_the_effects_leaves_the_knowledge_to_it():
    core, effects, state, sent = make(owns=False)
    core.start()
    before = state.copy()
    feedback(core, effects, sent[0], fb.ENABLED)
    assert state == before and effects.started == {}


def test_a_dead_interface_s_start_is_undone_when_the_interface_owned_it():
    core, effects, state, sent = make(owns=False)
    core.start()
    item = sent[0]
    left = {a for a in effect_change(item.action, "at_start", state, item.step.duration).deletes
            if a[0] == "robot_at"}
    assert left and left <= state.facts
    item.action.apply("at_start", state, item.step.duration)    # what the interface wrote
    assert not left & state.facts
    feedback(core, effects, item, fb.ENABLED)
    assert core.interface_lost(item.action_id, "its interface is dead")
    effects.restore_orphaned(core, item.action_id, "/robot1/goto")
    # what the start's conditions prove it changed goes back: the robot is at the waypoint it left
    assert left <= state.facts


def test_undo_orphaned_start_changes_nothing_a_second_time():
    core, effects, state, sent = make()
    core.start()
    item = sent[0]
    item.action.apply("at_start", state, item.step.duration)
    store = StateStore(state)
    assert undo_orphaned_start(item.action, store)
    assert not undo_orphaned_start(item.action, store)
