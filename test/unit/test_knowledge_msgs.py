"""Knowledge-base messages <-> core types: each conversion and its inverse agree, items bind by
parameter name."""
import pytest
from diagnostic_msgs.msg import KeyValue
from pddl_plans import SEED_PROBLEMS, load
from rosplan_knowledge_msgs.msg import KnowledgeItem

from rosplan_multirobot.knowledge import KnowledgeError, Query, Update
from rosplan_multirobot.knowledge.base import KnowledgeKind, UpdateOp
from rosplan_multirobot.pddl.model import Add, AssignOp, Delete, NumericEffect, When
from rosplan_multirobot.pddl.parser import parse_expression
from rosplan_multirobot.ros.convert import knowledge_msgs as km


def test_a_fact_item_reads_back_as_its_atom():
    atom = ("robot_at", "robot1", "wp3")
    item = km.fact_item(atom, ["v", "wp"], negative=True)
    assert [(kv.key, kv.value) for kv in item.values] == [("v", "robot1"), ("wp", "wp3")]
    assert item.is_negative and item.knowledge_type == KnowledgeItem.FACT
    assert km.literal_from_item(item, ["v", "wp"]) == (False, atom)


def test_items_bind_by_parameter_name_whatever_the_order_of_their_values():
    item = KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="connected",
                         values=[KeyValue("to", "wp2"), KeyValue("from", "wp1")])
    assert km.atom_from_item(item, ["from", "to"]) == ("connected", "wp1", "wp2")


def test_items_whose_keys_are_not_parameter_names_bind_by_position():
    item = KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="connected",
                         values=[KeyValue("", "wp2"), KeyValue("", "wp1")])
    assert km.atom_from_item(item, ["from", "to"]) == ("connected", "wp2", "wp1")
    assert km.atom_from_item(item, None) == ("connected", "wp2", "wp1")
    # keys of another length than the atom's arguments are not used
    assert [kv.key for kv in km.fact_item(("connected", "a", "b"), ["from"]).values] == ["", ""]


def test_an_item_missing_a_named_parameter_is_an_error():
    item = KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="connected",
                         values=[KeyValue("to", "wp2")])
    with pytest.raises(ValueError, match="connected.*lacks parameter from"):
        km.atom_from_item(item, ["from", "to"])


def test_a_function_item_carries_its_value():
    item = km.function_item(("battery-amount", "rover0"), 12.5, ["rover"])
    assert item.knowledge_type == KnowledgeItem.FUNCTION and item.function_value == 12.5
    assert km.atom_from_item(item, ["rover"]) == ("battery-amount", "rover0")


@pytest.mark.parametrize("update", [
    Update(op=UpdateOp.ADD_KNOWLEDGE, kind=KnowledgeKind.FACT, name="robot_at",
           values=[("v", "robot1"), ("wp", "wp3")], is_negative=True),
    Update(op=UpdateOp.REMOVE_GOAL, kind=KnowledgeKind.FACT, name="robot_at", values=[("v", "robot1")]),
    Update(op=UpdateOp.ADD_KNOWLEDGE, kind=KnowledgeKind.FUNCTION, name="battery-amount",
           values=[("rover", "rover0")], function_value=3.0, assign_op=AssignOp.DECREASE),
    Update(op=UpdateOp.REMOVE_KNOWLEDGE, kind=KnowledgeKind.INSTANCE, instance_type="robot",
           instance_name="robot9"),
])
def test_an_update_survives_the_message_and_back(update):
    code, item = km.update_msg(update)
    assert km.update_from_msg(code, item) == update


def test_text_enum_fields_of_an_update_are_sent_as_their_codes():
    code, item = km.update_msg(Update(op="remove_knowledge", kind="fact", name="p", assign_op="assign"))
    assert code == 2 and item.knowledge_type == KnowledgeItem.FACT and item.assign_op == 0


def test_metric_updates_and_unknown_codes_are_refused():
    with pytest.raises(ValueError, match="add_metric"):
        km.update_msg(Update(op=UpdateOp.ADD_METRIC, kind=KnowledgeKind.EXPRESSION, optimization="minimize",
                             expression="(total-time)"))
    with pytest.raises(ValueError, match="cannot send update"):
        km.update_msg(Update(op="add_everything"))
    with pytest.raises(KnowledgeError, match="update_type 9"):
        km.update_from_msg(9, KnowledgeItem())
    with pytest.raises(KnowledgeError, match="assign_op 5"):
        km.update_from_msg(0, KnowledgeItem(assign_op=km.ASSIGN_CTS))


def test_a_query_survives_the_message_and_back():
    query = Query(kind=KnowledgeKind.FACT, name="robot_at", values=[("v", "robot1"), ("wp", "wp0")],
                  is_negative=True)
    assert km.query_from_item(km.query_item(query)) == query
    assert km.fact_query((False, ("robot_at", "robot1", "wp0")), ["v", "wp"]) == query


def test_a_metric_expression_survives_the_tokens_and_back():
    dom, prob = load("travel", "problem_min")
    expr = parse_expression("(+ (total-time) (* 2 (+ 1 3)))", dom, prob.objects)
    assert km.tokens_text(km.expr_tokens(expr).tokens) == "(+ (total-time) (* 2.0 (+ 1.0 3.0)))"


@pytest.mark.parametrize("domain,problem", SEED_PROBLEMS)
def test_every_operator_of_the_domains_survives_the_message_and_back(domain, problem):
    dom, _ = load(domain, problem)
    for action in dom.actions.values():
        op = km.operator_from_msg(km.operator_msg(dom, action))
        assert op is not None and op.parameters == [p for p, _ in action.parameters]
        for when, adds, dels in ((When.AT_START, op.start_add, op.start_del),
                                 (When.AT_END, op.end_add, op.end_del)):
            effects = action.effects.get(when, [])
            assert sorted(adds) == sorted((e.atom.pred, [a.lstrip("?") for a in e.atom.args])
                                          for e in effects if isinstance(e, Add))
            assert sorted(dels) == sorted((e.atom.pred, [a.lstrip("?") for a in e.atom.args])
                                          for e in effects if isinstance(e, Delete))
        assert op.numeric == any(isinstance(e, NumericEffect)
                                 for es in action.effects.values() for e in es)


def test_a_ground_operator_binds_parameters_and_keeps_constants():
    op = km.OperatorEffects(parameters=["v", "from", "to"], start_add=[], start_del=[("robot_at", ["v", "from"])],
                            end_add=[("robot_at", ["v", "to"])], end_del=[], numeric=False,
                            conditions={"at_start": [(True, "robot_at", ["v", "from"]),
                                                     (False, "door_closed", ["hall"])]})
    conditions, effects = op.ground({"v": "robot1", "from": "wp0", "to": "wp1"})
    assert conditions["at_start"] == {(True, ("robot_at", "robot1", "wp0")), (False, ("door_closed", "hall"))}
    assert effects["at_start"] == (set(), {("robot_at", "robot1", "wp0")})
    assert effects["at_end"] == ({("robot_at", "robot1", "wp1")}, set())
    assert op.predicates() == ["robot_at", "door_closed"]


def test_the_empty_answer_for_an_unknown_operator_is_none():
    from rosplan_knowledge_msgs.msg import DomainOperator
    assert km.operator_from_msg(DomainOperator()) is None
