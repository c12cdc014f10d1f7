"""ROS glue of the plan dispatcher: messages in and out, the core (dispatch/) decides.

Node `rosplan_plan_dispatcher`, as ROSPlan master's: service ~dispatch_plan (DispatchService,
returns when the plan has finished), actionlib server ~dispatch_plan_action (NonBlockingDispatch:
its feedback relays every ActionFeedback, a cancel cancels the dispatch), ~cancel_dispatch
(std_srvs/Empty), the DOT graph of the plan in progress on ~plan_graph (std_msgs/String, latched:
ROSPlan's rqt plan viewer). Plus ~dispatch_report (DispatchReport): why the last plan ended.

It publishes ActionDispatch (and, for every action it cancels, a "cancel_action" ActionDispatch
with that plan_id and action_id, as upstream does), listens to ActionFeedback (plan_id 0, as
upstream's interfaces send it, counts for the running plan) and to the interfaces'
ActionRefusals, keeps the latest CompletePlan and EsterelPlan of the parsing interface, and reads
the knowledge base through its state services. A plan older than the last one the parser parsed
(its id below the parser's last_plan_id parameter, beside the plan topic) or than one already
received is refused with a configuration failure saying so (dispatch/freshness.py). The domain is ~domain_path, or the knowledge
base's own domain_path parameter when ~domain_path is not given (upstream reads the domain from
the knowledge base). Topic parameters resolve as upstream's (a relative name is private).

Liveness (every wait has a deadline): a knowledge base that does not answer for ~kb_timeout
seconds aborts the plan; the node that accepted a running action (the publisher of its
ACTION_ENABLED) is pinged every ~liveness_period wall seconds and, dead (gone from the master or
refusing connections, not merely unreachable across a network cut) for ~liveness_timeout, its
action fails (the failure policy of dispatch/dispatcher.py applies); a node of
~required_nodes found dead aborts the plan, and while one is dead no plan is dispatched (the
report says which node and why). The dispatch loop ticks every 1/~rate seconds of ROS time and at
least every 0.5 wall seconds: a dead simulator stops /clock, and its death must still be seen
(server.launch makes /bullet_sim a required node). A dispatched action no interface has accepted
after ~accept_warning seconds is logged with what every interface serving it said.

Before the first dispatch of a plan (~check_interfaces, default true) every action must have a
live action interface serving its robot and operator (dispatch/interfaces.py: the nodes that
subscribe the dispatch topic and publish feedback, read through their parameters); the check
looks again for up to ~interface_wait (2) wall seconds, for nodes still starting, then refuses
the plan as a configuration failure naming the missing (robot, operator) pairs. An interface
whose parameters do not say what it serves (ROSPlan's own, a hand-written one) may serve
anything: the check then refuses nothing.
"""
import threading
import time
from typing import Dict, List, Mapping, Optional, Tuple

import actionlib
import rosgraph
import rospy
from rosplan_dispatch_msgs.msg import (
    ActionDispatch,
    ActionFeedback,
    CompletePlan,
    EsterelPlan,
    NonBlockingDispatchAction,
    NonBlockingDispatchFeedback,
    NonBlockingDispatchResult,
)
from rosplan_dispatch_msgs.srv import DispatchService, DispatchServiceResponse
from rosplan_knowledge_msgs.msg import StatusUpdate
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.actions.lifecycle import Change, StateStore, orphaned_start
from rosplan_multirobot.dispatch import SUCCEEDED, FailureKind, PlanDispatcher, PlanItem, PlanOutcome
from rosplan_multirobot.dispatch.dispatcher import ACTIVE
from rosplan_multirobot.dispatch.dot import plan_dot
from rosplan_multirobot.dispatch.feedback_source import FeedbackSources
from rosplan_multirobot.dispatch.freshness import held_plan_id, parsed_plan_id, stale_plan
from rosplan_multirobot.dispatch.graph_order import precedences_from_plan_graph
from rosplan_multirobot.dispatch.interfaces import Offer, missing_text, offers_from_graph, unserved
from rosplan_multirobot.dispatch.knowledge import KnowledgeUnavailable, KnowledgeView
from rosplan_multirobot.dispatch.latency import NextDispatchLatency
from rosplan_multirobot.dispatch.ledger import CANCEL_ACTION
from rosplan_multirobot.dispatch.params import resolve_dispatch_params
from rosplan_multirobot.dispatch.plan import DEFAULT_ROBOT_KEY, ActionStatus
from rosplan_multirobot.knowledge import Update
from rosplan_multirobot.knowledge.base import UpdateOp
from rosplan_multirobot.msg import ActionRefusal
from rosplan_multirobot.pddl import And, Domain, PddlError, State, ground_action, load_domain
from rosplan_multirobot.pddl.model import Signature
from rosplan_multirobot.pddl.vocabulary import robot_key_problems
from rosplan_multirobot.planning.graph import build_plan_graph
from rosplan_multirobot.ros.clock import bounded_sleep
from rosplan_multirobot.ros.kb_client import (
    KnowledgeBaseClient,
    KnowledgeBaseError,
    KnowledgeBaseRefused,
    PersistentProxy,
)
from rosplan_multirobot.ros.knowledge_msgs import fact_update, function_update, parameter_names
from rosplan_multirobot.ros.liveness import NodeState, NodeWatch, ping
from rosplan_multirobot.ros.log_limit import WarningLimiter
from rosplan_multirobot.ros.parsing_interface import plan_id_param
from rosplan_multirobot.ros.plan_conversion import (
    PlanMessageError,
    action_dispatch,
    complete_plan_from_esterel,
    complete_plan_to_steps,
    graph_from_esterel,
)
from rosplan_multirobot.ros.topics import absolute_name, private_name, sibling
from rosplan_multirobot.srv import DispatchReport, DispatchReportResponse

# Parameters whose presence matters (aliases of upstream ROSPlan; see dispatch/params.py).
DISPATCH_PARAMS = ("dispatch_mode", "dispatch_concurrent", "dispatch_on_completion",
                   "action_timeout_factor", "action_timeout_fraction", "timeout_actions")
EFFECTS_APPLIED_HERE = "applied by this interface"
# the dispatch loop runs at least this often in wall seconds, whatever the ROS clock does
LOOP_WALL_BOUND = 0.5


class RosClock:
    def now(self):
        return rospy.get_time()


class RosLog:
    """The core's logger interface on rospy's log functions."""

    def info(self, text, *args):
        rospy.loginfo(text, *args)

    def warning(self, text, *args):
        rospy.logwarn(text, *args)


class KnowledgeBaseView(KnowledgeView):
    """The knowledge base's state for the dispatcher core, read through the client when it
    changed (the knowledge base's status/update says when); KnowledgeUnavailable when the
    knowledge base does not answer within the client's deadline."""

    def __init__(self, client: KnowledgeBaseClient) -> None:
        self.client = client
        self._state: Optional[State] = None
        rospy.Subscriber(client.service("status/update"), StatusUpdate, lambda _: self.invalidate())

    def invalidate(self) -> None:
        self._state = None

    def state(self) -> State:
        state = self._state
        if state is None:
            try:
                state = self._state = self.client.state()
            except KnowledgeBaseError as e:
                raise KnowledgeUnavailable(str(e)) from e
        return state

    def goal(self) -> And:
        """The goal's literals; KnowledgeBaseError when they cannot be read."""
        return self.client.goal()


class PlanObjects:
    """Just enough of a Problem to ground a parsed plan: each object's most specific type as the
    operators' parameters use it (the planner and the parser have type-checked the plan), and
    an initial state (the knowledge base's, for the plan graph's duration bounds)."""

    def __init__(self, domain, steps, init=None):
        self.objects: Dict[str, str] = {}
        self.init: State = init if init is not None else State()
        for step in steps:
            action = domain.actions.get(step.name.lower())
            if action is None:
                continue
            for (_, ptype), arg in zip(action.parameters, step.args, strict=False):
                old = self.objects.get(arg)
                if old is None or domain.is_subtype(ptype, old):
                    self.objects[arg] = ptype


def state_change(domain: Domain, state: State, after: State) -> List[Update]:
    """The knowledge-base updates that turn `state` into `after` (facts and fluents that differ):
    removals first, then additions, then the changed values."""
    def keys(table: Mapping[str, Signature], name: str) -> List[str]:
        return parameter_names(table[name])
    updates = [fact_update(UpdateOp.REMOVE_KNOWLEDGE, atom, keys(domain.predicates, atom[0]))
               for atom in sorted(state.facts - after.facts)]
    updates += [fact_update(UpdateOp.ADD_KNOWLEDGE, atom, keys(domain.predicates, atom[0]))
                for atom in sorted(after.facts - state.facts)]
    updates += [function_update(key, value, keys(domain.functions, key[0]))
                for key, value in sorted(after.fluents.items()) if state.fluents.get(key) != value]
    return updates


def dispatch_params_from_server():
    """The dispatcher's ~params that are set, as resolve_dispatch_params reads them."""
    return {name: rospy.get_param("~" + name) for name in DISPATCH_PARAMS
            if rospy.has_param("~" + name)}


def _names(value):
    """A list parameter given as a YAML list or a space-separated string."""
    if isinstance(value, str):
        return value.split()
    return [str(v) for v in value or []]


class DispatcherNode:
    def __init__(self):
        try:
            params = resolve_dispatch_params(dispatch_params_from_server())
        except ValueError as e:
            rospy.logerr("rosplan_plan_dispatcher: %s; using mode multirobot, timeout factor 2", e)
            params = resolve_dispatch_params({})
        for note in params.notes:
            rospy.loginfo("rosplan_plan_dispatcher: %s", note)
        self.mode = params.mode
        self.timeout_factor = params.action_timeout_factor
        self.kb = absolute_name(rospy.get_param("~knowledge_base", "rosplan_knowledge_base"))
        self.domain_path = rospy.get_param("~domain_path", "")
        self.late_tolerance = float(rospy.get_param("~late_tolerance", 1.0))
        self.apply_effects = bool(rospy.get_param("~apply_effects", False))
        self.rate = float(rospy.get_param("~rate", 20.0))
        self.new_plan_wait = float(rospy.get_param("~new_plan_wait", 2.0))
        # the operator parameter naming an action's robot, latched so recorders and monitors
        # (the analysis, the scenario GUI) attribute actions to robots by the same rule
        self.robot_key = str(rospy.get_param("~robot_param_key", DEFAULT_ROBOT_KEY))
        self.robot_key_pub = rospy.Publisher("~robot_param_key", String, queue_size=1, latch=True)
        self.robot_key_pub.publish(String(self.robot_key))
        self.kb_timeout = float(rospy.get_param("~kb_timeout", 5.0))
        self.accept_warning = float(rospy.get_param("~accept_warning", 3.0))
        # before the first dispatch: a live interface for every action's robot and operator
        self.check_interfaces = bool(rospy.get_param("~check_interfaces", True))
        self.interface_wait = max(0.0, float(rospy.get_param("~interface_wait", 2.0)))
        self.required_nodes = [absolute_name(n) for n in _names(rospy.get_param("~required_nodes", []))]
        self.watch = NodeWatch(float(rospy.get_param("~liveness_period", 1.0)),
                               float(rospy.get_param("~liveness_timeout", 5.0)),
                               float(rospy.get_param("~liveness_ping_timeout", 2.0)))
        self.plan_seq = 0                   # CompletePlans received
        self.last_dispatched_seq = None
        # ~apply_effects: (plan_id, action_id) -> (item, state before, state after) of the
        # at-start effects applied and not yet followed by the action's end
        self.started = {}
        self.domain, self.domain_loaded_from = None, ""
        self.dispatched_at = {}             # action_id -> wall time of its dispatch
        self.latency = NextDispatchLatency([])    # the running plan's, logged at its end
        self.lock = threading.RLock()
        self.busy = threading.Lock()        # one dispatch at a time (service or action)
        self.plan, self.graph, self.core = None, None, None
        self.report = DispatchReportResponse()
        self.enabled_by = {}                # action_id -> node that sent its ACTION_ENABLED
        self.robot_of = {}                  # action_id -> robot named in that feedback
        self.refusals = {}                  # (plan_id, action_id) -> [(interface, verdict, reason)]
        self.interfaces_of = {}             # robot -> interface nodes seen for it (all plans)
        # whose feedback counts for which action (the plan it was built for)
        self.sources, self.sources_plan = FeedbackSources(), None
        self.feedback_warnings = WarningLimiter()
        self.warned = set()
        self.last_dot, self.last_dot_time = None, 0.0
        # persistent connections: the state is read again after every feedback
        self.kb_client = KnowledgeBaseClient(self.kb, timeout=min(self.kb_timeout, 5.0),
                                             proxy_factory=PersistentProxy)
        self.knowledge = KnowledgeBaseView(self.kb_client)
        self.dispatch_topic = private_name("action_dispatch_topic", "/kcl_rosplan/action_dispatch")
        # ~latch_action_dispatch (set by upstream's node types, as their dispatchers latch it): a
        # late subscriber gets the last dispatch; this project's interfaces ignore that replay
        # (ros/latched_replay.py), so an interface started late does not run it twice
        self.pub = rospy.Publisher(self.dispatch_topic, ActionDispatch, queue_size=100,
                                   latch=bool(rospy.get_param("~latch_action_dispatch", False)))
        self.dot_pub = rospy.Publisher(private_name("plan_graph_topic", "plan_graph"), String,
                                       queue_size=1, latch=True)
        self.feedback_topic = private_name("action_feedback_topic", "/kcl_rosplan/action_feedback")
        rospy.Subscriber(self.feedback_topic, ActionFeedback, self.on_feedback, queue_size=100)
        rospy.Subscriber(private_name("action_refusal_topic", sibling(self.dispatch_topic,
                                                                      "action_refusals")),
                         ActionRefusal, self.on_refusal, queue_size=200)
        plan_topic = private_name("plan_topic", "/rosplan_parsing_interface/complete_plan")
        # the parser's id of the last plan it parsed (issue 31: a plan it could not publish
        # left the one before on the topic, and that one was dispatched)
        self.plan_id_param = plan_id_param(plan_topic)
        self.newest_plan_id = None          # the largest plan id received
        # ~plan_topic_type esterel (upstream's pddl_esterel_plan_dispatcher): ~plan_topic carries
        # the EsterelPlan, as upstream's esterel parser publishes it, and the plan is read from it
        self.plan_from_esterel = rospy.get_param("~plan_topic_type", "complete") == "esterel"
        if self.plan_from_esterel:
            rospy.Subscriber(plan_topic, EsterelPlan, self.on_esterel_plan)
        else:
            rospy.Subscriber(plan_topic, CompletePlan, self.on_plan)
            rospy.Subscriber(private_name("esterel_plan_topic", "/rosplan_parsing_interface/plan_graph"),
                             EsterelPlan, self.on_graph)
        rospy.Service("~dispatch_plan", DispatchService, self.dispatch_plan)
        rospy.Service("~cancel_dispatch", Empty, self.cancel_dispatch)
        rospy.Service("~dispatch_report", DispatchReport, lambda _req: self.report)
        self.action_server = actionlib.SimpleActionServer(
            rospy.get_name() + "/dispatch_plan_action", NonBlockingDispatchAction,
            execute_cb=self.dispatch_action, auto_start=False)
        self.action_server.start()
        rospy.loginfo("rosplan_plan_dispatcher: mode %s, knowledge base %s, apply_effects %s, "
                      "action timeout %s, dispatching on %s", self.mode, self.kb,
                      self.apply_effects,
                      "off" if self.timeout_factor is None else "x%g" % self.timeout_factor,
                      self.dispatch_topic)

    # ------------------------------------------------------------ callbacks
    def on_plan(self, msg):
        try:
            plan_id = held_plan_id(action.plan_id for action in msg.plan)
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

    def on_graph(self, msg):
        with self.lock:
            self.graph = msg

    def on_esterel_plan(self, msg):
        # only the actions: the edges are master's construction (planning/upstream_graph.py),
        # which orders no numeric fluent; build_core orders the actions by this project's graph
        self.on_plan(complete_plan_from_esterel(msg))

    def note_interface(self, robot, node):
        nodes = self.interfaces_of.setdefault(robot, set())
        if len(nodes) < 16:
            nodes.add(node)
        self.sources.note_interface(robot, node)

    def on_refusal(self, msg):
        with self.lock:
            if msg.robot and msg.interface:
                self.note_interface(msg.robot, msg.interface)
            seen = self.refusals.setdefault((msg.plan_id, msg.action_id), [])
            if len(seen) < 64:      # bounded: a fleet's interfaces, not a flood
                seen.append((msg.interface, msg.verdict, msg.reason[:200]))

    def refused_feedback(self, core, msg, code, sender):
        """Why this feedback must not reach the core ('' when it may): garbage (an unknown
        status, an action the plan does not have) or a sender that is not the action's
        interface (dispatch/feedback_source.py). Refusals are logged, rate limited."""
        if code is None:
            why = fb.status_text(msg.status)
        elif msg.plan_id in (0, core.plan_id) and not 0 <= msg.action_id < len(core.items):
            why = "plan %d has no action %d" % (core.plan_id, msg.action_id)
        elif msg.plan_id in (0, core.plan_id):
            if self.sources_plan != core.plan_id:
                self.sources.new_plan()
                self.sources_plan = core.plan_id
            why = self.sources.refusal(msg.action_id, code, sender,
                                       core.items[msg.action_id].robot)
        else:
            return ""   # another plan's: the core and the effects' bookkeeping judge it
        if why:
            self.feedback_warnings.warn("refused feedback %s for action %s of plan %s from %s: %s",
                                        fb.status_text(msg.status), msg.action_id, msg.plan_id,
                                        sender or "?", why)
        return why

    def on_feedback(self, msg):
        arrived = time.monotonic()    # before the lock: the wait for it counts as latency
        with self.lock:
            core = self.core
            header = getattr(msg, "_connection_header", None) or {}
            sender = header.get("callerid")
            if core is None:
                self.feedback_warnings.warn("feedback %s for action %s from %s while no plan is "
                                            "dispatched: ignored", fb.status_text(msg.status),
                                            msg.action_id, sender or "?")
                return
            code = fb.status_code(msg.status)
            if self.refused_feedback(core, msg, code, sender):
                return
            if msg.plan_id in (0, core.plan_id):
                self.sources.accept(msg.action_id, code, sender, core.items[msg.action_id].robot)
            info = {kv.key: kv.value for kv in msg.information}
            if self.apply_effects and info.get("effects") == EFFECTS_APPLIED_HERE:
                core.abort(FailureKind.CONFIGURATION,
                           "both this dispatcher (~apply_effects) and the interface %s write the "
                           "effects: set one of them false" % info.get("interface", "?"))
                return
            if msg.plan_id in (0, core.plan_id) and code == fb.ENABLED:
                # the transport's word for who sent it, not the message's own
                node = sender or info.get("interface")
                if node:
                    self.enabled_by[msg.action_id] = node
                if info.get("robot"):
                    self.robot_of[msg.action_id] = info["robot"]
                    if node:
                        self.note_interface(info["robot"], node)
            if self.apply_effects:
                self.apply_feedback_effects(core, msg)
            self.knowledge.invalidate()
            if code == fb.SUCCEEDED and msg.plan_id in (0, core.plan_id):
                self.latency.success(msg.action_id, arrived)
            core.feedback(msg.action_id, msg.status, plan_id=msg.plan_id,
                          reason=info.get("reason", ""))
            self.publish_dot()
            if self.action_server.is_active():
                self.action_server.publish_feedback(NonBlockingDispatchFeedback(feedback=msg))

    def apply_feedback_effects(self, core, msg):
        """~apply_effects: what an action interface would write to the KB, for robots that only
        report. Only feedback the core will accept counts (same plan, active action, no
        duplicate), so no effect is applied twice; a success without ENABLED gets both halves."""
        code = fb.status_code(msg.status)
        plan_id = core.plan_id if msg.plan_id == 0 else msg.plan_id
        key = (plan_id, msg.action_id)
        if key in self.started and code in fb.ENDS:
            rec = core.records[msg.action_id] if plan_id == core.plan_id else None
            if core.finished or rec is None or rec.status not in ACTIVE:   # None: another plan's
                # the answer of an action the dispatcher cancelled or gave up on: what the
                # robot did still goes to the knowledge base the replan reads
                item, before, after = self.started.pop(key)
                if code == fb.SUCCEEDED:
                    self.apply(item, "at_end")
                else:
                    self.undo_start(item, before, after)
                return
        if core.finished or plan_id != core.plan_id or not 0 <= msg.action_id < len(core.items):
            return
        rec, item = core.records[msg.action_id], core.items[msg.action_id]
        started = rec.enable_time is not None
        if code == fb.ENABLED and rec.status == ActionStatus.DISPATCHED and not started:
            self.started[key] = (item,) + self.apply(item, "at_start")
        elif code == fb.SUCCEEDED and rec.status in ACTIVE:
            self.started.pop(key, None)
            if not started:
                self.apply(item, "at_start")
            self.apply(item, "at_end")
        elif code in (fb.FAILED, fb.PRECONDITION_FALSE) and key in self.started:
            # the behaviour did not happen: undo its at-start effects (as the action
            # interfaces that apply effects themselves do)
            self.undo_start(*self.started.pop(key))

    def apply(self, item, when):
        """Apply item's `when` effects to the KB; returns (state before, state after)."""
        before = after = None
        try:
            self.knowledge.invalidate()
            before = self.knowledge.state()
            after = before.copy()
            item.action.apply(when, after, item.step.duration)
            assert self.domain is not None, "a plan runs, so its domain is loaded"
            self.update(state_change(self.domain, before, after),
                        "the %s effects of action %d" % (when, item.action_id))
        except (KnowledgeBaseError, KnowledgeUnavailable, ValueError) as e:
            # the feedback still counts: a dead knowledge base is the core's to judge
            rospy.logerr("cannot apply the %s effects of action %d: %s", when, item.action_id, e)
        finally:
            self.knowledge.invalidate()
        return before, after

    def undo_start(self, item, before, after):
        """Put back what item's at-start effects changed (before -> after), nothing else."""
        if before is None or after is None:
            return
        assert self.domain is not None, "a plan runs, so its domain is loaded"
        try:
            self.update(state_change(self.domain, after, before),
                        "the rollback of action %d's at-start effects" % item.action_id)
            rospy.loginfo("action %d failed: its at-start effects are rolled back", item.action_id)
        except (KnowledgeBaseError, ValueError) as e:
            rospy.logerr("cannot roll back action %d: %s", item.action_id, e)
        finally:
            self.knowledge.invalidate()

    def update(self, updates: List[Update], what: str) -> None:
        """Apply updates within ~kb_timeout; a refusal is logged, an unreachable knowledge base
        raises KnowledgeBaseUnavailable."""
        try:
            self.kb_client.apply_all(updates, timeout=self.kb_timeout)
        except KnowledgeBaseRefused:
            rospy.logerr("knowledge base refused %s", what)

    def publish(self, item, plan_id):
        self.dispatched_at[item.action_id] = time.monotonic()
        self.pub.publish(action_dispatch(self.domain, item.step, item.action_id, plan_id))
        self.latency.dispatch(item.action_id, time.monotonic())

    def publish_cancel(self, item, plan_id):
        msg = action_dispatch(self.domain, item.step, item.action_id, plan_id)
        msg.name = CANCEL_ACTION
        self.pub.publish(msg)

    def publish_dot(self, force=False):
        """The plan's DOT graph, when it changed, at most every 0.2 wall seconds (and at the end)."""
        core = self.core
        if core is None:
            return
        now = time.monotonic()
        if not force and now - self.last_dot_time < 0.2:
            return
        text = plan_dot(core.items, core.records, core.graph)
        if text != self.last_dot:
            self.dot_pub.publish(String(data=text))
            self.last_dot, self.last_dot_time = text, now

    def cancel_dispatch(self, _req):
        with self.lock:
            if self.core is not None:
                self.core.cancel()
        return EmptyResponse()

    # ------------------------------------------------------------ diagnosis
    def unaccepted(self, item):
        """Who saw a dispatched action that nobody accepted, and why they refused it."""
        core = self.core
        assert core is not None, "only asked while a plan runs"
        params = " ".join("%s=%s" % (kv.key, kv.value) for kv in
                          action_dispatch(self.domain, item.step, item.action_id).parameters)
        seen = self.refusals.get((core.plan_id, item.action_id), [])
        if seen:
            said = "; ".join("%s: %s (%s)" % (who, verdict, why) for who, verdict, why in seen)
        else:
            said = "no interface serving '%s' answered" % item.step.name
        return "parameters %s; %s" % (params, said)

    def warn_unaccepted(self, core):
        """Once per action: a warning when no interface has accepted it ~accept_warning wall
        seconds after its dispatch (acceptance takes wall time whatever the sim clock does)."""
        now = time.monotonic()
        for item in core.active_items():
            rec = core.records[item.action_id]
            sent = self.dispatched_at.get(item.action_id, now)
            if (rec.enable_time is None and item.action_id not in self.warned
                    and now - sent >= self.accept_warning):
                self.warned.add(item.action_id)
                rospy.logwarn("plan %d: %s not accepted after %.1f s: %s", core.plan_id,
                              core.describe(item), now - sent, self.unaccepted(item))

    def interface_offers(self) -> List[Offer]:
        """What the live action interfaces serve: the nodes the master lists as subscribers of
        the dispatch topic and publishers of the feedback topic, read through their private
        parameters (calls to the master: never under self.lock)."""
        publishers, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()

        def nodes(table, topic):
            return next((n for t, n in table if t == topic), [])

        def params_of(node):
            try:
                value = rospy.get_param(node, {})
            except (KeyError, rospy.ROSException):
                return {}
            return value if isinstance(value, dict) else {}
        return offers_from_graph(nodes(subscribers, self.dispatch_topic),
                                 nodes(publishers, self.feedback_topic), params_of,
                                 exclude=[rospy.get_name()])

    def missing_interfaces(self, core) -> str:
        """'' when every action of the plan has a live interface serving its robot and operator
        (or the check is off, or cannot be made), else why the plan is not dispatched. Nodes
        still starting get ~interface_wait wall seconds. Not under self.lock (master calls)."""
        if not self.check_interfaces or not core.items:
            return ""
        start = time.monotonic()
        while True:
            try:
                offers = self.interface_offers()
            except (OSError, rosgraph.MasterError, rospy.ROSException) as e:
                rospy.logwarn("dispatch_plan: cannot check the action interfaces: %s", e)
                return ""
            missing = unserved(core.items, offers)
            waited = time.monotonic() - start
            if not missing:
                unknown = sorted({o.node for o in offers if not o.known})
                if unknown:
                    rospy.loginfo("plan %d: interfaces not checked: %s do(es) not say what it "
                                  "serves (~robot_name with ~pddl_action_name or ~served_actions)",
                                  core.plan_id, ", ".join(unknown[:8]))
                else:
                    rospy.loginfo("plan %d: every action has a live interface (%d nodes)",
                                  core.plan_id, len({o.node for o in offers}))
                return ""
            if waited >= self.interface_wait or rospy.is_shutdown():
                return missing_text(missing, offers, waited)
            time.sleep(min(0.25, max(0.01, self.interface_wait - waited)))

    def dead_required_nodes(self) -> List[Tuple[str, str]]:
        """(node, why) for each node of ~required_nodes the watch has found dead."""
        dead = self.watch.dead()
        return [(node, dead[node]) for node in self.required_nodes if node in dead]

    def check_liveness(self, core):
        """Dead interfaces fail their actions; a dead required node aborts the plan."""
        for node, why in self.dead_required_nodes():
            core.abort(FailureKind.NODE_LOST, "required node %s is dead: %s" % (node, why))
            return
        dead = self.watch.dead()
        for action_id, node in list(self.enabled_by.items()):
            if node in dead and core.interface_lost(
                    action_id, "its interface %s is dead: %s" % (node, dead[node])):
                self.restore_orphaned(core, action_id, node)
                robot = self.robot_of.get(action_id) or core.items[action_id].robot
                if robot and robot not in self.report.lost_robots:
                    self.report.lost_robots.append(robot)
        running = {self.enabled_by[i.action_id] for i in core.active_items()
                   if i.action_id in self.enabled_by}
        self.watch.watch(running | set(self.required_nodes))

    def restore_orphaned(self, core, action_id, node):
        """The interface of a started action died before the action ended: nobody will undo its
        at-start effects, so the dispatcher does (a goto's deleted robot_at goes back to the
        waypoint it left: the robot's last known place; actions/lifecycle.orphaned_start)."""
        item = core.items[action_id]
        key = (core.plan_id, action_id)
        if self.apply_effects:
            if key in self.started:     # this dispatcher applied them: it knows what it did
                self.undo_start(*self.started.pop(key))
            return
        start = item.action.effect_literals("at_start")
        change = Change(adds=frozenset(a for add, a in start if add),
                        deletes=frozenset(a for add, a in start if not add))
        held = item.action.condition_literals("at_start") | item.action.condition_literals("over_all")
        try:
            self.knowledge.invalidate()
            before = self.knowledge.state()
            store = StateStore(before.copy())
            stale = orphaned_start(change, held, store)
            if not stale:
                return
            store.revert(stale)
            assert self.domain is not None, "a plan runs, so its domain is loaded"
            self.update(state_change(self.domain, before, store.state),
                        "the rollback of action %d's at-start effects" % action_id)
            rospy.logwarn("plan %d: %s: its interface %s died before it ended; its at-start "
                          "effects are undone: %s put back%s", core.plan_id, core.describe(item),
                          node, ", ".join("(%s)" % " ".join(a) for a in sorted(stale.removed)) or
                          "nothing",
                          "; %s removed" % ", ".join("(%s)" % " ".join(a) for a in
                                                     sorted(stale.added)) if stale.added else "")
        except (KnowledgeBaseError, KnowledgeUnavailable, ValueError) as e:
            rospy.logerr("plan %d: cannot undo the at-start effects of %s (its interface %s is "
                         "dead): %s", core.plan_id, core.describe(item), node, e)
        finally:
            self.knowledge.invalidate()

    def note_lost_robots(self, core):
        """At the end of a failed plan: the robots of actions that did not succeed whose
        interfaces do not answer now — the node that accepted the action, or, for an action
        nobody accepted, every interface node seen for that robot (a fast simulation times an
        action out before the watch has seen its node die)."""
        if core.outcome == SUCCEEDED:
            return
        for item in core.items:
            rec = core.records[item.action_id]
            if rec.status in (ActionStatus.WAITING, ActionStatus.DONE):
                continue
            robot = self.robot_of.get(item.action_id) or item.robot
            if not robot or robot in self.report.lost_robots:
                continue
            node = self.enabled_by.get(item.action_id)
            nodes = {node} if node else set(self.interfaces_of.get(robot, ()))
            answers = [ping(n) for n in sorted(nodes)]
            if answers and all(state == NodeState.DEAD for state, _ in answers):
                rospy.logwarn("plan %d: the interface(s) %s of %s (action %d) are gone: %s",
                              core.plan_id, ", ".join(sorted(nodes)), robot, item.action_id,
                              answers[0][1])
                self.report.lost_robots.append(robot)

    # ------------------------------------------------------------ dispatch_plan
    def load_domain(self):
        """The domain: ~domain_path, or the file the knowledge base loaded (its domain_path)."""
        path = self.domain_path or rospy.get_param(self.kb + "/domain_path", "")
        if not path:
            return None, ("no domain: ~domain_path is unset and the knowledge base %s has no "
                          "domain_path parameter" % self.kb)
        if self.domain is not None and self.domain_loaded_from == path:
            return self.domain, ""
        try:
            domain = load_domain(path)
        except (OSError, PddlError, ValueError) as e:
            return None, "cannot load the domain %s: %s" % (path, e)
        self.domain_loaded_from = path
        # a robot key that no operator has (or one operator misspells) attributes actions to
        # no robot: say so once per domain (the scenario tool sets it from its vocabulary)
        errors, warnings = robot_key_problems(domain, self.robot_key)
        for problem in errors + warnings:
            rospy.logwarn("~robot_param_key %s: %s (%s)", self.robot_key, problem, path)
        return domain, ""

    def last_parsed_plan_id(self):
        """The parser's last_plan_id parameter (a call to the master: never under self.lock)."""
        try:
            return parsed_plan_id(rospy.get_param(self.plan_id_param, None))
        except (OSError, rospy.ROSException) as e:
            rospy.logwarn_throttle(10.0, "cannot read %s: %s", self.plan_id_param, e)
            return None

    def plan_staleness(self, last_parsed):
        """'' or why the plan held must not be dispatched: older than the last one parsed or
        than one received before it, or its actions disagree on its id."""
        if self.plan is None:
            return ""
        try:
            held = held_plan_id(action.plan_id for action in self.plan.plan)
        except ValueError as e:
            return str(e)
        return stale_plan(held, last_parsed, self.newest_plan_id)

    def build_core(self, last_parsed=None):
        """The PlanDispatcher for the latest plan, or a reason why there is none."""
        if self.plan is None:
            return None, "no plan received on the plan topic"
        stale = self.plan_staleness(last_parsed)
        if stale:
            return None, stale
        self.domain, why = self.load_domain()
        if self.domain is None:
            return None, why
        plan_id = self.plan.plan[0].plan_id if self.plan.plan else self.plan_seq
        try:
            steps = complete_plan_to_steps(self.domain, self.plan)
            init = self.knowledge.state()
            objects = PlanObjects(self.domain, steps, init)
            items = [PlanItem(i, s, ground_action(self.domain, objects, s.name, s.args),
                              robot_key=self.robot_key)
                     for i, s in enumerate(steps)]
        except (PlanMessageError, ValueError) as e:
            return None, "plan does not fit the domain: %s" % e
        except (rospy.ServiceException, KnowledgeUnavailable) as e:
            return None, "knowledge base unreachable: %s" % e
        graph = None
        if self.graph is not None and self.graph.nodes and steps:
            graph_plan_ids = {n.action.plan_id for n in self.graph.nodes
                              if n.node_type != n.PLAN_START}
            if graph_plan_ids == {plan_id}:
                try:
                    graph = graph_from_esterel(self.domain, self.graph)
                except (PlanMessageError, ValueError) as e:
                    return None, "plan graph not usable: %s" % e
                if len(graph.steps) != len(steps):
                    return None, "the plan graph has %d actions, the plan %d" % (len(graph.steps),
                                                                                 len(steps))
        if self.mode == "graph" and graph is None and steps and not self.plan_from_esterel:
            return None, "mode graph needs the plan graph of plan %d (no EsterelPlan of it)" % plan_id
        if graph is None:
            try:   # the failure policy needs the plan's dependencies in every mode
                graph = build_plan_graph(self.domain, objects, steps)
            except ValueError as e:
                return None, "cannot build the plan graph: %s" % e
        precedences = precedences_from_plan_graph(graph) if self.mode == "graph" else None
        try:
            goal = self.knowledge.goal()
        except KnowledgeBaseError as e:
            return None, "cannot read the goals: %s" % e
        try:
            core = PlanDispatcher(items, self.mode, self.knowledge,
                                  lambda item: self.publish(item, plan_id), RosClock(),
                                  precedences=precedences, goal=goal,
                                  late_tolerance=self.late_tolerance,
                                  action_timeout_factor=self.timeout_factor, plan_id=plan_id,
                                  log=RosLog(),
                                  cancel_sink=lambda item: self.publish_cancel(item, plan_id),
                                  graph=graph, describe_unaccepted=self.unaccepted,
                                  knowledge_timeout=self.kb_timeout)
        except ValueError as e:
            return None, str(e)
        return core, ""

    def dispatch_plan(self, _req):
        success, goal = self.run_dispatch()
        return DispatchServiceResponse(success, goal)

    def dispatch_action(self, _goal):
        success, goal = self.run_dispatch(preempted=self.action_server.is_preempt_requested)
        result = NonBlockingDispatchResult(success=success, goal_achieved=goal)
        # a goal cancelled by its client or by ~cancel_dispatch ends PREEMPTED, as upstream's
        if self.action_server.is_preempt_requested() or \
                self.report.outcome == PlanOutcome.CANCELLED.value:
            self.action_server.set_preempted(result, "the dispatch was cancelled")
        else:
            self.action_server.set_succeeded(result)

    def run_dispatch(self, preempted=lambda: False):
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

    def wait_for_new_plan(self):
        """dispatch_plan usually follows parse_plan at once, and the new CompletePlan may still
        be on its way: give it ~new_plan_wait seconds before dispatching the one already run
        (which is refused when it is older than the last plan parsed)."""
        last_parsed = self.last_parsed_plan_id()
        deadline = time.monotonic() + self.new_plan_wait
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            with self.lock:
                # a new plan older than the last one parsed is not the one awaited
                if (self.plan is not None and self.plan_seq != self.last_dispatched_seq
                        and not self.plan_staleness(last_parsed)):
                    return
            time.sleep(0.02)
        rospy.loginfo("dispatch_plan: no plan newer than the last one arrived within %.1f s: "
                      "dispatching the latest", self.new_plan_wait)

    def _dispatch_plan(self, preempted):
        self.wait_for_new_plan()
        last_parsed = self.last_parsed_plan_id()
        with self.lock:
            core, why = self.build_core(last_parsed)
            self.enabled_by, self.robot_of, self.refusals, self.warned = {}, {}, {}, set()
            self.dispatched_at = {}
            if core is None:
                rospy.logerr("dispatch_plan: %s", why)
                self.report = DispatchReportResponse(outcome=PlanOutcome.FAILED.value,
                                                     failure_kind=FailureKind.CONFIGURATION.value,
                                                     reason=why)
                return False, False
            gone = self.dead_required_nodes()
            if gone:   # nothing is dispatched: no robot starts a plan that would be aborted at once
                why = "; ".join("required node %s is dead: %s" % kv for kv in gone)
                rospy.logerr("dispatch_plan: plan %d not dispatched: %s", core.plan_id, why)
                self.report = DispatchReportResponse(plan_id=core.plan_id, outcome=PlanOutcome.FAILED.value,
                                                     failure_kind=FailureKind.NODE_LOST.value,
                                                     reason=why)
                return False, False
        # before anything is dispatched: an action no live interface serves would wait out its
        # timeout (every interface answering "other robot"), plan after plan
        why = self.missing_interfaces(core)
        with self.lock:
            if why:
                rospy.logerr("dispatch_plan: plan %d not dispatched: %s", core.plan_id, why)
                self.report = DispatchReportResponse(plan_id=core.plan_id, outcome=PlanOutcome.FAILED.value,
                                                     failure_kind=FailureKind.CONFIGURATION.value,
                                                     reason=why)
                return False, False
            # what arrived for the previous plan while the master was asked is not this plan's
            self.enabled_by, self.robot_of, self.refusals, self.warned = {}, {}, {}, set()
            self.core = core
            self.report = DispatchReportResponse(plan_id=core.plan_id, outcome=PlanOutcome.RUNNING.value)
            self.last_dispatched_seq = self.plan_seq
            self.started = {}
            self.latency = NextDispatchLatency(core.items)
            self.step(core.start)
        period = 1.0 / self.rate
        while not rospy.is_shutdown():
            with self.lock:
                if core.finished:
                    break
                if preempted():
                    core.cancel()
                    break
                self.step(core.tick)
                if not core.finished:
                    self.warn_unaccepted(core)
                    self.check_liveness(core)
                self.publish_dot()
            try:
                # a tick per period of ROS time, and at least every LOOP_WALL_BOUND wall seconds:
                # a dead simulator stops /clock, and the liveness checks must still run
                bounded_sleep(period, max(period, LOOP_WALL_BOUND))
            except rospy.ROSInterruptException:
                break
        with self.lock:
            if not core.finished:   # shutting down
                core.cancel()
            self.watch.watch(self.required_nodes)
            self.note_lost_robots(core)
            self.publish_dot(force=True)
            ok = core.outcome == SUCCEEDED
            rospy.loginfo("dispatch_plan: %s%s", core.outcome.value,
                          (" (%s)" % core.failure) if core.failure else "")
            latency = self.latency.text()
            if latency:
                rospy.loginfo("plan %d: %s", core.plan_id, latency)
            self.report.outcome = core.outcome.value
            self.report.goal_achieved = bool(ok and core.goal_achieved)
            self.report.failure_kind = core.failure_kind.value if core.failure_kind else ""
            self.report.reason = core.failure
            return ok, ok and core.goal_achieved

    def step(self, call):
        """One core call; the core itself aborts on knowledge unreadable for ~kb_timeout, this
        only throttles the log of the retries."""
        call()
        if self.core is not None and self.core.knowledge_down_since is not None:
            rospy.logwarn_throttle(5.0, "knowledge base %s unreachable; the plan is aborted after "
                                   "%.1f s" % (self.kb, self.kb_timeout))


def main():
    rospy.init_node("rosplan_plan_dispatcher")
    DispatcherNode()
    rospy.spin()
