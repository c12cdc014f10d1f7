"""The per-robot action interface base class (ROSPlan's RPActionInterface, fixed for many robots).

Subclass ActionInterface, implement execute(goal) -> (ok, reason), and call run(). The node
executes a dispatched action only when the action name, the robot (key ~robot_param_key) and
every operator parameter match (rosplan_multirobot.actions.matching); otherwise it ignores the
message with a debug line saying why. Each accepted action runs in its own thread, so one robot
may run several actions at once and a long action never delays the next dispatch.

Order of messages: the at-start effects are applied to the knowledge base before ACTION_ENABLED
is published and the at-end effects before ACTION_SUCCEEDED_TO_GOAL_STATE, so a dispatcher that
reacts to the feedback always reads a knowledge base that already shows its effects.
"""
import threading
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import rospy
from diagnostic_msgs.msg import KeyValue

from rosplan_multirobot.actions.matching import GroundFact, ground_effects, match_dispatch
from rosplan_multirobot.dispatch.ledger import CANCEL_ACTION
from rosplan_multirobot.msg import ActionDispatch, ActionFeedback, KnowledgeItem
from rosplan_multirobot.srv import (
    GetDomainOperatorDetailsService,
    GetDomainPredicateDetailsService,
    KnowledgeUpdateServiceArray,
    KnowledgeUpdateServiceArrayRequest,
)


@dataclass
class ActionGoal:
    action_id: int
    plan_id: int
    name: str
    bindings: Dict[str, str]
    duration: float
    dispatch_time: float
    cancelled: threading.Event = field(default_factory=threading.Event)

    def wait(self, seconds: float) -> bool:
        """Sleep `seconds` of ROS time (sim time under use_sim_time); False if cancelled."""
        end = rospy.get_time() + seconds
        while not rospy.is_shutdown() and not self.cancelled.is_set():
            now = rospy.get_time()
            if now >= end:
                return True
            rospy.sleep(min(0.05, end - now))
        return False


@dataclass
class OperatorEffects:
    parameters: List[str]
    start_add: List[Tuple[str, List[str]]]
    start_del: List[Tuple[str, List[str]]]
    end_add: List[Tuple[str, List[str]]]
    end_del: List[Tuple[str, List[str]]]
    numeric: bool


def _formulas(items):
    return [(f.name, [kv.key for kv in f.typed_parameters]) for f in items]


class ActionInterface:
    """Base class; subclasses implement execute(goal) and may override setup()."""

    def __init__(self, pddl_action_name: Optional[str] = None, fixed_name: bool = False):
        """pddl_action_name: the default of ~pddl_action_name, or with fixed_name the name
        itself (one node serving several actions builds one interface per name)."""
        self.robot_name = rospy.get_param("~robot_name", "")
        self.pddl_action_name = (pddl_action_name if fixed_name else
                                 rospy.get_param("~pddl_action_name", pddl_action_name or ""))
        self.robot_param_key = rospy.get_param("~robot_param_key", "v")
        self.apply_effects = bool(rospy.get_param("~apply_effects", True))
        # subclasses that know better what a failure leaves behind (goto_waypoint) turn it off
        self.rollback_on_failure = bool(rospy.get_param("~rollback_on_failure", True))
        kb = rospy.get_param("~knowledge_base", "rosplan_knowledge_base").strip("/")
        self.kb = "/" + kb
        if not self.robot_name or not self.pddl_action_name:
            raise ValueError("params ~robot_name and ~pddl_action_name are required (got %r, %r)"
                             % (self.robot_name, self.pddl_action_name))
        self._lock = threading.Lock()
        self._operator: Optional[OperatorEffects] = None
        self._predicate_keys: Dict[str, List[str]] = {}
        self._running: Dict[Tuple[int, int], ActionGoal] = {}
        self._update = rospy.ServiceProxy(self.kb + "/update_array", KnowledgeUpdateServiceArray)
        self.feedback_pub = rospy.Publisher(
            rospy.get_param("~action_feedback_topic", "/kcl_rosplan/action_feedback"),
            ActionFeedback, queue_size=50)
        self.log_prefix = "%s/%s" % (self.robot_name, self.pddl_action_name)

    def run(self):
        """Subscribe the dispatch topic and spin."""
        self.start()
        rospy.spin()

    def start(self):
        """Subscribe the dispatch topic (without spinning)."""
        self.setup()
        rospy.Subscriber(rospy.get_param("~action_dispatch_topic", "/kcl_rosplan/action_dispatch"),
                         ActionDispatch, self._on_dispatch, queue_size=100)
        threading.Thread(target=self._fetch_operator, daemon=True).start()
        rospy.loginfo("%s: ready (robot key '%s', knowledge base %s)", self.log_prefix,
                      self.robot_param_key, self.kb)

    # ---------------------------------------------------------------- for subclasses
    def setup(self):
        """Connect to whatever the behaviour needs (called once before subscribing)."""

    def execute(self, goal: ActionGoal) -> Tuple[bool, str]:
        raise NotImplementedError

    # ---------------------------------------------------------------- operator details
    def _fetch_operator(self) -> Optional[OperatorEffects]:
        with self._lock:
            if self._operator is not None:
                return self._operator
        try:
            rospy.wait_for_service(self.kb + "/domain/operator_details", timeout=30.0)
            op = rospy.ServiceProxy(self.kb + "/domain/operator_details",
                                    GetDomainOperatorDetailsService)(self.pddl_action_name).op
            if not op.formula.name:
                rospy.logerr("%s: the knowledge base has no operator '%s'", self.log_prefix,
                             self.pddl_action_name)
                return None
            details = rospy.ServiceProxy(self.kb + "/domain/predicate_details",
                                         GetDomainPredicateDetailsService)
            effects = OperatorEffects(
                [kv.key for kv in op.formula.typed_parameters],
                _formulas(op.at_start_add_effects), _formulas(op.at_start_del_effects),
                _formulas(op.at_end_add_effects), _formulas(op.at_end_del_effects),
                bool(op.at_start_assign_effects or op.at_end_assign_effects))
            keys = {}
            for name, _ in (effects.start_add + effects.start_del + effects.end_add
                            + effects.end_del):
                if name not in keys:
                    keys[name] = [kv.key for kv in details(name).predicate.typed_parameters]
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logwarn("%s: cannot read operator '%s' from %s: %s", self.log_prefix,
                          self.pddl_action_name, self.kb, e)
            return None
        if effects.numeric and self.apply_effects:
            rospy.logwarn("%s: operator has numeric effects, which this interface does not apply;"
                          " run the dispatcher with apply_effects:=true and this node with "
                          "apply_effects:=false", self.log_prefix)
        with self._lock:
            self._operator = effects
            self._predicate_keys = keys
        return effects

    # ---------------------------------------------------------------- dispatch handling
    def _on_dispatch(self, msg: ActionDispatch):
        try:
            self._supersede(msg.plan_id)
            if msg.name == CANCEL_ACTION:
                self._cancel(msg)
                return
            if msg.name != self.pddl_action_name:
                rospy.logdebug("%s: ignore action %d: action '%s' is not '%s'", self.log_prefix,
                               msg.action_id, msg.name, self.pddl_action_name)
                return
            op = self._operator or self._fetch_operator()
            params = [(kv.key, kv.value) for kv in msg.parameters]
            match = match_dispatch(msg.name, params, robot_name=self.robot_name,
                                   pddl_action_name=self.pddl_action_name,
                                   operator_parameters=op.parameters if op else None,
                                   robot_param_key=self.robot_param_key)
            if not match:
                rospy.logdebug("%s: ignore action %d: %s", self.log_prefix, msg.action_id,
                               match.reason)
                return
            key = (msg.plan_id, msg.action_id)
            with self._lock:
                if key in self._running:
                    rospy.logwarn("%s: action %d of plan %d is already running; duplicate "
                                  "dispatch ignored", self.log_prefix, msg.action_id, msg.plan_id)
                    return
                goal = ActionGoal(msg.action_id, msg.plan_id, msg.name, match.bindings,
                                  float(msg.duration), float(msg.dispatch_time))
                self._running[key] = goal
            threading.Thread(target=self._run_goal, args=(goal, op), daemon=True,
                             name="%s-%d" % (self.pddl_action_name, msg.action_id)).start()
        except Exception as e:  # a bad message must never kill the node
            rospy.logerr("%s: cannot handle dispatch of action %d: %s", self.log_prefix,
                         msg.action_id, e)

    def _supersede(self, plan_id: int):
        """A dispatch of a newer plan means the old plan is over (failed, timed out, replanned):
        its actions still running here are cancelled, so a robot does not drive on for a plan
        nobody follows any more (also when the dispatcher's cancel_action was lost)."""
        with self._lock:
            old = [g for (plan, _), g in self._running.items()
                   if plan < plan_id and not g.cancelled.is_set()]
        for g in old:
            rospy.logwarn("%s: action %d of plan %d cancelled: plan %d is being dispatched",
                          self.log_prefix, g.action_id, g.plan_id, plan_id)
            g.cancelled.set()

    def _cancel(self, msg: ActionDispatch):
        with self._lock:
            goals = [g for (plan, aid), g in self._running.items()
                     if aid == msg.action_id and (msg.plan_id in (0, plan))]
        for g in goals:
            rospy.loginfo("%s: action %d cancelled", self.log_prefix, g.action_id)
            g.cancelled.set()

    def _run_goal(self, goal: ActionGoal, op: Optional[OperatorEffects]):
        rospy.loginfo("%s: action %d accepted (%s)", self.log_prefix, goal.action_id,
                      " ".join("%s=%s" % kv for kv in sorted(goal.bindings.items())))
        try:
            if self.apply_effects:
                if op is None:
                    self._feedback(goal, ActionFeedback.ACTION_FAILED,
                                   "operator details unavailable from %s" % self.kb)
                    return
                self._apply(goal, op.start_add, op.start_del, "at-start")
            self._feedback(goal, ActionFeedback.ACTION_ENABLED)
            try:
                ok, reason = self.execute(goal)
            except Exception as e:
                ok, reason = False, "behaviour raised %s: %s" % (type(e).__name__, e)
            if ok and goal.cancelled.is_set():
                ok, reason = False, "cancelled"
            if ok:
                if self.apply_effects:
                    self._apply(goal, op.end_add, op.end_del, "at-end")
                self._feedback(goal, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE)
                rospy.loginfo("%s: action %d succeeded", self.log_prefix, goal.action_id)
            else:
                if self.apply_effects and self.rollback_on_failure:
                    # the behaviour did not happen: undo its at-start effects, so the
                    # knowledge base the replan reads is the world's (a failed unstack must
                    # leave r1 free and the box on the stack)
                    self._apply(goal, op.start_del, op.start_add, "rollback of the at-start")
                self._feedback(goal, ActionFeedback.ACTION_FAILED, reason)
                rospy.logwarn("%s: action %d failed: %s", self.log_prefix, goal.action_id, reason)
        except rospy.ROSException as e:
            rospy.logwarn("%s: action %d ended by shutdown: %s", self.log_prefix, goal.action_id, e)
        except Exception as e:  # never leave the dispatcher without an answer
            rospy.logerr("%s: action %d: %s: %s", self.log_prefix, goal.action_id,
                         type(e).__name__, e)
            self._feedback(goal, ActionFeedback.ACTION_FAILED, "internal error: %s" % e)
        finally:
            with self._lock:
                self._running.pop((goal.plan_id, goal.action_id), None)

    def _apply(self, goal, adds, dels, when):
        self.apply_facts(ground_effects(adds, dels, goal.bindings, self._predicate_keys), goal,
                         when)

    @property
    def operator(self) -> Optional[OperatorEffects]:
        return self._operator

    @property
    def predicate_keys(self) -> Dict[str, List[str]]:
        return dict(self._predicate_keys)

    def apply_facts(self, facts, goal, when) -> bool:
        """Send ground facts to the knowledge base; False (and an error line) if refused."""
        if not facts:
            return True
        req = KnowledgeUpdateServiceArrayRequest()
        # uint8[] is bytes in rospy: build the list, then assign
        req.update_type = [req.ADD_KNOWLEDGE if f.add else req.REMOVE_KNOWLEDGE for f in facts]
        req.knowledge = [fact_item(f) for f in facts]
        try:
            if not self._update(req).success:
                rospy.logerr("%s: knowledge base refused the %s effects of action %d",
                             self.log_prefix, when, goal.action_id)
                return False
        except rospy.ServiceException as e:
            rospy.logerr("%s: cannot apply the %s effects of action %d: %s", self.log_prefix,
                         when, goal.action_id, e)
            return False
        return True

    def _feedback(self, goal, status, reason=""):
        info = [KeyValue("action_name", goal.name), KeyValue("robot", self.robot_name)]
        if reason:
            info.append(KeyValue("reason", reason))
        self.feedback_pub.publish(ActionFeedback(action_id=goal.action_id, plan_id=goal.plan_id,
                                                 status=status, information=info))


def fact_item(fact: GroundFact) -> KnowledgeItem:
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=fact.predicate,
                         values=[KeyValue(k, v) for k, v in fact.values])


def run_interface(cls, node_name: str):
    """Entry point for scripts/: init the node, build the interface, spin; config errors are
    fatal with a clear message, everything later is logged and survived."""
    rospy.init_node(node_name)
    try:
        node = cls()
    except (ValueError, KeyError) as e:
        rospy.logfatal("%s: %s", node_name, e)
        raise SystemExit(1) from e
    node.run()
