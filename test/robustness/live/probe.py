"""Live robustness cases: one bad (or good) request to a running node, judged the way the
robustness campaign judges it.

A case sends its request with a deadline and compares the node's state before and after (as the
bytes of the serialised state-service answers), then checks that the node still answers a good
request. The outcome is one of:

- CLEAR_ERROR: refused, the specific reason given (in the answer or the node's log), state
  byte-identical, the node still answers;
- ACCEPTED: a good request the node carried out as asked;
- TRACEBACK: the handler raised (rospy answered with an error) or the node logged a traceback;
- UNCLEAR: refused, state unchanged, but the expected reason was given nowhere;
- WRONG: a good request refused or answered wrongly;
- CORRUPTION: state changed by a refused request, or a good request gave a wrong state;
- HANG: no answer within the deadline;
- DEAD: the node does not answer a good request afterwards.
"""
import io
import threading
import time
from dataclasses import dataclass, field
from enum import Enum
from typing import Callable, List, Optional

import rospy
from rosgraph_msgs.msg import Log


class Outcome(str, Enum):
    CLEAR_ERROR = "clear error"
    ACCEPTED = "accepted"
    TRACEBACK = "traceback"
    UNCLEAR = "unclear error"
    WRONG = "wrong answer"
    CORRUPTION = "corruption"
    HANG = "hang"
    DEAD = "dead"


@dataclass
class Case:
    name: str
    group: str                              # which node / defect class
    send: Callable[[], object]              # performs the request, returns the answer
    refused: Callable[[object], bool]       # True when the answer says "refused"
    reason: str = ""                        # text the answer or the node's log must contain
    accept: bool = False                    # a good request: must not be refused
    check: Optional[Callable[[object], str]] = None   # '' when a good answer is right, else why not
    timeout: float = 10.0
    reason_in: Optional[Callable[[object], str]] = None   # the answer's own message field, if any


@dataclass
class Result:
    case: Case
    outcome: Outcome
    detail: str = ""
    seconds: float = 0.0


def serialised(*answers) -> bytes:
    """The bytes ROS would send for these messages: 'byte-identical' is checked on these."""
    buff = io.BytesIO()
    for a in answers:
        a.serialize(buff)
    return buff.getvalue()


class RosoutWatch:
    """Collects /rosout lines (warnings and worse) so a case can find its reason or a traceback."""

    def __init__(self) -> None:
        self.lines: List[Log] = []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber("/rosout", Log, self._got, queue_size=1000)

    def _got(self, msg: Log) -> None:
        if msg.level >= Log.WARN:
            with self.lock:
                self.lines.append(msg)

    def mark(self) -> int:
        with self.lock:
            return len(self.lines)

    def since(self, mark: int) -> List[Log]:
        with self.lock:
            return list(self.lines[mark:])

    def wait_for(self, mark: int, text: str, node: str = "", timeout: float = 3.0) -> Optional[Log]:
        deadline = time.monotonic() + timeout
        while True:
            for line in self.since(mark):
                if text in line.msg and (not node or line.name.endswith(node)):
                    return line
            if time.monotonic() > deadline:
                return None
            time.sleep(0.02)


def call_with_deadline(fn: Callable[[], object], timeout: float):
    """(answer, error, hung): the call runs on its own thread so a hang cannot stop the run."""
    box = {}

    def run():
        try:
            box["answer"] = fn()
        except Exception as e:  # noqa: B902 - every failure is an outcome here
            box["error"] = e
    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(timeout)
    if t.is_alive():
        return None, None, True
    return box.get("answer"), box.get("error"), False


@dataclass
class Target:
    """A node under test: how to read its state and a good request it must keep answering."""
    node: str                                    # node name as it logs (e.g. /rosplan_knowledge_base)
    snapshot: Callable[[], bytes]
    alive: Callable[[], bool]
    cases: List[Case] = field(default_factory=list)


def run_case(target: Target, case: Case, watch: RosoutWatch) -> Result:
    start = time.monotonic()

    def done(outcome, detail=""):
        return Result(case, outcome, detail, time.monotonic() - start)

    before, error, hung = call_with_deadline(target.snapshot, 30.0)
    if hung or error is not None:
        return done(Outcome.DEAD if hung else Outcome.TRACEBACK,
                    "the state could not be read before the case: %s" % (str(error)[:200] if error else "no answer"))
    mark = watch.mark()
    answer, error, hung = call_with_deadline(case.send, case.timeout)

    if hung:
        return done(Outcome.HANG, "no answer in %.0f s" % case.timeout)
    if error is not None:
        text = str(error)
        if isinstance(error, rospy.ServiceException) and "responded with an error" in text:
            return done(Outcome.TRACEBACK, text[:300])
        if not _answers(target):
            return done(Outcome.DEAD, text[:300])
        return done(Outcome.TRACEBACK, "%s: %s" % (type(error).__name__, text[:300]))
    if not _answers(target):
        return done(Outcome.DEAD, "no answer to a good request afterwards")
    after, error, hung = call_with_deadline(target.snapshot, 30.0)
    if hung or error is not None:
        return done(Outcome.TRACEBACK if error else Outcome.HANG,
                    "the state could not be read after the case: %s" % (str(error)[:200] if error else "no answer"))
    tb = [m for m in watch.since(mark) if "Traceback" in m.msg and m.name.endswith(target.node)]
    if tb:
        return done(Outcome.TRACEBACK, tb[0].msg[:300])
    refused = case.refused(answer)
    if case.accept:
        if refused:
            return done(Outcome.WRONG, "a good request was refused")
        why = case.check(answer) if case.check else ""
        return done(Outcome.WRONG, why) if why else done(Outcome.ACCEPTED)
    if not refused:
        return done(Outcome.CORRUPTION, "a bad request was accepted%s"
                    % (" and changed the state" if after != before else ""))
    if after != before:
        return done(Outcome.CORRUPTION, "refused, but the state changed")
    if case.reason:
        own = case.reason_in(answer) if case.reason_in else ""
        if case.reason not in own and watch.wait_for(mark, case.reason, target.node) is None:
            return done(Outcome.UNCLEAR, "no %r in the answer or the log" % case.reason)
    return done(Outcome.CLEAR_ERROR)


def _answers(target: Target) -> bool:
    ok, error, hung = call_with_deadline(target.alive, 10.0)
    return bool(ok) and error is None and not hung


def expected(case: Case) -> Outcome:
    return Outcome.ACCEPTED if case.accept else Outcome.CLEAR_ERROR


def run_target(target: Target, watch: RosoutWatch, pending=()) -> List[str]:
    """Run every case of a target; the lines for cases that did not turn out as expected (cases
    named in `pending` are only printed: their fix is not in yet)."""
    wrong = []
    for case in target.cases:
        r = run_case(target, case, watch)
        line = "%s: %s (%s)" % (case.name, r.outcome.value, r.detail)
        if case.name in pending:
            print("pending case %s" % line)
        elif r.outcome is not expected(case):
            wrong.append(line)
    print("%s: %d cases, %d not as expected" % (target.node, len(target.cases), len(wrong)))
    return wrong
