"""Node upstream_simulated_action: ROSPlan's simulatedAction (RPSimulatedActionInterface), run by
rosplan_planning_system's `simulatedAction` type and includes/simulated_action.launch.

As upstream's: one node per ~pddl_action_name, serving every dispatch of that name whatever robot
it names (upstream does not filter by robot: this project's robots use simulated_action_interface,
which does); ENABLED, the at-start effects, a wait of ~action_duration seconds (negative: the
planned duration) drawn around it with ~action_duration_stddev, then with probability
~action_probability the at-end effects and SUCCEEDED_TO_GOAL_STATE, else FAILED. The effects go to
~knowledge_base's update_array, keyed by the predicates' parameter names.

Better than upstream's: actions of one node run concurrently (upstream's serves one at a time),
feedback echoes the dispatch's plan_id (upstream's C++ base leaves it 0), a dispatch missing a
parameter is dropped with a warning naming it (upstream drops it silently), and every knowledge
base call has a deadline (~kb_timeout).
"""
import random
import threading
from typing import Dict, List, Mapping, Optional, Sequence

import rospy
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

from rosplan_multirobot.knowledge import Update
from rosplan_multirobot.knowledge.base import KnowledgeKind, UpdateOp
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, KnowledgeBaseError
from rosplan_multirobot.ros.adapters.latched_replay import LatchedReplayFilter
from rosplan_multirobot.ros.adapters.topics import absolute_name, private_name
from rosplan_multirobot.ros.convert.knowledge_msgs import Formula, OperatorEffects

DISPATCH_TOPIC = "/rosplan_plan_dispatcher/action_dispatch"     # simulated_action.launch's defaults
FEEDBACK_TOPIC = "/rosplan_plan_dispatcher/action_feedback"


def simulated_duration(planned: float, fixed: float, stddev: float, rng: random.Random) -> float:
    """Upstream's wait: `fixed` seconds when >= 0, else the planned duration; with stddev > 0
    drawn from a normal distribution around it, never below 0."""
    duration = fixed if fixed >= 0 else planned
    if stddev > 0:
        duration = rng.gauss(duration, stddev)
    return max(0.0, duration)


def effect_updates(adds: Sequence[Formula], dels: Sequence[Formula], bound: Mapping[str, str],
                   keys: Mapping[str, List[str]]) -> List[Update]:
    """The knowledge base updates for an operator's effects with its parameters bound: each
    predicate argument is the dispatch's value of the operator parameter it names (a constant
    when it names none), keyed by the predicate's own parameter name."""
    out = []
    for formulas, op in ((adds, UpdateOp.ADD_KNOWLEDGE), (dels, UpdateOp.REMOVE_KNOWLEDGE)):
        for predicate, args in formulas:
            names = keys.get(predicate) or []
            if len(names) != len(args):     # unknown to the knowledge base: its values go by position
                names = list(args)
            out.append(Update(op, KnowledgeKind.FACT, predicate,
                              [(k, bound.get(a, a)) for k, a in zip(names, args, strict=True)]))
    return out


class UpstreamSimulatedAction:
    def __init__(self) -> None:
        self.name = str(rospy.get_param("~pddl_action_name", "")).strip()
        if not self.name:
            raise ValueError("~pddl_action_name is required (the PDDL operator this node simulates)")
        self.fixed = float(rospy.get_param("~action_duration", -1.0))
        self.stddev = float(rospy.get_param("~action_duration_stddev", 0.0))
        self.probability = float(rospy.get_param("~action_probability", 1.0))
        self.rng = random.Random()
        self.rng_lock = threading.Lock()
        kb = absolute_name(rospy.get_param("~knowledge_base", "rosplan_knowledge_base"))
        self.kb = KnowledgeBaseClient(kb, timeout=float(rospy.get_param("~kb_timeout", 10.0)), wait=True)
        operator: Optional[OperatorEffects] = self.kb.operator(self.name)
        if operator is None:
            raise ValueError("the domain of %s has no operator %s (~pddl_action_name)" % (kb, self.name))
        self.operator = operator
        self.keys: Dict[str, List[str]] = {p: self.kb.predicate_parameters(p) for p in operator.predicates()}
        # latched as upstream's RPActionInterface's (its PlanDispatchTests count one feedback
        # per interface after the plan ended)
        self.feedback_pub = rospy.Publisher(private_name("action_feedback_topic", FEEDBACK_TOPIC),
                                            ActionFeedback, queue_size=100, latch=True)
        self.replays = LatchedReplayFilter()
        rospy.Subscriber(private_name("action_dispatch_topic", DISPATCH_TOPIC), ActionDispatch,
                         self.on_dispatch, queue_size=100)
        rospy.loginfo("simulatedAction %s: ready (duration %s, probability %g)", self.name,
                      "planned" if self.fixed < 0 else "%gs" % self.fixed, self.probability)

    def on_dispatch(self, msg: ActionDispatch) -> None:
        if msg.name != self.name:
            return
        if self.replays.is_replay(msg):     # a late start must not run the last dispatch again
            rospy.logwarn("simulatedAction %s: action %d of plan %d ignored: the dispatch topic's latched "
                          "last message, sent before this node subscribed", self.name, msg.action_id, msg.plan_id)
            return
        bound = {kv.key: kv.value for kv in msg.parameters}
        missing = [p for p in self.operator.parameters if p not in bound]
        if missing:
            rospy.logwarn("simulatedAction %s: dispatch %d lacks parameter%s %s: dropped, as upstream does",
                          self.name, msg.action_id, "" if len(missing) == 1 else "s", ", ".join(missing))
            return
        threading.Thread(target=self.run, args=(msg, bound), daemon=True).start()

    def feedback(self, msg: ActionDispatch, status: int, why: str = "") -> None:
        info = [KeyValue("reason", why)] if why else []
        self.feedback_pub.publish(ActionFeedback(action_id=msg.action_id, plan_id=msg.plan_id,
                                                 status=status, information=info))

    def run(self, msg: ActionDispatch, bound: Dict[str, str]) -> None:
        op = self.operator
        self.feedback(msg, ActionFeedback.ACTION_ENABLED)
        with self.rng_lock:
            duration = simulated_duration(msg.duration, self.fixed, self.stddev, self.rng)
            succeeds = self.rng.random() < self.probability
        try:
            self.kb.apply_all(effect_updates(op.start_add, op.start_del, bound, self.keys))
            if duration > 0:
                rospy.sleep(duration)
            if not succeeds:
                self.feedback(msg, ActionFeedback.ACTION_FAILED, "simulated failure (~action_probability)")
                return
            self.kb.apply_all(effect_updates(op.end_add, op.end_del, bound, self.keys))
        except (KnowledgeBaseError, ValueError) as e:
            self.feedback(msg, ActionFeedback.ACTION_FAILED, str(e))
            return
        except rospy.ROSInterruptException:
            return
        self.feedback(msg, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE)


def main() -> None:
    # anonymous as upstream's: several simulated actions may share a launch file's default name
    rospy.init_node("rosplan_simulated_action", anonymous=True)
    try:
        UpstreamSimulatedAction()
    except (ValueError, KnowledgeBaseError) as e:
        rospy.logfatal("simulatedAction: %s", e)
        raise SystemExit(1) from e
    rospy.spin()
