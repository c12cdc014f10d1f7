"""A robot whose action interface dies mid-action keeps its last known robot_at (issue 31):
the dispatcher undoes the at-start effects the dead interface can no longer roll back
(actions/lifecycle.orphaned_start), on the doors domain's real goto and close_door."""
import os

from rosplan_multirobot.actions.lifecycle import Change, StateStore, orphaned_start
from rosplan_multirobot.pddl import State, ground_action, load_domain, load_problem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
DOMAIN = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))
PROBLEM = load_problem(os.path.join(ROOT, "domains", "doors", "sim1.pddl"), DOMAIN)


def start_of(action):
    literals = action.effect_literals("at_start")
    change = Change(adds=frozenset(a for add, a in literals if add),
                    deletes=frozenset(a for add, a in literals if not add))
    held = action.condition_literals("at_start") | action.condition_literals("over_all")
    return change, held


def killed_mid_action(action, state):
    """The interface applied the at-start effects, then died (kill -9): the dispatcher's undo."""
    action.apply("at_start", state)
    change, held = start_of(action)
    store = StateStore(state)
    stale = orphaned_start(change, held, store)
    store.revert(stale)
    return stale


def robot_at(state, robot):
    return sorted(f for f in state.facts if f[0] == "robot_at" and f[1] == robot)


def test_a_goto_whose_interface_died_puts_the_robot_back_where_it_was_last_known():
    state = PROBLEM.init.copy()
    start = robot_at(state, "robot2")
    assert len(start) == 1
    origin = start[0][2]
    target = next(f[2] for f in state.facts if f[0] == "connected" and f[1] == origin)
    goto = ground_action(DOMAIN, PROBLEM, "goto_waypoint", ["robot2", origin, target])
    before = set(state.facts)
    stale = killed_mid_action(goto, state)
    assert stale.removed == {("robot_at", "robot2", origin)}
    assert robot_at(state, "robot2") == start
    assert state.facts == before          # nothing else changed


def test_nothing_is_put_back_that_already_holds_again():
    state = PROBLEM.init.copy()
    origin = robot_at(state, "robot1")[0][2]
    target = next(f[2] for f in state.facts if f[0] == "connected" and f[1] == origin)
    goto = ground_action(DOMAIN, PROBLEM, "goto_waypoint", ["robot1", origin, target])
    goto.apply("at_start", state)
    state.facts.add(("robot_at", "robot1", origin))   # the interface recovered it before dying
    change, held = start_of(goto)
    assert not orphaned_start(change, held, StateStore(state))


def test_only_what_the_start_conditions_prove_is_undone():
    # close_door deletes (open d) -- a start condition -- and both (connected ...) facts, which
    # no condition mentions: whether they held before is unknown, so they stay as they are
    state = State({("lock", "d", "w", "a", "b"), ("robot_at", "r", "w"), ("open", "d"),
                   ("connected", "a", "b")}, {})
    close = ground_action(DOMAIN, _objects(), "close_door", ["r", "d", "w", "a", "b"])
    stale = killed_mid_action(close, state)
    assert stale.removed == {("open", "d")}
    assert ("open", "d") in state.facts
    assert ("connected", "a", "b") not in state.facts


def _objects():
    class Objects:
        objects = {"r": "robot", "d": "door", "w": "waypoint", "a": "waypoint", "b": "waypoint"}
        init = State()
    return Objects()
