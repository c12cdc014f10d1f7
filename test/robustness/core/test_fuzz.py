"""Fuzzing (hypothesis, derandomised so every run tries the same inputs, bounded examples, no
example database): the PDDL parser, the knowledge base update path and PlanPath requests.

Properties: bad input is the module's own error type and changes nothing; good input gives a
state that still loads back; nothing else ever escapes (no RecursionError, TypeError, ...)."""
import math
import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from kb_fixtures import DOORS, SIM1, doors_kb, snapshot

from rosplan_multirobot.knowledge import KnowledgeError, Update
from rosplan_multirobot.knowledge.base import ASSIGN, KINDS, OPS
from rosplan_multirobot.nav.navigator import PlanRequest
from rosplan_multirobot.pddl import PddlError, load_domain, parse_domain, parse_expression, parse_problem

FUZZ = settings(derandomize=True, database=None, deadline=None, max_examples=150,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

with open(DOORS) as f:
    DOMAIN_TEXT = f.read()
with open(SIM1) as f:
    PROBLEM_TEXT = f.read()
DOMAIN = load_domain(DOORS)

TOKENS = ["(", ")", "(", ")", "and", "or", "not", "imply", "=", "<", ">=", "+", "-", "*", "/", "?duration",
          ":durative-action", ":action", ":parameters", ":condition", ":effect", ":duration", "at", "start",
          "end", "over", "all", "increase", "assign", "define", "domain", "problem", ":objects", ":init",
          ":goal", ":metric", "minimize", "total-time", "robot_at", "connected", "distance", "visited",
          "robot1", "wp1", "wp2", "?v", "?from", "-", "waypoint", "robot", "1", "-2.5", "1e999", "nan", "inf",
          "forall", "when", "either", ";", "\n", "é", "\x00", "#t"]


def mutate(text: str, data) -> str:
    """A few random edits of a valid file: cut, duplicate or insert tokens."""
    for _ in range(data.draw(st.integers(1, 4), label="edits")):
        kind = data.draw(st.sampled_from(["cut", "dup", "insert", "swap"]), label="kind")
        n = len(text)
        i = data.draw(st.integers(0, max(0, n - 1)), label="at")
        j = min(n, i + data.draw(st.integers(0, 80), label="len"))
        if kind == "cut":
            text = text[:i] + text[j:]
        elif kind == "dup":
            text = text[:j] + text[i:j] + text[j:]
        elif kind == "insert":
            words = data.draw(st.lists(st.sampled_from(TOKENS), min_size=1, max_size=6), label="tokens")
            text = text[:i] + " " + " ".join(words) + " " + text[i:]
        else:
            text = text[:i] + text[j:j + (j - i)] + text[i:j] + text[j + (j - i):]
    return text


@FUZZ
@given(st.data())
def test_mutated_domains_parse_or_raise_pddl_error(data):
    text = mutate(DOMAIN_TEXT, data)
    try:
        domain = parse_domain(text, "fuzz.pddl")
    except PddlError as e:
        assert e.file == "fuzz.pddl"
        return
    assert domain.name


@FUZZ
@given(st.data())
def test_mutated_problems_parse_or_raise_pddl_error_and_round_trip(data):
    text = mutate(PROBLEM_TEXT, data)
    try:
        problem = parse_problem(text, DOMAIN, "fuzz.pddl")
    except PddlError as e:
        assert e.file == "fuzz.pddl"
        return
    from rosplan_multirobot.pddl import write_problem
    again = parse_problem(write_problem(DOMAIN, problem.name, problem.objects, problem.init, problem.goal,
                                        problem.metric), DOMAIN)
    assert again.init == problem.init and again.objects == problem.objects


@FUZZ
@given(st.lists(st.sampled_from(TOKENS), max_size=60))
def test_token_soup_parses_or_raises_pddl_error(words):
    text = " ".join(words)
    for parse in (lambda: parse_domain(text), lambda: parse_problem(text, DOMAIN),
                  lambda: parse_expression(text, DOMAIN, {"wp1": "waypoint", "wp2": "waypoint"})):
        try:
            parse()
        except PddlError:
            pass


@FUZZ
@given(st.integers(1, 3000), st.sampled_from(["(", "(not ", "(and ", "(+ 1 ", "(- "]))
def test_any_nesting_depth_is_a_result_or_a_pddl_error(depth, opener):
    text = opener * depth + "(visited wp1)" + ")" * depth
    try:
        parse_problem("(define (problem p) (:domain turtlebot_doors) (:objects wp1 - waypoint) (:init) (:goal %s))"
                      % text, DOMAIN)
    except PddlError:
        pass


# ---------------------------------------------------------------- knowledge base update path
NAMES = ["wp0", "wp1", "wp10", "robot1", "robot2", "a", "b", "x1", "x2", "", "WP1", "evil)", "?x", "9", "w" * 300]
PREDICATES = ["robot_at", "connected", "visited", "open", "close", "unlock", "lock", "nope", ""]
KEYS = ["", "v", "wp", "from", "to", "d", "w", "TODO THE LABEL", "x"]
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, 1.0, -1.0, 1e308, 1e-308]))


@st.composite
def updates(draw):
    kind = draw(st.sampled_from(list(KINDS) + ["bogus"]))
    return Update(op=draw(st.sampled_from(list(OPS) + ["bogus"])), kind=kind,
                  name=draw(st.sampled_from(PREDICATES + ["distance"])),
                  values=draw(st.lists(st.tuples(st.sampled_from(KEYS), st.sampled_from(NAMES)), max_size=5)),
                  instance_type=draw(st.sampled_from(["waypoint", "robot", "door", "object", "drone", ""])),
                  instance_name=draw(st.sampled_from(NAMES)), is_negative=draw(st.booleans()),
                  function_value=draw(NUMBERS), assign_op=draw(st.sampled_from(list(ASSIGN) + ["assign_cts"])),
                  optimization=draw(st.sampled_from(["minimize", "maximize", "minimise"])),
                  expression=draw(st.sampled_from(["(total-time)", "(distance wp0 wp1)", "(+ 1 (distance wp1 x1))",
                                                   "(", "1e999", "(- (distance wp0 wp10))"])))


def consistent(kb) -> None:
    """Every stored fact, value and goal names known objects of the right types, every value is
    finite, and the problem text loads back into the same state."""
    for atom in kb.current.facts:
        kb.bind(atom[0], kb.domain.predicates[atom[0]], [("", a) for a in atom[1:]], "predicate", False)
    for key, value in kb.current.fluents.items():
        kb.bind(key[0], kb.domain.functions[key[0]], [("", a) for a in key[1:]], "function", False)
        assert math.isfinite(value)
    for _, atom in kb.goals:
        kb.bind(atom[0], kb.domain.predicates[atom[0]], [("", a) for a in atom[1:]], "predicate", False)
    again = parse_problem(kb.problem_text(), kb.domain)
    assert again.init == kb.current
    if kb.metric():
        kb.metric_expression()


@settings(FUZZ, max_examples=120)
@given(st.lists(st.lists(updates(), min_size=1, max_size=6), min_size=1, max_size=8))
def test_random_update_arrays_are_all_or_nothing_and_leave_a_loadable_state(arrays):
    kb = doors_kb()
    for array in arrays:
        before = snapshot(kb)
        try:
            kb.apply_all(array)
        except KnowledgeError:
            assert snapshot(kb) == before
        consistent(kb)


msg = pytest.importorskip("rosplan_knowledge_msgs.msg", reason="generated messages need `make build`")


@FUZZ
@given(st.integers(-3, 12), st.integers(-3, 9), st.integers(-3, 9), st.sampled_from(PREDICATES),
       st.lists(st.tuples(st.sampled_from(KEYS), st.text(string.printable, max_size=12)), max_size=4),
       st.text(max_size=20), NUMBERS)
def test_knowledge_items_from_the_wire_translate_or_raise_knowledge_error(update_type, knowledge_type, assign_op,
                                                                          name, values, instance, value):
    from diagnostic_msgs.msg import KeyValue

    from rosplan_multirobot.ros.convert.knowledge_msgs import update_from_msg
    item = msg.KnowledgeItem(knowledge_type=knowledge_type, attribute_name=name, instance_name=instance,
                             assign_op=assign_op, function_value=value,
                             values=[KeyValue(key=k, value=v) for k, v in values])
    kb = doors_kb()
    before = snapshot(kb)
    try:
        kb.apply(update_from_msg(update_type, item))
    except KnowledgeError:
        assert snapshot(kb) == before
    consistent(kb)


@FUZZ
@given(st.lists(st.tuples(st.integers(0, 6), st.floats(-1e300, 1e300), st.integers(0, 6)), max_size=40))
def test_random_prefix_tokens_are_text_or_a_value_error(raw):
    from rosplan_multirobot.ros.convert.knowledge_msgs import tokens_text
    tokens = [msg.ExprBase(expr_type=t % 5, constant=c, op=o, special_type=o % 3) for t, c, o in raw]
    try:
        text = tokens_text(tokens)
    except ValueError:
        return
    try:
        parse_expression(text, DOMAIN, {"wp0": "waypoint"})
    except PddlError:
        pass


# ---------------------------------------------------------------- PlanPath requests
ROBOTS = st.sampled_from(["robot1", "robot2", "robot3", "", "r" * 500])
CELL_X, CELL_Y, HEADING = st.integers(-2, 17), st.integers(-2, 12), st.integers(-2, 5)


def doors_planner():
    from rosplan_multirobot.nav.cells import Grid
    from rosplan_multirobot.nav.grid.navigator import GridNavigator
    from rosplan_multirobot.world import load_world
    world = load_world(DOORS.replace("domains/doors/domain.pddl", "worlds/doors.yaml"))
    grid = Grid.from_world(world, open_doors=list(world.doors))
    return GridNavigator(grid), grid


FREE = [(1, 1), (1, 2), (4, 5), (8, 8), (13, 3), (10, 2), (5, 8)]


def plan_all(requests):
    planner, grid = doors_planner()
    for robot, sx, sy, heading, gx, gy, earliest in requests:
        out = planner.plan(PlanRequest(robot, (sx, sy), heading, (gx, gy), earliest))
        assert isinstance(out.message, str) and len(out.message) < 2000
        if out.success:
            assert all(-2**31 <= s.step < 2**31 for s in out.steps), "steps must fit the int32 reply"
            assert (out.steps[0].x, out.steps[0].y) == (sx, sy) and (out.steps[-1].x, out.steps[-1].y) == (gx, gy)
    return planner, grid


@settings(FUZZ, max_examples=80)
@given(st.lists(st.tuples(ROBOTS, CELL_X, CELL_Y, HEADING, CELL_X, CELL_Y, st.integers(-3, 60)), max_size=6))
def test_plan_path_requests_answer_or_refuse_and_never_conflict(requests):
    from rosplan_multirobot.nav.grid.checker import find_conflicts
    planner, grid = plan_all(requests)
    held = planner.reservations()
    paths = {r: [(x, y) for x, y, _ in cells] for r, cells in held.items() if cells}
    starts = {r: cells[0][2] for r, cells in held.items() if cells}
    assert find_conflicts(paths, starts, lambda c: grid.is_free(c)) == []


@settings(FUZZ, max_examples=40)
@given(st.lists(st.tuples(st.sampled_from(["robot1", "robot2"]), st.sampled_from(FREE), st.integers(0, 3),
                          st.sampled_from(FREE), st.sampled_from([2**31 - 1, 2**31 - 100, -2**31, 10**9])),
                min_size=1, max_size=3))
def test_plan_path_requests_near_the_int32_limit_are_refused_or_fit(requests):
    planner, _ = plan_all([(r, s[0], s[1], h, g[0], g[1], e) for r, s, h, g, e in requests])
    held = planner.reservations()
    assert all(-2**31 <= step < 2**31 for cells in held.values() for _, _, step in cells)
