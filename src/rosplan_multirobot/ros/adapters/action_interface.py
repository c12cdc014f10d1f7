"""The per-robot action interface base class (ROSPlan's RPActionInterface, fixed for many robots).

Subclass ActionInterface, implement execute(goal) -> (ok, reason), and call run() (a node's
main(): rospy.init_node, then serve(cls, name)). The rules —
which dispatches are this node's, superseding, cancelling, condition checks, effects and their
exact rollback — are the pure ActionLifecycle's (rosplan_multirobot.actions.lifecycle), the same
the offline executor uses; this class translates messages and knowledge-base calls.

- A dispatch is this node's when the action name is ~pddl_action_name and the robot parameter
  (key ~robot_param_key) names ~robot_name. One addressed here but missing an operator
  parameter is answered ACTION_FAILED with the reason. For every dispatch of its action name
  that it does not take, the node publishes an ActionRefusal (beside the dispatch topic, on
  <namespace>/action_refusals) saying why, for the dispatcher's diagnosis (in a fleet host the
  host routes dispatches to their robot's interfaces and answers the others once).
- Each accepted action runs in its own thread, so one robot may run several actions at once.
- Before ACTION_ENABLED the at-start and over-all conditions are checked against the knowledge
  base (ACTION_PRECONDITION_FALSE when one is false) and, when this node owns the effects, the
  at-start effects are applied; before ACTION_SUCCEEDED_TO_GOAL_STATE the at-end and over-all
  conditions are checked and the at-end effects applied, so a dispatcher reacting to the
  feedback reads a knowledge base that already shows them. A failure undoes exactly what the
  at-start effects changed.
- Effects have one owner: ~apply_effects defaults to the opposite of the dispatcher's
  (~dispatcher's apply_effects parameter); both set true is refused at start-up.
- Topic parameters resolve as upstream: a relative name is in this node's private namespace.
"""
import threading
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

from rosplan_multirobot.actions.feedback import Feedback
from rosplan_multirobot.actions.lifecycle import (
    CANCEL_ACTION,
    ActionLifecycle,
    Dispatch,
    Goal,
    KnowledgeStore,
    OperatorModel,
    Verdict,
)
from rosplan_multirobot.actions.matching import GroundFact
from rosplan_multirobot.actions.routing import Addressee
from rosplan_multirobot.knowledge import Update
from rosplan_multirobot.knowledge.base import KnowledgeKind, UpdateOp
from rosplan_multirobot.msg import ActionRefusal
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.ros.adapters.kb_client import (
    KnowledgeBaseClient,
    KnowledgeBaseError,
    KnowledgeBaseRefused,
)
from rosplan_multirobot.ros.adapters.latched_replay import LatchedReplayFilter
from rosplan_multirobot.ros.adapters.node_context import NodeContext
from rosplan_multirobot.ros.adapters.topics import absolute_name, sibling
from rosplan_multirobot.ros.convert.knowledge_msgs import OperatorEffects

DEFAULT_DISPATCH_TOPIC = "/kcl_rosplan/action_dispatch"
DEFAULT_FEEDBACK_TOPIC = "/kcl_rosplan/action_feedback"
REFUSALS = "action_refusals"


@dataclass
class ActionGoal(Goal):
    """An accepted action, as execute() gets it."""

    def wait(self, seconds: float) -> bool:
        """Sleep `seconds` of ROS time (sim time under use_sim_time); False if cancelled."""
        end = rospy.get_time() + seconds
        while not rospy.is_shutdown() and not self.cancelled.is_set():
            now = rospy.get_time()
            if now >= end:
                return True
            rospy.sleep(min(0.05, end - now))
        return False


def operator_model(op: OperatorEffects, bindings: Mapping[str, str]) -> OperatorModel:
    """The lifecycle's model of an operator ground with a dispatch's bindings."""
    conditions, effects = op.ground(bindings)
    return OperatorModel(conditions, effects)


class ActionInterface:
    """Base class; subclasses implement execute(goal) and may override setup()."""

    # set when the dispatch topic is subscribed (start)
    _replays: Optional[LatchedReplayFilter] = None

    def __init__(self, pddl_action_name: Optional[str] = None, fixed_name: bool = False,
                 node: Optional[NodeContext] = None) -> None:
        """pddl_action_name: the default of ~pddl_action_name, or with fixed_name the name
        itself (one node serving several actions builds one interface per name). node: the
        per-robot node whose `~` parameters and relative names this interface uses (default:
        this process's node; the fleet host passes each robot's)."""
        self.node = node if node is not None else NodeContext.of_this_process()
        self.robot_name = self.node.get_param("robot_name", "")
        action_name = (pddl_action_name if fixed_name else
                       self.node.get_param("pddl_action_name", pddl_action_name or ""))
        self.robot_param_key = self.node.get_param("robot_param_key", DEFAULT_VOCABULARY.robot_key)
        if not self.robot_name or not action_name:
            raise ValueError("params ~robot_name and ~pddl_action_name are required (got %r, %r)"
                             % (self.robot_name, action_name))
        self.pddl_action_name: str = action_name
        self.kb = absolute_name(self.node.get_param("knowledge_base", "rosplan_knowledge_base"))
        self.dispatcher = absolute_name(self.node.get_param("dispatcher", "rosplan_plan_dispatcher"))
        self.apply_effects = self._effects_owner()
        self.log_prefix = "%s/%s" % (self.robot_name, self.pddl_action_name)
        self._lock = threading.Lock()
        self._operator: Optional[OperatorEffects] = None
        self._predicate_keys: Dict[str, List[str]] = {}
        self.kb_client = KnowledgeBaseClient(self.kb, timeout=float(self.node.get_param("kb_timeout", 10.0)))
        # facts keyed by the predicates' parameter names, read with the operator
        self.store = KnowledgeStore(self.kb_client, lambda name: self._predicate_keys.get(name, ()))
        self.lifecycle = ActionLifecycle(
            self.store, robot_name=self.robot_name, action_names=[self.pddl_action_name],
            robot_param_key=self.robot_param_key, owns_effects=self.apply_effects,
            check_conditions=bool(self.node.get_param("check_conditions", True)),
            rollback_on_failure=bool(self.node.get_param("rollback_on_failure", True)),
            goal_factory=ActionGoal)
        self.dispatch_topic = self.node.private_name("action_dispatch_topic", DEFAULT_DISPATCH_TOPIC)
        self.feedback_pub = rospy.Publisher(
            self.node.private_name("action_feedback_topic", DEFAULT_FEEDBACK_TOPIC), ActionFeedback,
            queue_size=50)
        self.refusal_pub = rospy.Publisher(
            self.node.private_name("action_refusal_topic", sibling(self.dispatch_topic, REFUSALS)),
            ActionRefusal, queue_size=50)

    def _effects_owner(self) -> bool:
        """Whether this node writes the effects: ~apply_effects, by default the opposite of the
        dispatcher's; ValueError when both would."""
        dispatcher_applies = bool(self.node.params.get(self.dispatcher + "/apply_effects", False))
        if not self.node.has_param("apply_effects"):
            return not dispatcher_applies
        mine = bool(self.node.get_param("apply_effects"))
        if mine and dispatcher_applies:
            raise ValueError("both this interface (~apply_effects true) and the dispatcher %s "
                             "(apply_effects true) would write the effects: set one of them "
                             "false" % self.dispatcher)
        return mine

    @property
    def rollback_on_failure(self) -> bool:
        """Undo the at-start effects of a failed action (subclasses that know better what a
        failure leaves behind, goto_waypoint, turn it off)."""
        return self.lifecycle.rollback_on_failure

    @rollback_on_failure.setter
    def rollback_on_failure(self, value: bool) -> None:
        self.lifecycle.rollback_on_failure = bool(value)

    def run(self) -> None:
        """Subscribe the dispatch topic and spin."""
        self.start()
        rospy.spin()

    def start(self, subscribe: bool = True) -> None:
        """Subscribe the dispatch topic (without spinning). subscribe False: the caller hands
        this interface the dispatches addressed to it (handle_dispatch), latched replays
        already dropped (the fleet host's routes)."""
        self.setup()
        self._replays = LatchedReplayFilter() if subscribe else None
        if subscribe:
            rospy.Subscriber(self.dispatch_topic, ActionDispatch, self._on_dispatch, queue_size=100)
        threading.Thread(target=self._fetch_operator, daemon=True).start()
        rospy.loginfo("%s: ready on %s (robot key '%s', knowledge base %s, effects %s)",
                      self.log_prefix, self.dispatch_topic, self.robot_param_key, self.kb,
                      "applied here" if self.apply_effects else "left to the dispatcher")

    # ---------------------------------------------------------------- for subclasses
    def setup(self) -> None:
        """Connect to whatever the behaviour needs (called once before subscribing)."""

    def execute(self, goal: ActionGoal) -> Tuple[bool, str]:
        raise NotImplementedError

    @property
    def operator(self) -> Optional[OperatorEffects]:
        return self._operator

    @property
    def predicate_keys(self) -> Dict[str, List[str]]:
        return dict(self._predicate_keys)

    def apply_facts(self, facts: Sequence[GroundFact], goal: Goal, when: str) -> bool:
        """Send ground facts to the knowledge base; False (and an error line) if refused."""
        if not facts:
            return True
        updates = [Update(op=UpdateOp.ADD_KNOWLEDGE if f.add else UpdateOp.REMOVE_KNOWLEDGE,
                          kind=KnowledgeKind.FACT, name=f.predicate, values=list(f.values)) for f in facts]
        try:
            self.kb_client.apply_all(updates)
        except KnowledgeBaseRefused:
            rospy.logerr("%s: knowledge base refused the %s effects of action %d",
                         self.log_prefix, when, goal.action_id)
            return False
        except KnowledgeBaseError as e:
            rospy.logerr("%s: cannot apply the %s effects of action %d: %s", self.log_prefix,
                         when, goal.action_id, e)
            return False
        return True

    # ---------------------------------------------------------------- operator details
    def _fetch_operator(self) -> Optional[OperatorEffects]:
        with self._lock:
            if self._operator is not None:
                return self._operator
        try:
            self.kb_client.wait_for("domain/operator_details", 30.0)
            effects = self.kb_client.operator(self.pddl_action_name)
            if effects is None:
                rospy.logerr("%s: the knowledge base has no operator '%s'", self.log_prefix,
                             self.pddl_action_name)
                return None
            keys = {name: self.kb_client.predicate_parameters(name) for name in effects.predicates()}
        except KnowledgeBaseError as e:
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
    @property
    def addressee(self) -> Addressee:
        """What dispatches this interface takes: its action name and robot."""
        return Addressee(self.pddl_action_name, self.robot_param_key, self.robot_name)

    def handle_dispatch(self, msg: ActionDispatch) -> None:
        """One dispatch or cancel, as the subscription would deliver it."""
        self._on_dispatch(msg)

    def _on_dispatch(self, msg: ActionDispatch) -> None:
        if self._replays is not None and self._replays.is_replay(msg):
            rospy.logwarn("%s: action %d of plan %d ignored: the dispatch topic's latched last "
                          "message, sent before this node subscribed", self.log_prefix, msg.action_id, msg.plan_id)
            return
        try:
            if msg.name == CANCEL_ACTION:
                for g in self.lifecycle.on_cancel(msg.plan_id, msg.action_id):
                    rospy.loginfo("%s: action %d of plan %d cancelled", self.log_prefix,
                                  g.action_id, g.plan_id)
                return
            if msg.name != self.pddl_action_name:
                return
            op = self._operator or self._fetch_operator()
            dispatch = Dispatch(msg.plan_id, msg.action_id, msg.name,
                                tuple((kv.key, kv.value) for kv in msg.parameters),
                                float(msg.duration), float(msg.dispatch_time))
            decision = self.lifecycle.on_dispatch(dispatch, op.parameters if op else None)
            for g in decision.superseded:
                rospy.logwarn("%s: action %d of plan %d cancelled: plan %d is being dispatched",
                              self.log_prefix, g.action_id, g.plan_id, msg.plan_id)
            if decision.verdict != Verdict.ACCEPTED:
                self._refuse(msg, decision)
                return
            threading.Thread(target=self._run_goal, args=(decision.goal, op), daemon=True,
                             name="%s-%d" % (self.pddl_action_name, msg.action_id)).start()
        except Exception as e:  # a bad message must never kill the node
            rospy.logerr("%s: cannot handle dispatch of action %d: %s", self.log_prefix,
                         msg.action_id, e)

    def _refuse(self, msg: ActionDispatch, decision: Any) -> None:
        self.refusal_pub.publish(ActionRefusal(
            plan_id=msg.plan_id, action_id=msg.action_id, action_name=msg.name,
            interface=rospy.get_name(), robot=self.robot_name, verdict=decision.verdict.value,
            reason=decision.reason))
        if decision.answer is not None:
            rospy.logwarn("%s: action %d of plan %d refused: %s", self.log_prefix, msg.action_id,
                          msg.plan_id, decision.reason)
            self._feedback(msg.plan_id, msg.action_id, decision.answer, decision.reason)
        elif decision.verdict == Verdict.DUPLICATE:
            rospy.logwarn("%s: duplicate dispatch ignored: %s", self.log_prefix, decision.reason)
        else:
            rospy.logdebug("%s: ignore action %d: %s", self.log_prefix, msg.action_id,
                           decision.reason)

    def _run_goal(self, goal: ActionGoal, op: Optional[OperatorEffects]) -> None:
        rospy.loginfo("%s: action %d accepted (%s)", self.log_prefix, goal.action_id,
                      " ".join("%s=%s" % kv for kv in sorted(goal.bindings.items())))
        model = operator_model(op, goal.bindings) if op is not None else None
        try:
            outcome = self.lifecycle.start(goal, model)
            if outcome.status != Feedback.ENABLED:
                rospy.logwarn("%s: action %d not started: %s", self.log_prefix, goal.action_id,
                              outcome.reason)
                self._feedback(goal.plan_id, goal.action_id, outcome.status, outcome.reason)
                return
            self._feedback(goal.plan_id, goal.action_id, Feedback.ENABLED)
            try:
                ok, reason = self.execute(goal)
            except Exception as e:
                ok, reason = False, "behaviour raised %s: %s" % (type(e).__name__, e)
            outcome = self.lifecycle.finish(goal, model, ok, reason)
            self._feedback(goal.plan_id, goal.action_id, outcome.status, outcome.reason)
            if outcome.status == Feedback.SUCCEEDED:
                rospy.loginfo("%s: action %d succeeded", self.log_prefix, goal.action_id)
            else:
                rospy.logwarn("%s: action %d failed: %s", self.log_prefix, goal.action_id,
                              outcome.reason)
        except rospy.ROSException as e:
            rospy.logwarn("%s: action %d ended by shutdown: %s", self.log_prefix, goal.action_id, e)
        except Exception as e:  # never leave the dispatcher without an answer
            rospy.logerr("%s: action %d: %s: %s", self.log_prefix, goal.action_id,
                         type(e).__name__, e)
            self._feedback(goal.plan_id, goal.action_id, Feedback.FAILED, "internal error: %s" % e)
        finally:
            self.lifecycle.forget(goal)

    def _feedback(self, plan_id: int, action_id: int, status: Feedback, reason: str = "") -> None:
        info = [KeyValue("action_name", self.pddl_action_name), KeyValue("robot", self.robot_name),
                KeyValue("interface", rospy.get_name()),
                KeyValue("effects", "applied by this interface" if self.apply_effects
                         else "left to the dispatcher")]
        if reason:
            info.append(KeyValue("reason", reason))
        self.feedback_pub.publish(ActionFeedback(action_id=action_id, plan_id=plan_id,
                                                 status=int(status), information=info))


def serve(cls: Callable[[], "ActionInterface"], node_name: str) -> None:
    """What an interface node's main() does once it has called rospy.init_node(node_name):
    build the interface and spin; configuration errors are fatal with a clear message,
    everything later is logged and survived."""
    try:
        node = cls()
    except (ValueError, KeyError) as e:
        rospy.logfatal("%s: %s", node_name, e)
        raise SystemExit(1) from e
    node.run()
