"""The knowledge base node's update services (issue 31): an update_array of more than
~max_update_array items is refused before any item is read (150,000 items held every query
6.9 s, past the dispatcher's 5 s knowledge base deadline), and the items of an accepted update
are converted from messages outside the knowledge base's lock, so a query is answered meanwhile.

The node is built with rospy's Service and Publisher replaced by recorders (no master); the
handlers called are the ones the node registers."""
import threading
import time

import pytest
import rospy
from diagnostic_msgs.msg import KeyValue
from kb_fixtures import doors_kb, snapshot
from rosplan_knowledge_msgs.msg import KnowledgeItem
from rosplan_knowledge_msgs.srv import KnowledgeUpdateServiceArrayRequest, KnowledgeUpdateServiceRequest

from rosplan_multirobot.ros.adapters.log_limit import WarningLimiter
from rosplan_multirobot.ros.nodes import knowledge_base as node_module
from rosplan_multirobot.ros.nodes.knowledge_base import MAX_UPDATE_ARRAY, KnowledgeBaseNode

ADD, REMOVE = KnowledgeUpdateServiceRequest.ADD_KNOWLEDGE, KnowledgeUpdateServiceRequest.REMOVE_KNOWLEDGE


class Recorder:
    def __init__(self, *args, **kwargs):
        pass

    def publish(self, msg):
        pass


@pytest.fixture
def node(monkeypatch):
    """(node, kb, handlers by service name, logged lines)."""
    handlers = {}
    monkeypatch.setattr(rospy, "Service", lambda name, kind, handler: handlers.setdefault(name, handler))
    monkeypatch.setattr(rospy, "Publisher", Recorder)
    monkeypatch.setattr(KnowledgeBaseNode, "publish_status", lambda self, client: None)
    lines = []
    kb = doors_kb()
    n = KnowledgeBaseNode(kb, WarningLimiter(burst=1000, log=lambda fmt, *a: lines.append(fmt % a if a else fmt)))
    return n, kb, handlers, lines


def instance(name):
    return KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_name=name, instance_type="waypoint")


def visited(name, key="wp"):
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="visited",
                         values=[KeyValue(key=key, value=name)])


def array(types, items):
    return KnowledgeUpdateServiceArrayRequest(update_type=types, knowledge=items)


def test_an_array_over_the_limit_is_refused_before_any_item_is_read(node, monkeypatch):
    n, kb, handlers, lines = node
    read = []
    monkeypatch.setattr(node_module, "update_from_msg", lambda *a: read.append(a))
    before = snapshot(kb)
    items = [instance("x%d" % i) for i in range(MAX_UPDATE_ARRAY + 1)]
    answer = handlers["~update_array"](array([ADD] * len(items), items))
    assert answer.success is False
    assert read == []
    assert snapshot(kb) == before
    assert lines == ["update_array refused: 10001 knowledge items, more than ~max_update_array 10000 "
                     "(send them in several calls)"]


def test_an_array_at_the_limit_is_applied(node):
    n, kb, handlers, lines = node
    names = ["x%d" % i for i in range(MAX_UPDATE_ARRAY // 2)]
    items = [instance(x) for x in names] + [visited(x) for x in names]
    assert len(items) == MAX_UPDATE_ARRAY
    start = time.monotonic()
    assert handlers["~update_array"](array([ADD] * len(items), items)).success is True
    took = time.monotonic() - start
    assert all(("visited", x) in kb.current.facts for x in names)
    assert lines == []
    assert took < 5.0, "10,000 items took %.1f s, past the dispatcher's knowledge base deadline" % took


def test_a_lower_limit_of_the_node_is_the_one_applied(node, monkeypatch):
    n, kb, handlers, lines = node
    n.max_update_array = 3
    before = snapshot(kb)
    items = [instance("y%d" % i) for i in range(4)]
    assert handlers["~update_array"](array([ADD] * 4, items)).success is False
    assert snapshot(kb) == before and "4 knowledge items, more than ~max_update_array 3" in lines[0]
    assert handlers["~update_array"](array([ADD] * 3, items[:3])).success is True


@pytest.mark.parametrize("service", ["~update", "~update_array"])
def test_items_are_converted_outside_the_lock_a_query_is_answered_meanwhile(node, monkeypatch, service):
    """Before, the whole handler ran under the lock: another thread could not take it while the
    items were converted."""
    n, kb, handlers, lines = node
    real = node_module.update_from_msg
    others_got_the_lock = []

    def converting(update_type, item):
        if not others_got_the_lock:
            def other():
                got = kb.lock.acquire(timeout=2.0)
                others_got_the_lock.append(got)
                if got:
                    kb.lock.release()
            t = threading.Thread(target=other)
            t.start()
            t.join(5.0)
        return real(update_type, item)
    monkeypatch.setattr(node_module, "update_from_msg", converting)
    if service == "~update":
        ok = handlers[service](KnowledgeUpdateServiceRequest(update_type=ADD, knowledge=visited("wp4"))).success
    else:
        ok = handlers[service](array([ADD, ADD], [visited("wp4"), visited("wp5")])).success
    assert ok is True and ("visited", "wp4") in kb.current.facts
    assert others_got_the_lock == [True]


def test_a_refused_conversion_changes_nothing_and_says_which_item(node):
    n, kb, handlers, lines = node
    before = snapshot(kb)
    assert handlers["~update_array"](array([ADD, 9], [visited("wp4"), visited("wp5")])).success is False
    assert snapshot(kb) == before
    assert lines and "unknown update_type 9" in lines[0]


def test_keys_that_name_no_parameter_are_logged_by_the_node(node):
    n, kb, handlers, lines = node
    assert handlers["~update"](KnowledgeUpdateServiceRequest(update_type=ADD,
                                                             knowledge=visited("wp6", key="place"))).success
    assert ("visited", "wp6") in kb.current.facts
    assert lines == ["predicate 'visited': no key of 'place' names a parameter of it (wp): the values are "
                     "read by position"]
