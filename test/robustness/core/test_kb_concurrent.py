"""Concurrent updates: each apply_all keeps its own undo journal and runs under the knowledge
base's lock, so overlapping calls (rospy serves each on its own thread) neither fail on another
call's journal nor leave part of a refused array applied."""
import threading

import pytest
from kb_fixtures import doors_kb, fact, instance, snapshot

from rosplan_multirobot.knowledge import KnowledgeError


def big_kb(n: int):
    kb = doors_kb()
    kb.apply_all([instance("add_knowledge", "x%d" % i) for i in range(n)]
                 + [fact("add_knowledge", "visited", "x%d" % i) for i in range(n)])
    return kb


def test_a_large_refused_array_overlapping_small_updates_leaves_only_the_small_ones():
    n = 3000
    kb = big_kb(n)
    bad_last = [instance("remove_knowledge", "x%d" % i) for i in range(n)] + [fact("add_knowledge", "visited", "nowhere")]
    errors, small_failures = [], []

    def big():
        for _ in range(3):
            try:
                kb.apply_all(bad_last)
            except KnowledgeError as e:
                errors.append(str(e))

    def small(i):
        for j in range(10):
            try:
                kb.apply(fact("add_knowledge", "visited", "wp%d" % ((i + j) % 11)))
            except Exception as e:   # before: 'NoneType' object has no attribute 'append'
                small_failures.append(repr(e))

    threads = [threading.Thread(target=big)] + [threading.Thread(target=small, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert small_failures == []
    assert len(errors) == 3 and all("update %d of %d" % (n + 1, n + 1) in e for e in errors)
    assert all(("x%d" % i) in kb.instances for i in range(n))          # no removal left applied
    assert len([f for f in kb.current.facts if f[0] == "visited" and f[1].startswith("x")]) == n
    assert {("visited", "wp%d" % i) for i in range(11)} <= kb.current.facts


def test_eight_threads_of_all_or_nothing_moves_keep_one_robot_at_per_robot():
    kb = doors_kb()
    before = snapshot(kb)
    failures = []

    def mover(seed):
        for k in range(40):
            wp_from = sorted(w for (p, r, w) in [f for f in kb.facts("robot_at")] if r == "robot1")
            if not wp_from:
                failures.append("robot1 has no robot_at")
                return
            to = "wp%d" % ((seed * 7 + k) % 11)
            bad = (k % 3 == 0)
            move = [fact("remove_knowledge", "robot_at", "robot1"), fact("add_knowledge", "robot_at", "robot1", to)]
            if bad:
                move.append(fact("add_knowledge", "robot_at", "robot1", "nowhere"))
            try:
                kb.apply_all(move)
                if bad:
                    failures.append("a bad array was applied")
            except KnowledgeError:
                if not bad:
                    failures.append("a good array was refused")
            at = [f for f in kb.facts("robot_at") if f[1] == "robot1"]
            if len(at) != 1:
                failures.append("robot1 at %s" % at)

    threads = [threading.Thread(target=mover, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert failures == []
    assert snapshot(kb)[0] == before[0]    # instances untouched


def test_an_unexpected_exception_inside_an_array_rolls_it_back_too():
    kb = doors_kb()
    before = snapshot(kb)
    breaking = fact("add_knowledge", "visited", "wp4")
    breaking.values = [("", _BreaksWhenRead())]
    updates = [fact("add_knowledge", "visited", "wp3"), instance("add_knowledge", "wp99"),
               fact("add_knowledge", "visited", "wp99"), breaking]
    with pytest.raises(RuntimeError):
        kb.apply_all(updates)
    assert snapshot(kb) == before
    kb.apply(fact("add_knowledge", "visited", "wp3"))     # and the next call works
    assert ("visited", "wp3") in kb.current.facts


class _BreaksWhenRead:
    def __str__(self):
        raise RuntimeError("an input that breaks while being read")
