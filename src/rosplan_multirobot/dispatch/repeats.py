"""What a replan learns from the failure before it (issue 26): a plan that would repeat the ground
action that failed, while what it failed on still holds, is not dispatched again.

The dispatcher's reason names the failed action as ``action N (operator arg...)`` (see
PlanDispatcher.describe) followed by the cause; failure_of() reads it back, for the failures
of an action at the robots only (action_failed, timeout): a plan that failed otherwise (a
false precondition at dispatch, a dead node, the knowledge base) keeps the mission's former
behaviour.

"While the cause still holds" is judged without knowing the domain: a failure is remembered
with the facts that name the action's arguments or an object its cause names (``held for good
by parked robot robot9`` names robot9), as they stood when the replan started. Once one of
those facts changed (robot9 moved, robot15 stands elsewhere) the same action may succeed and a
plan may hold it again. A failure whose cause names no object but the action's own arguments
(``ACTION_FAILED``, a simulated failure, a drive that timed out) names nothing in the way: it
may be transient, and retrying the same action stays allowed, as a replan always did.

The change that makes a different plan possible is the caller's (MissionLoop's `avoid`); the
generic one the ROS mission uses is blocking_facts(): the failed operator's conditions on
static predicates (no operator changes them, e.g. ``connected ?from ?to``), grounded with the
failed arguments. Leaving one of those facts out of the next problem makes exactly that ground
action (and others needing the same fact) impossible for the planner, in any domain, while the
knowledge base and the dispatcher's checks keep the fact; a planner seed would not do, as the
default portfolio's winning member (Kairos's first plan) is deterministic whatever LPG's seed.
"""
import re
from dataclasses import dataclass, field
from typing import AbstractSet, Dict, FrozenSet, Iterable, List, Optional, Sequence, Tuple

GroundAction = Tuple[str, ...]      # (operator, arg, ...), lower case as planners print them
Fact = Tuple[str, ...]              # (predicate, arg, ...)

# Failure kinds of an action that ran at the robots: its own outcome, not the plan's context.
ACTION_FAILURES = ("action_failed", "timeout")

_ACTION = re.compile(r"\baction \d+ \(([^()]+)\)")
_WORD = re.compile(r"[A-Za-z0-9_\-]+")


@dataclass(frozen=True)
class Failure:
    """A ground action that failed, and the dispatcher's words for why."""
    action: GroundAction
    cause: str

    def text(self) -> str:
        return " ".join(self.action)


@dataclass
class Remembered:
    failure: Failure
    attempt: int                        # the attempt it failed in
    facts: Optional[FrozenSet[Fact]] = None   # the facts it depends on (None: not yet seen)
    # whether its cause names an object other than the action's arguments (known once seen)
    external: bool = True


def failure_of(detail: str) -> Optional[Failure]:
    """The failed ground action of a dispatcher reason 'action_failed: action 3 (goto r1 a b):
    action failed (why)', or None for another kind of failure or an unreadable reason."""
    text = (detail or "").strip()
    kind = text.split(":", 1)[0].strip()
    if kind not in ACTION_FAILURES:
        return None
    match = _ACTION.search(text)
    if match is None:
        return None
    words = tuple(match.group(1).lower().split())
    if not words:
        return None
    # the plan's reason is its first failure: the cause ends where a later failure is appended
    cause = text[match.end():].split("; then ", 1)[0].strip(" :")
    return Failure(words, cause)


def relevant_facts(failure: Failure, facts: Iterable[Fact]) -> FrozenSet[Fact]:
    """The facts that name an argument of the failed action or an object its cause names."""
    facts = list(facts)
    objects = {a for f in facts for a in f[1:]}
    named = set(failure.action[1:]) | ({w.lower() for w in _WORD.findall(failure.cause)} & objects)
    return frozenset(f for f in facts if named.intersection(f[1:]))


@dataclass
class RepeatMemory:
    """The failed ground actions of a mission, each with the facts its cause depended on."""
    remembered: List[Remembered] = field(default_factory=list)
    # ground action -> how often a repeat of it was dispatched for want of a different plan
    redispatched: Dict[GroundAction, int] = field(default_factory=dict)

    def redispatch(self, action: GroundAction, limit: int) -> bool:
        """Count one more dispatch of a repeat of `action`, if fewer than `limit` were."""
        if self.redispatched.get(action, 0) >= limit:
            return False
        self.redispatched[action] = self.redispatched.get(action, 0) + 1
        return True

    def remember(self, failure: Failure, attempt: int) -> None:
        self.remembered.append(Remembered(failure, attempt))

    def observe(self, facts: Optional[AbstractSet[Fact]]) -> None:
        """The state a replan starts from: failures not seen yet take their facts from it."""
        if facts is None:
            return
        objects = {a for f in facts for a in f[1:]}
        for r in self.remembered:
            if r.facts is None:
                r.facts = relevant_facts(r.failure, facts)
                named = {w.lower() for w in _WORD.findall(r.failure.cause)} & objects
                r.external = bool(named - set(r.failure.action[1:]))

    def repeated(self, plan: Sequence[GroundAction],
                 facts: Optional[AbstractSet[Fact]]) -> Optional[Remembered]:
        """The latest remembered failure the plan repeats while its facts are unchanged, None
        when it repeats none. A state not known (now or when it was remembered) counts as
        unchanged: without it a repeat cannot be told safe, and dispatching it again would be
        the defect this prevents."""
        actions = {tuple(a) for a in plan}
        for r in reversed(self.remembered):
            if r.failure.action not in actions or not r.external:
                continue
            if r.facts is None or facts is None or relevant_facts(r.failure, facts) == r.facts:
                return r
        return None


def blocking_facts(parameters: Sequence[str], conditions: Iterable[Tuple[bool, str, Sequence[str]]],
                   changed: AbstractSet[str], action: GroundAction,
                   facts: AbstractSet[Fact]) -> List[Fact]:
    """Facts of `facts` whose absence makes `action` impossible: its operator's positive
    conditions (positive, predicate, parameter names or constants) on predicates no operator
    changes (`changed`: every predicate some effect names), grounded with the action's
    arguments; the ones naming most of its arguments first (the most specific to it)."""
    if len(parameters) != len(action) - 1:
        return []
    binding = {p.lower(): a for p, a in zip(parameters, action[1:], strict=True)}
    found: List[Fact] = []
    for positive, predicate, names in conditions:
        if not positive or predicate in changed:
            continue
        fact = (predicate,) + tuple(binding.get(n.lower(), n.lower()) for n in names)
        if fact in facts and fact not in found:
            found.append(fact)
    args = set(action[1:])
    return sorted(found, key=lambda f: (-len(args.intersection(f[1:])), f))
