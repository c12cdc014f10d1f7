"""Planning rounds for the goal orders of a mission that runs on (issue 30): the queued orders are
planned together and their plan goes to the fleet without stopping it.

While a plan is being dispatched, the new plan is made from the state that plan leaves (the
dispatcher's projection: the problem assumes the facts its unfinished actions add and lacks
those they delete) and spliced into it: robots still driving finish their actions, idle robots
start at once. With no plan running, the plan is dispatched on its own. The problem's goal is
exactly the queued orders' facts: what the running plan achieves is its own business, and an
order sending a robot elsewhere must not contradict an older one still in the knowledge base.
The idle robots plan first (the busy ones left out of the problem): an order goes to a robot that
can start at once when one can do it; only when they have no plan do the busy robots take part.

When the queued orders have no plan together, the first (highest priority, then oldest) is
planned alone: no plan for it alone fails that order with the planner's reason, and the others
go on to the next round. A pipeline that cannot run (`ready` names a service that is not up, or
the dispatch does not start) fails no order: they stay queued with the reason noted. A splice the dispatcher refuses (its plan ended between projection and
splice) is planned again from the state then.

Pure: the stages are injected callables returning (ok, detail), as dispatch/mission_loop.py's.
"""
from dataclasses import dataclass, field
from typing import Callable, List, Mapping, Optional, Sequence, Tuple

from rosplan_multirobot.pddl import Domain, PddlError
from rosplan_multirobot.pddl.model import Atom
from rosplan_multirobot.pddl.parser import parse_fact
from rosplan_multirobot.pddl.state import atom_text

from .goal_stream import GoalOrder, GoalStream

Stage = Callable[[], Tuple[bool, str]]
NOT_STARTED = "the dispatch did not start"


@dataclass
class Projection:
    """What the dispatcher says of the plan it runs (a PlanProjection answer)."""
    running: bool
    plan_id: int = 0
    added: List[str] = field(default_factory=list)      # "predicate arg ..." facts
    deleted: List[str] = field(default_factory=list)
    busy_robots: List[str] = field(default_factory=list)


@dataclass
class Splice:
    ok: bool
    plan_id: int = 0
    detail: str = ""


@dataclass
class RoundStages:
    project: Callable[[], Projection]
    set_goals: Callable[[Sequence[str]], Tuple[bool, str]]       # the problem's goal: these facts
    assume: Callable[[Sequence[str], Sequence[str]], None]       # (facts added, facts deleted)
    generate: Stage
    plan: Stage
    parse: Stage
    splice: Callable[[], Splice]
    dispatch: Callable[[], Tuple[bool, int, str]]     # start a dispatch: (started, plan id, why not)
    # why no round can run now ('' when one can): a service of the pipeline is not up
    ready: Callable[[], str] = lambda: ""
    # the mission's robots (empty: unknown), and the robots to leave out of the next problem
    robots: Callable[[], Sequence[str]] = lambda: ()
    exclude: Callable[[Sequence[str]], None] = lambda robots: None


@dataclass
class RoundResult:
    planned: List[int] = field(default_factory=list)     # order ids put into a plan
    failed: List[int] = field(default_factory=list)      # order ids failed alone
    plan_id: Optional[int] = None
    spliced: bool = False
    detail: str = ""


def fact_checker(domain: Domain, objects: Mapping[str, str]) -> Callable[[str], str]:
    """GoalStream's check: a positive ground atom over the domain's predicates and these objects
    (name -> type), in canonical form; ValueError saying why not."""
    def check(text: str) -> str:
        try:
            fact = parse_fact(text, domain, objects, numeric=False, filename="goal")
        except PddlError as e:
            raise ValueError(str(e)) from None
        if not isinstance(fact, Atom):
            raise ValueError("a goal order's fact is an atom like '(p a b)', not a value")
        return atom_text(fact.atom)
    return check


class GoalRounds:
    def __init__(self, stream: GoalStream, stages: RoundStages, log: Callable[[str], None] = lambda s: None) -> None:
        self.stream = stream
        self.stages = stages
        self.log = log

    def run(self) -> RoundResult:
        """Plan the queued orders once (see the module's doc); every order queued at the start
        is planned, failed, or left queued for the next round with nothing else planned."""
        result = RoundResult()
        queued = self.stream.queued()
        why = self.stages.ready() if queued else ""
        if why:
            return self._wait(queued, result, why)
        while queued:
            ok, detail = self._plan(queued, result)
            if ok:
                return result
            if detail.startswith(NOT_STARTED):      # nothing wrong with the orders
                return self._wait(queued, result, detail)
            first = queued[0]
            if len(queued) > 1:
                ok, alone = self._plan([first], result)
                if ok:
                    others = len(queued) - 1
                    result.detail += "; %d other order%s for the next round" % (
                        others, " waits" if others == 1 else "s wait")
                    return result
                detail = alone
            self.stream.fail([first.id], "no plan for it: %s" % detail)
            result.failed.append(first.id)
            self.log("goal order %d failed: no plan for it: %s" % (first.id, detail))
            queued = [o for o in self.stream.queued() if o.id != first.id]
        return result

    def _plan(self, orders: Sequence[GoalOrder], result: RoundResult) -> Tuple[bool, str]:
        """Plan `orders` together and hand the plan out; (ok, why not)."""
        for _ in range(2):      # a refused splice is planned once more, from the state then
            projection = self.stages.project()
            ok, detail = self._make_plan(orders, projection)
            if not ok:
                return False, detail
            ids = [o.id for o in orders]
            if projection.running:
                splice = self.stages.splice()
                if splice.ok:
                    self._planned(ids, splice.plan_id, result, True,
                                  "spliced into plan %d (%s)" % (splice.plan_id, splice.detail))
                    return True, ""
                self.log("splice refused (%s): planning again" % splice.detail)
                continue
            started, plan_id, why = self.stages.dispatch()
            if not started:
                return False, "%s: %s" % (NOT_STARTED, why)
            self._planned(ids, plan_id, result, False, "dispatched as plan %d" % plan_id)
            return True, ""
        return False, "the dispatcher refused the splice twice"

    def _wait(self, queued: Sequence[GoalOrder], result: RoundResult, why: str) -> RoundResult:
        """The orders stay queued, `why` noted on them: the pipeline, not they, is at fault."""
        self.stream.note([o.id for o in queued], "waiting: %s" % why)
        result.detail = "no round: %s" % why
        self.log(result.detail)
        return result

    def _make_plan(self, orders: Sequence[GoalOrder], projection: Projection) -> Tuple[bool, str]:
        """Problem, plan and parse for `orders`: by the idle robots first when some robots are
        busy with the running plan (an idle robot starts at once; a busy one only after its
        running actions), by every robot when the idle ones have no plan."""
        facts = [f for o in orders for f in o.facts]
        ok, detail = self.stages.set_goals(sorted(set(facts), key=facts.index))
        if not ok:
            return False, "setting the goals: %s" % detail
        if projection.running:
            self.stages.assume(projection.added, projection.deleted)
        else:
            self.stages.assume([], [])
        busy = set(projection.busy_robots) if projection.running else set()
        idle = [r for r in self.stages.robots() if r not in busy]
        tries = [sorted(busy), []] if busy and idle else [[]]
        for excluded in tries:
            self.stages.exclude(excluded)
            ok, detail = self._stages()
            if ok:
                return True, ""
            if excluded:
                self.log("no plan by the idle robots alone (%s): planning with the busy ones too" % detail)
        return False, detail

    def _stages(self) -> Tuple[bool, str]:
        for name, stage in (("problem", self.stages.generate), ("planning", self.stages.plan),
                            ("parsing", self.stages.parse)):
            ok, detail = stage()
            if not ok:
                return False, "%s failed: %s" % (name, detail)
        return True, ""

    def _planned(self, ids: List[int], plan_id: int, result: RoundResult, spliced: bool, what: str) -> None:
        self.stream.planned(ids, plan_id)
        self.stream.running(plan_id)
        result.planned.extend(ids)
        result.plan_id, result.spliced = plan_id, spliced
        result.detail = "orders %s %s" % (", ".join(map(str, ids)), what)
        self.log(result.detail)
