"""What the mission changes between two attempts (nodes/mission.py): the robots left out of the
next problem (the problem interface's ~excluded_objects) and the static facts left out so that a
failed action is not planned again (its ~excluded_facts, issue 26: dispatch/repeats.py decides
which).

- settle: wait up to ~cancel_wait for every action of the failed (latest) plan to end, then leave
  out the robots whose interfaces died and the robots at no waypoint (a failed goto's recovery
  could not drive them to one: without a location the planner cannot use them, and LPG refuses
  the whole problem).
- avoid: after a plan failed on an action at the robots, a plan that holds that ground action
  again while the facts its cause names are unchanged is not dispatched: one more of the failed
  operator's static conditions grounded with its arguments is left out of the next problem, and
  it is planned again, at most ~max_avoid (default 2) times; with no change left the repeat is
  dispatched again at most ~max_repeats (default 1) times per action (the robot in the way may
  move on), then the mission ends naming the repeat (dispatch/mission_loop.py decides when).
"""
import threading
import time
from typing import Any, FrozenSet, List, Optional, Set, Tuple

import rospy
from rosplan_knowledge_msgs.srv import GetDomainOperatorService

from rosplan_multirobot.dispatch.ledger import ActionLedger
from rosplan_multirobot.dispatch.repeats import Remembered, blocking_facts
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.planning.plan_file import read_plan_file
from rosplan_multirobot.planning.readers import PlanReadError, read_plan_output
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseError


class ReplanChanges:
    def __init__(self, knowledge: Any, problem_node: str, plan_path: str = "", cancel_wait: float = 0.0,
                 robot_names: Optional[List[str]] = None, robot_type: str = DEFAULT_VOCABULARY.robot_type,
                 location_predicate: str = DEFAULT_VOCABULARY.at) -> None:
        self.knowledge = knowledge          # the knowledge base's client
        self.problem_node = problem_node
        self.plan_path = plan_path
        # wall seconds: a cancelled goto restores robot_at and its reservations through
        # service calls, which take wall time whatever the simulator's speed
        self.cancel_wait = cancel_wait
        # the mission's robots by name (the scenario tool lists them): an untyped domain's robot
        # type is `object`, whose instances are not all robots
        self.robot_names = list(robot_names or [])
        self.robot_type, self.location_predicate = robot_type, location_predicate
        self.ledger = ActionLedger()
        self.ledger_lock = threading.Lock()
        self.excluded_facts: List[str] = []
        self.changed_predicates: Optional[Set[str]] = None   # read once per mission

    def new_mission(self) -> None:
        self.exclude([])
        self.restore()
        self.changed_predicates = None

    def exclude(self, robots: Any) -> None:
        rospy.set_param(self.problem_node + "/excluded_objects", sorted(robots))

    # ------------------------------------------------------------ settle
    def settle(self, lost_robots: Set[str]) -> str:
        """Before replanning: what it left out ('' for nothing), named in the next attempt."""
        end = time.time() + self.cancel_wait
        while not rospy.is_shutdown():
            with self.ledger_lock:
                left = self.ledger.unfinished(self.ledger.latest_plan)
            if not left:
                break
            if time.time() >= end:
                rospy.logwarn("mission: replanning while %s (plan, action) still run: no "
                              "feedback within %.1f s of the cancel", left, self.cancel_wait)
                break
            time.sleep(0.05)
        notes = []
        if lost_robots:
            notes.append("planned without %s (their action interfaces are dead)" % ", ".join(sorted(lost_robots)))
        nowhere = sorted(self.unlocated_robots() - lost_robots)
        if nowhere:
            notes.append("planned without %s: at no waypoint (no %s fact; the failed goto could "
                         "not drive %s to one)" % (", ".join(nowhere), self.location_predicate,
                                                   "them" if len(nowhere) > 1 else "it"))
        if notes:
            rospy.logwarn("mission: %s", "; ".join(notes))
        self.exclude(lost_robots | set(nowhere))
        return "; ".join(notes)

    def unlocated_robots(self) -> Set[str]:
        """The robots (~robots, else the instances of ~robot_type) that no ~location_predicate
        fact places; none when the knowledge base cannot tell or the domain has no such predicate."""
        try:
            robots = set(self.robot_names) or set(self.knowledge.instances_of(self.robot_type))
            if not robots:
                return set()
            placed = {f[1] for f in self.knowledge.facts(self.location_predicate) if len(f) > 1}
        except KnowledgeBaseError as e:
            rospy.logwarn("mission: cannot tell which robots are at a waypoint: %s", e)
            return set()
        if not placed:
            return set()        # no location facts at all: not this domain's vocabulary
        return robots - placed

    # ------------------------------------------------------------ repeats (issue 26)
    def plan_actions(self) -> Optional[List[Tuple[str, ...]]]:
        """The ground actions of the plan just parsed (None when the file cannot be read: the
        plan is then not checked, as before)."""
        try:
            text = read_plan_file(self.plan_path, 16 * 1024 * 1024)
            return [(line.name,) + tuple(line.args) for line in read_plan_output(text)]
        except PlanReadError as e:
            rospy.logwarn("mission: cannot read the plan to check it for repeats: %s", e)
            return None

    def facts(self) -> Optional[FrozenSet[Tuple[str, ...]]]:
        try:
            return frozenset(tuple(w.lower() for w in f) for f in self.knowledge.state().facts)
        except KnowledgeBaseError as e:
            rospy.logwarn("mission: cannot read the state to judge a repeated failure: %s", e)
            return None

    def _changed(self) -> Set[str]:
        """Every predicate some operator's effects name (the others are static)."""
        if self.changed_predicates is None:
            names = [f.name for f in self.knowledge.call("domain/operators", GetDomainOperatorService).operators]
            changed: Set[str] = set()
            for name in names:
                op = self.knowledge.operator(name)
                if op is not None:
                    changed.update(n for n, _ in op.start_add + op.start_del + op.end_add + op.end_del)
            self.changed_predicates = {n.lower() for n in changed}
        return self.changed_predicates

    def avoid(self, repeat: Remembered, n: int) -> str:
        """Leave one more static condition of the repeated action out of the next problem:
        generic (any domain whose operator has one), it forbids exactly what failed, and the
        knowledge base keeps the fact. A planner seed was not chosen: the default portfolio's
        deterministic member usually wins, and a request may not change the command line."""
        action = repeat.failure.action
        try:
            op = self.knowledge.operator(action[0])
            facts = self.facts()
            if op is None or facts is None:
                return ""
            conditions = [c for when in op.conditions.values() for c in when]
            candidates = blocking_facts(op.parameters, conditions, self._changed(), action, facts)
        except (KnowledgeBaseError, rospy.ROSException, rospy.ServiceException) as e:
            rospy.logwarn("mission: no change to avoid repeating %s: %s", " ".join(action), e)
            return ""
        fresh = [" ".join(f) for f in candidates if " ".join(f) not in self.excluded_facts]
        if not fresh:
            return ""
        self.excluded_facts.append(fresh[0])
        rospy.set_param(self.problem_node + "/excluded_facts", list(self.excluded_facts))
        rospy.logwarn("mission: plan repeats %s, which failed (%s): planning again without (%s)",
                      " ".join(action), repeat.failure.cause, fresh[0])
        return "without (%s) in the problem" % fresh[0]

    def restore(self) -> None:
        self.excluded_facts = []
        rospy.set_param(self.problem_node + "/excluded_facts", [])
