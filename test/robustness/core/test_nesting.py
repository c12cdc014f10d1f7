"""Deep nesting and long expressions: a clear error naming file, line and column, never a
RecursionError; long flat sums (and long prefix token lists of one operator) are accepted."""
import os

import pytest
from kb_fixtures import DOORS, doors_kb, snapshot

from rosplan_multirobot.knowledge import KnowledgeError, Update
from rosplan_multirobot.pddl import PddlError, load_domain, load_problem, parse_domain, parse_problem
from rosplan_multirobot.pddl.sexpr import MAX_DEPTH

DEPTH = 600


def nested(op, depth, leaf):
    return "(%s " % op * depth + leaf + ")" * depth


def doors_text():
    with open(DOORS) as f:
        return f.read()


PROBLEM = ("(define (problem p) (:domain turtlebot_doors) (:objects wp0 wp1 - waypoint r - robot)"
           " (:init (robot_at r wp0) (= (distance wp0 wp1) 2)) (:goal %s) %s)")


@pytest.mark.parametrize("op,leaf", [("not", "(visited wp0)"), ("and", "(visited wp0)"), ("or", "(visited wp0)")])
def test_a_deeply_nested_goal_is_a_clear_error(op, leaf):
    with pytest.raises(PddlError) as info:
        parse_problem(PROBLEM % (nested(op, DEPTH, leaf), ""), load_domain(DOORS), "deep.pddl")
    e = info.value
    assert e.file == "deep.pddl" and e.line == 1 and e.column > 0
    assert "nested deeper than %d levels" % MAX_DEPTH in e.message


def test_a_deeply_nested_metric_is_a_clear_error():
    metric = "(:metric minimize %s)" % nested("+ 1", DEPTH, "(distance wp0 wp1)")
    with pytest.raises(PddlError, match="nested deeper"):
        parse_problem(PROBLEM % ("(visited wp1)", metric), load_domain(DOORS))


def test_a_deeply_nested_precondition_is_a_clear_error():
    text = doors_text().replace("(at start (robot_at ?v ?from))",
                                "(at start %s)" % nested("and", DEPTH, "(robot_at ?v ?from)"), 1)
    with pytest.raises(PddlError, match="nested deeper"):
        parse_domain(text, "deep_domain.pddl")


def test_nesting_just_under_the_limit_parses_and_prints(tmp_path):
    depth = MAX_DEPTH - 8
    goal = nested("and", depth, "(visited wp1)")
    problem = parse_problem(PROBLEM % (goal, ""), load_domain(DOORS))
    assert problem.goal.to_pddl().count("(and") == depth


def test_the_knowledge_base_start_up_problem_is_refused_clearly(tmp_path):
    path = tmp_path / "deep.pddl"
    path.write_text(PROBLEM % (nested("not", DEPTH, "(visited wp0)"), ""))
    with pytest.raises(PddlError) as info:
        load_problem(str(path), load_domain(DOORS))
    assert str(info.value).startswith(str(path) + ":1:")


def test_a_two_thousand_operand_sum_is_accepted_and_evaluates():
    terms = " ".join(["(distance wp0 wp1)"] * 2000)
    problem = parse_problem(PROBLEM % ("(visited wp1)", "(:metric minimize (+ %s))" % terms), load_domain(DOORS))
    from rosplan_multirobot.pddl import parse_expression
    expr = parse_expression(problem.metric[1], load_domain(DOORS), problem.objects)
    assert expr.value(problem.init) == pytest.approx(4000.0)


def test_a_long_metric_through_the_knowledge_base():
    kb = doors_kb()
    kb.apply(Update(op="add_metric", optimization="minimize",
                    expression="(+ %s)" % " ".join(["(distance wp0 wp1)"] * 2000)))
    assert kb.metric_expression()[1].value(kb.current) == pytest.approx(2000 * 2.121)
    before = snapshot(kb)
    with pytest.raises(KnowledgeError, match="nested deeper"):
        kb.apply(Update(op="add_metric", optimization="minimize", expression=nested("- 1", DEPTH, "1")))
    assert snapshot(kb) == before


msg = pytest.importorskip("rosplan_knowledge_msgs.msg", reason="generated messages need `make build`")


def constant(v):
    return msg.ExprBase(expr_type=msg.ExprBase.CONSTANT, constant=v)


def operator(op):
    return msg.ExprBase(expr_type=msg.ExprBase.OPERATOR, op=op)


def test_a_two_thousand_token_prefix_sum_is_read_without_recursion():
    from rosplan_multirobot.ros.convert.knowledge_msgs import tokens_text
    n = 1000
    left_deep = [operator(msg.ExprBase.ADD)] * (n - 1) + [constant(1.0)] * n
    right_deep = [t for _ in range(n - 1) for t in (operator(msg.ExprBase.ADD), constant(1.0))] + [constant(1.0)]
    for tokens in (left_deep, right_deep):
        text = tokens_text(tokens)
        assert text.count("(") == 1 and text.count("1.0") == n
        kb = doors_kb()
        kb.apply(Update(op="add_metric", optimization="minimize", expression=text))
        assert kb.metric_expression()[1].value(kb.current) == n


def test_deep_mixed_prefix_tokens_are_a_clear_error_in_the_knowledge_base():
    from rosplan_multirobot.ros.convert.knowledge_msgs import tokens_text
    tokens = [t for _ in range(DEPTH) for t in (operator(msg.ExprBase.SUB), constant(1.0))] + [constant(2.0)]
    text = tokens_text(tokens)            # text is fine; the parser then refuses the nesting
    kb = doors_kb()
    with pytest.raises(KnowledgeError, match="nested deeper"):
        kb.apply(Update(op="add_metric", optimization="minimize", expression=text))


@pytest.mark.parametrize("tokens,message", [
    ([], "empty expression"),
    ([constant(1.0)] * 10001, "at most 10000"),
    ([operator(msg.ExprBase.ADD), constant(1.0)], "ends early"),
    ([constant(1.0), constant(2.0)], "left after a complete expression"),
    ([operator(77), constant(1.0), constant(1.0)], "unknown operator 77"),
    ([msg.ExprBase(expr_type=9)], "unknown token type 9"),
    ([msg.ExprBase(expr_type=msg.ExprBase.SPECIAL, special_type=msg.ExprBase.DURATION)], "not allowed in a metric"),
], ids=["empty", "too-many", "ends-early", "left-over", "bad-operator", "bad-type", "duration"])
def test_malformed_prefix_tokens(tokens, message):
    from rosplan_multirobot.ros.convert.knowledge_msgs import tokens_text
    with pytest.raises(ValueError, match=message):
        tokens_text(tokens)


def test_the_shipped_domains_are_well_within_the_limit():
    root = os.path.dirname(DOORS)
    for name in os.listdir(os.path.dirname(root)):
        path = os.path.join(os.path.dirname(root), name, "domain.pddl")
        if os.path.exists(path):
            load_domain(path)
