"""ROS glue of the plan dispatcher: messages in and out, the core (dispatch/) decides.

Node `rosplan_plan_dispatcher`, as ROSPlan master's: service ~dispatch_plan (DispatchService,
returns when the plan has finished), actionlib server ~dispatch_plan_action (NonBlockingDispatch:
its feedback relays every ActionFeedback, a cancel cancels the dispatch), ~cancel_dispatch
(std_srvs/Empty), the DOT graph of the plan in progress on ~plan_graph (std_msgs/String, latched:
ROSPlan's rqt plan viewer). Plus ~dispatch_report (DispatchReport): why the last plan ended, and
~projection / ~splice_plan: a new plan spliced into the running one (ros/adapters/dispatch_splice.py).

It publishes ActionDispatch (and, for every action it cancels, a "cancel_action" ActionDispatch
with that plan_id and action_id, as upstream does), listens to ActionFeedback (plan_id 0, as
upstream's interfaces send it, counts for the running plan) and to the interfaces'
ActionRefusals, keeps the latest CompletePlan and EsterelPlan of the parsing interface, and reads
the knowledge base through its state services. Topic parameters resolve as upstream's (a
relative name is private).

The dispatch loop ticks every 1/~rate seconds of ROS time and at least every 0.5 wall seconds:
a dead simulator stops /clock, and its death must still be seen. Who is watched and why a plan
is not dispatched: ros/adapters/dispatch_monitor.py; the plan's intake and the core built for
it: ros/adapters/plan_intake.py; the effects it writes with ~apply_effects: dispatch/effects.py.
"""
import threading
import time
from typing import Any, Callable, Tuple

import actionlib
import rospy
from rosplan_dispatch_msgs.msg import (
    ActionFeedback,
    CompletePlan,
    EsterelPlan,
    NonBlockingDispatchAction,
    NonBlockingDispatchFeedback,
    NonBlockingDispatchResult,
)
from rosplan_dispatch_msgs.srv import DispatchService, DispatchServiceResponse
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.actions.lifecycle import KnowledgeStore
from rosplan_multirobot.dispatch import SUCCEEDED, FailureKind, PlanDispatcher, PlanItem, PlanOutcome
from rosplan_multirobot.dispatch.effects import DispatcherEffects
from rosplan_multirobot.dispatch.latency import NextDispatchLatency
from rosplan_multirobot.msg import ActionRefusal
from rosplan_multirobot.ros.adapters.clock import RosLog, bounded_sleep
from rosplan_multirobot.ros.adapters.dispatch_monitor import DispatchMonitor
from rosplan_multirobot.ros.adapters.dispatch_output import DispatchOutput
from rosplan_multirobot.ros.adapters.dispatch_report import ended_report, refused_report, running_report
from rosplan_multirobot.ros.adapters.dispatch_splice import SpliceServices
from rosplan_multirobot.ros.adapters.dispatcher_params import read_dispatcher_params
from rosplan_multirobot.ros.adapters.kb_cache import CachedKnowledgeBase
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, PersistentProxy
from rosplan_multirobot.ros.adapters.plan_intake import PlanIntake
from rosplan_multirobot.srv import DispatchReport, DispatchReportResponse

EFFECTS_APPLIED_HERE = "applied by this interface"
# the dispatch loop runs at least this often in wall seconds, whatever the ROS clock does
LOOP_WALL_BOUND = 0.5


class DispatcherNode:
    def __init__(self) -> None:
        self.params = p = read_dispatcher_params()
        self.lock = threading.RLock()
        self.busy = threading.Lock()        # one dispatch at a time (service or action)
        self.core: Any = None
        self.report = DispatchReportResponse()
        self.latency = NextDispatchLatency([])    # the running plan's, logged at its end
        # persistent connections: the state is read again after every feedback
        self.kb_client = KnowledgeBaseClient(p.kb, timeout=min(p.kb_timeout, 5.0), proxy_factory=PersistentProxy)
        self.knowledge = CachedKnowledgeBase(self.kb_client, write_timeout=p.kb_timeout)
        self.intake = PlanIntake(p, self.lock)
        self.effects = DispatcherEffects(KnowledgeStore(self.knowledge, self.intake.parameter_names),
                                         p.apply_effects, RosLog())
        self.output = DispatchOutput(p.dispatch_topic, p.robot_key, lambda: self.intake.domain,
                                     p.latch_action_dispatch)
        self.monitor = DispatchMonitor(p, self.output.parameters_text)
        rospy.Subscriber(p.feedback_topic, ActionFeedback, self.on_feedback, queue_size=100)
        rospy.Subscriber(p.refusal_topic, ActionRefusal, self.on_refusal, queue_size=200)
        if p.plan_topic_type == "esterel":
            rospy.Subscriber(p.plan_topic, EsterelPlan, self.intake.on_esterel_plan)
        else:
            rospy.Subscriber(p.plan_topic, CompletePlan, self.intake.on_plan)
            rospy.Subscriber(p.esterel_plan_topic, EsterelPlan, self.intake.on_graph)
        rospy.Service("~dispatch_plan", DispatchService, self.dispatch_plan)
        rospy.Service("~cancel_dispatch", Empty, self.cancel_dispatch)
        rospy.Service("~dispatch_report", DispatchReport, lambda _req: self.current_report())
        self.splice = SpliceServices(self)     # ~projection, ~splice_plan
        self.action_server = actionlib.SimpleActionServer(
            rospy.get_name() + "/dispatch_plan_action", NonBlockingDispatchAction,
            execute_cb=self.dispatch_action, auto_start=False)
        self.action_server.start()
        rospy.loginfo("rosplan_plan_dispatcher: mode %s, knowledge base %s, apply_effects %s, "
                      "action timeout %s, dispatching on %s", p.mode, p.kb, p.apply_effects,
                      "off" if p.timeout_factor is None else "x%g" % p.timeout_factor, p.dispatch_topic)

    # ------------------------------------------------------------ callbacks
    def on_refusal(self, msg: Any) -> None:
        with self.lock:
            self.monitor.on_refusal(msg)

    def on_feedback(self, msg: Any) -> None:
        arrived = time.monotonic()    # before the lock: the wait for it counts as latency
        with self.lock:
            core = self.core
            sender = (getattr(msg, "_connection_header", None) or {}).get("callerid")
            code = fb.status_code(msg.status)
            if self.monitor.refused_feedback(core, msg, code, sender):
                return
            info = {kv.key: kv.value for kv in msg.information}
            if self.params.apply_effects and info.get("effects") == EFFECTS_APPLIED_HERE:
                core.abort(FailureKind.CONFIGURATION,
                           "both this dispatcher (~apply_effects) and the interface %s write the "
                           "effects: set one of them false" % info.get("interface", "?"))
                return
            self.monitor.accept(core, msg, code, sender, info)
            self.knowledge.invalidate()
            self.effects.on_feedback(core, msg.plan_id, msg.action_id, code)
            self.knowledge.invalidate()
            if code == fb.SUCCEEDED and msg.plan_id in (0, core.plan_id):
                self.latency.success(msg.action_id, arrived)
            core.feedback(msg.action_id, msg.status, plan_id=msg.plan_id, reason=info.get("reason", ""))
            self.output.dot(self.core)
            if self.action_server.is_active():
                self.action_server.publish_feedback(NonBlockingDispatchFeedback(feedback=msg))

    def publish(self, item: PlanItem, plan_id: int) -> None:
        self.monitor.dispatched_at[item.action_id] = time.monotonic()
        self.output.dispatch(item, plan_id)
        self.latency.dispatch(item.action_id, time.monotonic())

    def cancel_dispatch(self, _req: Any) -> Any:
        with self.lock:
            if self.core is not None:
                self.core.cancel()
        return EmptyResponse()

    def current_report(self) -> Any:
        with self.lock:
            self.report.lost_robots = list(self.monitor.lost_robots)
            return self.report

    # ------------------------------------------------------------ dispatch_plan
    def dispatch_plan(self, _req: Any) -> Any:
        success, goal = self.run_dispatch()
        return DispatchServiceResponse(success, goal)

    def dispatch_action(self, _goal: Any) -> None:
        success, goal = self.run_dispatch(preempted=self.action_server.is_preempt_requested)
        result = NonBlockingDispatchResult(success=success, goal_achieved=goal)
        # a goal cancelled by its client or by ~cancel_dispatch ends PREEMPTED, as upstream's
        if self.action_server.is_preempt_requested() or self.report.outcome == PlanOutcome.CANCELLED.value:
            self.action_server.set_preempted(result, "the dispatch was cancelled")
        else:
            self.action_server.set_succeeded(result)

    def run_dispatch(self, preempted: Callable[[], bool] = lambda: False) -> Tuple[bool, bool]:
        if not self.busy.acquire(blocking=False):
            rospy.logwarn("dispatch_plan: a plan is already being dispatched")
            return False, False
        try:
            return self._dispatch_plan(preempted)
        except Exception as e:   # a service answers, the node stays up
            rospy.logerr("dispatch_plan failed unexpectedly: %s", e)
            with self.lock:
                if self.core is not None:
                    self.core.cancel()
                self.report.reason = "internal error: %s" % e
            return False, False
        finally:
            self.busy.release()

    def refuse(self, why: str, kind: FailureKind, plan_id: int = 0) -> Tuple[bool, bool]:
        self.report = refused_report(why, kind, plan_id)
        return False, False

    def _dispatch_plan(self, preempted: Callable[[], bool]) -> Tuple[bool, bool]:
        self.intake.wait_for_new_plan()
        last_parsed = self.intake.last_parsed_plan_id()
        with self.lock:
            core, why = self.intake.build_core(self.knowledge, last_parsed, self.publish,
                                               self.output.cancel, lambda i: self.monitor.unaccepted(self.core, i))
            self.monitor.new_plan()
            if core is None:
                return self.refuse(why, FailureKind.CONFIGURATION)
            gone = self.monitor.dead_required_nodes()
            if gone:   # nothing is dispatched: no robot starts a plan that would be aborted at once
                return self.refuse("; ".join("required node %s is dead: %s" % kv for kv in gone),
                                   FailureKind.NODE_LOST, core.plan_id)
        # before anything is dispatched: an action no live interface serves would wait out its
        # timeout (every interface answering "other robot"), plan after plan
        why = self.monitor.missing_interfaces(core)
        with self.lock:
            if why:
                return self.refuse(why, FailureKind.CONFIGURATION, core.plan_id)
            # what arrived for the previous plan while the master was asked is not this plan's
            self.monitor.new_plan()
            self.core = core
            self.report = running_report(core.plan_id)
            self.intake.last_dispatched_seq = self.intake.plan_seq
            self.effects.new_plan()
            self.latency = NextDispatchLatency(core.items)
            self.step(core.start)
        self.run_loop(core, preempted)
        with self.lock:
            return self.finish(core)

    def run_loop(self, core: PlanDispatcher, preempted: Callable[[], bool]) -> None:
        period = 1.0 / self.params.rate
        while not rospy.is_shutdown():
            with self.lock:
                if core.finished:
                    break
                if preempted():
                    core.cancel()
                    break
                self.step(core.tick)
                if not core.finished:
                    self.monitor.warn_unaccepted(core)
                    self.monitor.check_liveness(core, self.effects)
                self.output.dot(self.core)
            try:
                # a tick per period of ROS time, and at least every LOOP_WALL_BOUND wall seconds:
                # a dead simulator stops /clock, and the liveness checks must still run
                bounded_sleep(period, max(period, LOOP_WALL_BOUND))
            except rospy.ROSInterruptException:
                break

    def finish(self, core: PlanDispatcher) -> Tuple[bool, bool]:
        if not core.finished:   # shutting down
            core.cancel()
        self.monitor.watch.watch(self.params.required_nodes)
        self.monitor.note_lost_robots(core)
        self.output.dot(core, force=True)
        self.report = ended_report(core, self.monitor.lost_robots, self.latency.text())
        return self.report.outcome == SUCCEEDED.value, self.report.goal_achieved

    def step(self, call: Callable[[], None]) -> None:
        """One core call; the core itself aborts on knowledge unreadable for ~kb_timeout, this
        only throttles the log of the retries."""
        call()
        if self.core is not None and self.core.knowledge_down_since is not None:
            rospy.logwarn_throttle(5.0, "knowledge base %s unreachable; the plan is aborted after "
                                   "%.1f s" % (self.params.kb, self.params.kb_timeout))


def main() -> None:
    rospy.init_node("rosplan_plan_dispatcher")
    DispatcherNode()
    rospy.spin()
