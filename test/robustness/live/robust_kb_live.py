#!/usr/bin/env python3
"""rosplan_knowledge_base under load and bad input: 8 threads hammer it with mixed update_array
calls and queries (every all-or-nothing update must be seen whole or not at all), then the
knowledge base corpus: each bad request refused with its reason, state byte-identical, the node
still answering."""
import os
import sys
import threading
import time
import unittest

import rospy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kb_cases import KnowledgeBaseClient, U, fact, instance, query_cases, target  # noqa: E402
from probe import Outcome, RosoutWatch, run_case  # noqa: E402
from rosplan_knowledge_msgs.srv import GetAttributeService, KnowledgeQueryService, KnowledgeUpdateServiceArray  # noqa: E402

import rostest  # noqa: E402

KB = "/rosplan_knowledge_base/"
HAMMER_SECONDS = 6.0


class Hammer:
    """Threads that each own persistent connections, so the node serves them concurrently."""

    def __init__(self) -> None:
        self.violations = []
        self.counts = {"moves": 0, "refused": 0, "queries": 0, "big": 0}
        self.lock = threading.Lock()
        self.stop_at = time.monotonic() + HAMMER_SECONDS

    def note(self, text: str) -> None:
        with self.lock:
            if len(self.violations) < 20:
                self.violations.append(text)

    def count(self, key: str) -> None:
        with self.lock:
            self.counts[key] += 1

    def guarded(self, fn, *args):
        """Run a thread's work; any exception (a service error) is a violation, not a lost thread."""
        def run():
            try:
                fn(*args)
            except Exception as e:  # noqa: B902 - reported as a violation
                self.note("%s: %s: %s" % (fn.__name__, type(e).__name__, str(e)[:200]))
        return threading.Thread(target=run)

    def proxies(self):
        return (rospy.ServiceProxy(KB + "update_array", KnowledgeUpdateServiceArray, persistent=True),
                rospy.ServiceProxy(KB + "query_state", KnowledgeQueryService, persistent=True),
                rospy.ServiceProxy(KB + "state/propositions", GetAttributeService, persistent=True))

    def robot_at(self, props, robot: str):
        return [a.values[1].value for a in props("robot_at").attributes if a.values[0].value == robot]

    def mover(self, index: int) -> None:
        """Moves its own robot between waypoints, every third array ending in a bad item."""
        update, query, props = self.proxies()
        robot = "mover%d" % index
        where, k = "wp0", 0
        while time.monotonic() < self.stop_at:
            k += 1
            to = "wp%d" % ((index * 3 + k) % 11)
            items = [fact("robot_at", robot, where), fact("robot_at", robot, to)]
            types = [U.REMOVE_KNOWLEDGE, U.ADD_KNOWLEDGE]
            bad = k % 3 == 0
            if bad:
                items.append(fact("robot_at", robot, "nowhere"))
                types.append(U.ADD_KNOWLEDGE)
            try:
                ok = update(types, items).success
            except rospy.ServiceException as e:
                self.note("%s: update_array failed: %s" % (robot, e))
                return
            if ok == bad:
                self.note("%s: %s array %s" % (robot, "bad" if bad else "good", "accepted" if ok else "refused"))
            if ok:
                where = to
                self.count("moves")
            else:
                self.count("refused")
            at = self.robot_at(props, robot)
            if at != [where]:
                self.note("%s should be at %s, the knowledge base says %s" % (robot, where, at))

    def watcher(self) -> None:
        """Reads while the movers write: every mover is always at exactly one waypoint."""
        update, query, props = self.proxies()
        while time.monotonic() < self.stop_at:
            seen = {}
            for a in props("robot_at").attributes:
                seen.setdefault(a.values[0].value, []).append(a.values[1].value)
            for robot, wps in seen.items():
                if len(wps) != 1:
                    self.note("watcher: %s at %s" % (robot, wps))
            answer = query([fact("robot_at", "mover%d" % i) for i in range(6)])
            if not answer.all_true:
                self.note("watcher: query_state says a mover is nowhere: %s" % list(answer.results))
            self.count("queries")

    def big(self) -> None:
        """Large arrays: add 600 instances with facts, then remove them in an array whose last
        item is bad (refused: nothing removed), then in a good one."""
        update, query, props = self.proxies()
        names = ["big%d" % i for i in range(600)]
        while time.monotonic() < self.stop_at:
            add = [instance(n) for n in names] + [fact("visited", n) for n in names]
            if not update([U.ADD_KNOWLEDGE] * len(add), add).success:
                self.note("big: adding 600 instances was refused")
                return
            remove = [instance(n) for n in names] + [fact("visited", "nowhere")]
            if update([U.REMOVE_KNOWLEDGE] * len(remove), remove).success:
                self.note("big: an array with a bad last item was applied")
            left = sum(1 for a in props("visited").attributes if a.values[0].value.startswith("big"))
            if left != len(names):
                self.note("big: %d of %d visited facts left after a refused removal" % (left, len(names)))
            if not update([U.REMOVE_KNOWLEDGE] * len(names), remove[:-1]).success:
                self.note("big: the good removal was refused")
            self.count("big")


class KnowledgeBaseRobustness(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robust_kb_live")
        cls.kb = KnowledgeBaseClient(KB)
        cls.watch = RosoutWatch()
        rospy.sleep(0.5)

    def test_1_eight_threads_see_every_array_whole_or_not_at_all(self):
        add = [instance("mover%d" % i, "robot") for i in range(6)] + [fact("robot_at", "mover%d" % i, "wp0")
                                                                      for i in range(6)]
        self.assertTrue(self.kb.update_array([U.ADD_KNOWLEDGE] * len(add), add).success)
        hammer = Hammer()
        threads = [hammer.guarded(hammer.mover, i) for i in range(6)]
        threads += [hammer.guarded(hammer.watcher), hammer.guarded(hammer.big)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(HAMMER_SECONDS + 60)
        self.assertEqual(hammer.violations, [])
        self.assertGreater(hammer.counts["moves"], 20, hammer.counts)
        self.assertGreater(hammer.counts["refused"], 10, hammer.counts)
        self.assertGreater(hammer.counts["queries"], 10, hammer.counts)
        self.assertGreater(hammer.counts["big"], 0, hammer.counts)
        self.assertFalse(any(n.startswith("big") for n in self.kb.all_instances().instances))
        remove = [instance("mover%d" % i, "robot") for i in range(6)]
        self.assertTrue(self.kb.update_array([U.REMOVE_KNOWLEDGE] * 6, remove).success)

    def test_2_corpus(self):
        self.maxDiff = None     # every case not as expected, in full
        t = target(self.kb, self.watch)
        results = [run_case(t, c, self.watch) for c in t.cases + query_cases(self.kb)]
        wrong = ["%s: %s (%s)" % (r.case.name, r.outcome.value, r.detail) for r in results
                 if r.outcome is not (Outcome.ACCEPTED if r.case.accept else Outcome.CLEAR_ERROR)]
        self.assertEqual(wrong, [])
        self.assertGreaterEqual(len(results), 60)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "robust_kb_live", KnowledgeBaseRobustness)
