"""The plans the dispatcher receives and the core it builds for one: the latest CompletePlan and
EsterelPlan of the parsing interface, the domain, and the PlanDispatcher over the plan's ground
actions, its plan graph (the EsterelPlan's, else built) and the knowledge base's goal.

A plan older than the last one the parser parsed (its id below the parser's last_plan_id
parameter, beside the plan topic) or than one already received is refused with a configuration
failure saying so (dispatch/freshness.py). The domain is ~domain_path, or the knowledge base's
own domain_path parameter when ~domain_path is not given (upstream reads the domain from the
knowledge base)."""
import threading
import time
from typing import Any, Callable, List, NamedTuple, Optional, Tuple

import rospy

from rosplan_multirobot.actions.effects import domain_keys
from rosplan_multirobot.dispatch import PlanDispatcher, PlanItem
from rosplan_multirobot.dispatch.freshness import held_plan_id, parsed_plan_id, stale_plan
from rosplan_multirobot.dispatch.graph_order import precedences_from_plan_graph
from rosplan_multirobot.dispatch.knowledge import KnowledgeUnavailable
from rosplan_multirobot.dispatch.plan_objects import PlanObjects
from rosplan_multirobot.pddl import Condition, Domain, PddlError, ground_action, load_domain
from rosplan_multirobot.pddl.vocabulary import robot_key_problems
from rosplan_multirobot.planning.graph import PlanGraph, build_plan_graph
from rosplan_multirobot.ros.adapters.clock import RosClock, RosLog
from rosplan_multirobot.ros.adapters.dispatcher_params import DispatcherParams
from rosplan_multirobot.ros.adapters.kb_cache import CachedKnowledgeBase
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseError
from rosplan_multirobot.ros.adapters.topics import plan_id_param
from rosplan_multirobot.ros.convert.plan_conversion import (
    PlanMessageError,
    complete_plan_from_esterel,
    complete_plan_to_steps,
    graph_from_esterel,
)

Built = Tuple[Optional[PlanDispatcher], str]    # the core, or None and why


class Plan(NamedTuple):
    """A parsed plan as the dispatcher runs it (or splices it into the running one)."""
    items: List[PlanItem]
    graph: PlanGraph
    goal: Condition
    plan_id: int


class PlanIntake:
    def __init__(self, params: DispatcherParams, lock: threading.RLock) -> None:
        self.params = params
        self.lock = lock              # the dispatcher's: plan and graph change under it
        self.plan: Any = None         # the latest CompletePlan
        self.graph: Any = None        # the latest EsterelPlan
        self.plan_seq = 0             # CompletePlans received
        self.last_dispatched_seq: Optional[int] = None
        self.newest_plan_id: Optional[int] = None    # the largest plan id received
        # the parser's id of the last plan it parsed (issue 31: a plan it could not publish
        # left the one before on the topic, and that one was dispatched)
        self.plan_id_param = plan_id_param(params.plan_topic)
        self.domain: Optional[Domain] = None
        self.domain_loaded_from = ""

    # ------------------------------------------------------------ messages
    def on_plan(self, msg: Any) -> None:
        try:
            plan_id: Optional[int] = held_plan_id(action.plan_id for action in msg.plan)
        except ValueError:
            plan_id = None      # dispatch_plan refuses it, saying why
        with self.lock:
            self.plan = msg
            self.plan_seq += 1
            newest = self.newest_plan_id
            if plan_id is not None and (newest is None or plan_id > newest):
                self.newest_plan_id = plan_id
        if plan_id is not None and newest is not None and plan_id < newest:
            rospy.logwarn("received plan %d after plan %d: a stale plan message, it will not be "
                          "dispatched", plan_id, newest)
        rospy.loginfo("received a plan of %d actions%s", len(msg.plan),
                      "" if plan_id is None else " (plan %d)" % plan_id)

    def on_graph(self, msg: Any) -> None:
        with self.lock:
            self.graph = msg

    def on_esterel_plan(self, msg: Any) -> None:
        """An EsterelPlan on the plan topic (~plan_topic_type esterel): only its actions; the
        edges are master's construction (planning/upstream_graph.py), which orders no numeric
        fluent, so build_core orders the actions by this project's graph."""
        self.on_plan(complete_plan_from_esterel(msg))

    # ------------------------------------------------------------ freshness
    def last_parsed_plan_id(self) -> Optional[int]:
        """The parser's last_plan_id parameter (a call to the master: never under the lock)."""
        try:
            return parsed_plan_id(rospy.get_param(self.plan_id_param, None))
        except (OSError, rospy.ROSException) as e:
            rospy.logwarn_throttle(10.0, "cannot read %s: %s", self.plan_id_param, e)
            return None

    def staleness(self, last_parsed: Optional[int]) -> str:
        """'' or why the plan held must not be dispatched: older than the last one parsed or
        than one received before it, or its actions disagree on its id."""
        if self.plan is None:
            return ""
        try:
            held = held_plan_id(action.plan_id for action in self.plan.plan)
        except ValueError as e:
            return str(e)
        return stale_plan(held, last_parsed, self.newest_plan_id)

    def wait_for_new_plan(self) -> None:
        """dispatch_plan usually follows parse_plan at once, and the new CompletePlan may still
        be on its way: give it ~new_plan_wait seconds before dispatching the one already run
        (which is refused when it is older than the last plan parsed)."""
        last_parsed = self.last_parsed_plan_id()
        deadline = time.monotonic() + self.params.new_plan_wait
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            with self.lock:
                # a new plan older than the last one parsed is not the one awaited
                if (self.plan is not None and self.plan_seq != self.last_dispatched_seq
                        and not self.staleness(last_parsed)):
                    return
            time.sleep(0.02)
        rospy.loginfo("dispatch_plan: no plan newer than the last one arrived within %.1f s: "
                      "dispatching the latest", self.params.new_plan_wait)

    # ------------------------------------------------------------ the core
    def parameter_names(self, name: str) -> List[str]:
        """The running plan's domain's parameter names of predicate or function `name`."""
        return domain_keys(self.domain)(name) if self.domain is not None else []

    def load_domain(self) -> Tuple[Optional[Domain], str]:
        """The domain: ~domain_path, or the file the knowledge base loaded (its domain_path)."""
        path = self.params.domain_path or rospy.get_param(self.params.kb + "/domain_path", "")
        if not path:
            return None, ("no domain: ~domain_path is unset and the knowledge base %s has no "
                          "domain_path parameter" % self.params.kb)
        if self.domain is not None and self.domain_loaded_from == path:
            return self.domain, ""
        try:
            domain = load_domain(path)
        except (OSError, PddlError, ValueError) as e:
            return None, "cannot load the domain %s: %s" % (path, e)
        self.domain_loaded_from = path
        # a robot key that no operator has (or one operator misspells) attributes actions to
        # no robot: say so once per domain (the scenario tool sets it from its vocabulary)
        errors, warnings = robot_key_problems(domain, self.params.robot_key)
        for problem in errors + warnings:
            rospy.logwarn("~robot_param_key %s: %s (%s)", self.params.robot_key, problem, path)
        return domain, ""

    def _graph(self, domain: Domain, plan_id: int, steps: Any) -> Tuple[Optional[PlanGraph], str]:
        """The EsterelPlan's graph when it is this plan's (None when there is none), or why not."""
        if self.graph is None or not self.graph.nodes or not steps:
            return None, ""
        graph_plan_ids = {n.action.plan_id for n in self.graph.nodes if n.node_type != n.PLAN_START}
        if graph_plan_ids != {plan_id}:
            return None, ""
        try:
            graph = graph_from_esterel(domain, self.graph)
        except (PlanMessageError, ValueError) as e:
            return None, "plan graph not usable: %s" % e
        if len(graph.steps) != len(steps):
            return None, "the plan graph has %d actions, the plan %d" % (len(graph.steps), len(steps))
        return graph, ""

    def build_plan(self, knowledge: CachedKnowledgeBase, last_parsed: Optional[int]) -> Tuple[Optional[Plan], str]:
        """The latest plan's items, graph, goal and id, or None and why it cannot be dispatched."""
        if self.plan is None:
            return None, "no plan received on the plan topic"
        stale = self.staleness(last_parsed)
        if stale:
            return None, stale
        self.domain, why = self.load_domain()
        domain = self.domain
        if domain is None:
            return None, why
        plan_id = self.plan.plan[0].plan_id if self.plan.plan else self.plan_seq
        try:
            steps = complete_plan_to_steps(domain, self.plan)
            objects = PlanObjects(domain, steps, knowledge.state())
            items = [PlanItem(i, s, ground_action(domain, objects, s.name, s.args),
                              robot_key=self.params.robot_key) for i, s in enumerate(steps)]
        except (PlanMessageError, ValueError) as e:
            return None, "plan does not fit the domain: %s" % e
        except (rospy.ServiceException, KnowledgeUnavailable) as e:
            return None, "knowledge base unreachable: %s" % e
        graph, why = self._graph(domain, plan_id, steps)
        if why:
            return None, why
        mode = self.params.mode
        if mode == "graph" and graph is None and steps and self.params.plan_topic_type != "esterel":
            return None, "mode graph needs the plan graph of plan %d (no EsterelPlan of it)" % plan_id
        if graph is None:
            try:   # the failure policy needs the plan's dependencies in every mode
                graph = build_plan_graph(domain, objects, steps)
            except ValueError as e:
                return None, "cannot build the plan graph: %s" % e
        try:
            goal = knowledge.goal()
        except KnowledgeBaseError as e:
            return None, "cannot read the goals: %s" % e
        return Plan(items, graph, goal, plan_id), ""

    def build_core(self, knowledge: CachedKnowledgeBase, last_parsed: Optional[int],
                   publish: Callable[[PlanItem, int], None], cancel: Callable[[PlanItem, int], None],
                   unaccepted: Callable[[PlanItem], str]) -> Built:
        """The PlanDispatcher for the latest plan, or a reason why there is none."""
        plan, why = self.build_plan(knowledge, last_parsed)
        if plan is None:
            return None, why
        plan_id, graph, mode = plan.plan_id, plan.graph, self.params.mode
        try:
            return PlanDispatcher(plan.items, mode, knowledge, lambda item: publish(item, plan_id), RosClock(),
                                  precedences=precedences_from_plan_graph(graph) if mode == "graph" else None,
                                  goal=plan.goal, late_tolerance=self.params.late_tolerance,
                                  action_timeout_factor=self.params.timeout_factor, plan_id=plan_id,
                                  log=RosLog(), cancel_sink=lambda item: cancel(item, plan_id),
                                  graph=graph, describe_unaccepted=unaccepted,
                                  knowledge_timeout=self.params.kb_timeout), ""
        except ValueError as e:
            return None, str(e)
