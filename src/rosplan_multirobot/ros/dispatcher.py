"""ROS glue of the plan dispatcher: messages in and out, the core (dispatch/) decides.

Node `rosplan_plan_dispatcher`: services ~dispatch_plan (DispatchService, returns when the plan
has finished) and ~cancel_dispatch (std_srvs/Empty); publishes ActionDispatch (and, when a plan
fails, times out or is cancelled, a "cancel_action" ActionDispatch with the plan_id and action_id
of every action still running, as upstream ROSPlan does), listens to
ActionFeedback, keeps the latest CompletePlan and EsterelPlan of the parsing interface, and reads
the knowledge base through its state services.
"""
import threading

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.dispatch import SUCCEEDED, PlanDispatcher, PlanItem
from rosplan_multirobot.dispatch import feedback as fb
from rosplan_multirobot.dispatch.dispatcher import ACTIVE
from rosplan_multirobot.dispatch.graph_order import precedences_from_plan_graph
from rosplan_multirobot.dispatch.knowledge import KnowledgeView
from rosplan_multirobot.dispatch.ledger import CANCEL_ACTION
from rosplan_multirobot.dispatch.params import resolve_dispatch_params
from rosplan_multirobot.dispatch.plan import DEFAULT_ROBOT_KEY
from rosplan_multirobot.msg import (
    ActionDispatch,
    ActionFeedback,
    CompletePlan,
    EsterelPlan,
    KnowledgeItem,
    StatusUpdate,
)
from rosplan_multirobot.pddl import And, Atom, Not, State, ground_action, load_domain
from rosplan_multirobot.ros.knowledge_base import fact_item, function_item
from rosplan_multirobot.ros.plan_conversion import (
    PlanMessageError,
    action_dispatch,
    complete_plan_to_steps,
    graph_from_esterel,
)
from rosplan_multirobot.srv import (
    DispatchService,
    DispatchServiceResponse,
    GetAttributeService,
    KnowledgeUpdateServiceArray,
    KnowledgeUpdateServiceArrayRequest,
)

# Parameters whose presence matters (aliases of upstream ROSPlan; see dispatch/params.py).
DISPATCH_PARAMS = ("dispatch_mode", "dispatch_concurrent", "dispatch_on_completion",
                   "action_timeout_factor", "action_timeout_fraction", "timeout_actions")


class RosClock:
    def now(self):
        return rospy.get_time()


class RosLog:
    """The core's logger interface on rospy's log functions."""

    def info(self, text, *args):
        rospy.loginfo(text, *args)

    def warning(self, text, *args):
        rospy.logwarn(text, *args)


def item_atom(item):
    return (item.attribute_name,) + tuple(kv.value for kv in item.values)


class KnowledgeBaseView(KnowledgeView):
    """The KB's state, fetched through state/propositions and state/functions when it changed."""

    def __init__(self, kb):
        self.kb = kb
        self.propositions = rospy.ServiceProxy(kb + "/state/propositions", GetAttributeService)
        self.functions = rospy.ServiceProxy(kb + "/state/functions", GetAttributeService)
        self.goals = rospy.ServiceProxy(kb + "/state/goals", GetAttributeService)
        self._state = None
        rospy.Subscriber(kb + "/status/update", StatusUpdate, lambda _: self.invalidate())

    def invalidate(self):
        self._state = None

    def state(self):
        state = self._state
        if state is None:
            facts = {item_atom(k) for k in self.propositions("").attributes
                     if k.knowledge_type == KnowledgeItem.FACT and not k.is_negative}
            fluents = {item_atom(k): k.function_value for k in self.functions("").attributes
                       if k.knowledge_type == KnowledgeItem.FUNCTION}
            state = self._state = State(facts, fluents)
        return state

    def goal(self):
        parts = []
        for k in self.goals("").attributes:
            if k.knowledge_type == KnowledgeItem.FACT:
                atom = item_atom(k)
                cond = Atom(atom[0], atom[1:])
                parts.append(Not(cond) if k.is_negative else cond)
        return And(parts)


class PlanObjects:
    """Just enough of a Problem to ground a parsed plan: each object's most specific type as the
    operators' parameters use it (the planner and the parser have type-checked the plan)."""

    def __init__(self, domain, steps):
        self.objects = {}
        for step in steps:
            action = domain.actions.get(step.name.lower())
            if action is None:
                continue
            for (_, ptype), arg in zip(action.parameters, step.args, strict=False):
                old = self.objects.get(arg)
                if old is None or domain.is_subtype(ptype, old):
                    self.objects[arg] = ptype


def effect_updates(domain, action, when, state, duration):
    """KB update_array request for what `action`'s `when` effects change in state."""
    after = state.copy()
    action.apply(when, after, duration)
    return state_change_request(domain, state, after)


def state_change_request(domain, state, after):
    """KB update_array request that turns `state` into `after` (facts and fluents that differ)."""
    req = KnowledgeUpdateServiceArrayRequest()
    types, items = [], []   # uint8[] is bytes in rospy: build lists, assign at the end
    for atom in sorted(state.facts - after.facts):
        types.append(req.REMOVE_KNOWLEDGE)
        items.append(fact_item(domain, atom))
    for atom in sorted(after.facts - state.facts):
        types.append(req.ADD_KNOWLEDGE)
        items.append(fact_item(domain, atom))
    for key, value in sorted(after.fluents.items()):
        if state.fluents.get(key) != value:
            types.append(req.ADD_KNOWLEDGE)
            items.append(function_item(domain, key, value))
    req.update_type, req.knowledge = types, items
    return req


def dispatch_params_from_server():
    """The dispatcher's ~params that are set, as resolve_dispatch_params reads them."""
    return {name: rospy.get_param("~" + name) for name in DISPATCH_PARAMS
            if rospy.has_param("~" + name)}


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
        self.kb = rospy.get_param("~knowledge_base", "rosplan_knowledge_base").rstrip("/")
        if not self.kb.startswith("/"):
            self.kb = "/" + self.kb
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
        self.last_dispatched_plan_id = None
        # ~apply_effects: (plan_id, action_id) -> (item, state before, state after) of the
        # at-start effects applied and not yet followed by the action's end
        self.started = {}
        self.domain = None
        if self.domain_path:
            try:
                self.domain = load_domain(self.domain_path)
            except (OSError, ValueError) as e:   # dispatch_plan then answers false with the reason
                rospy.logerr("rosplan_plan_dispatcher: cannot load ~domain_path: %s", e)
        self.lock = threading.RLock()
        self.plan, self.graph, self.core = None, None, None
        self.last_failure = ""
        self.knowledge = KnowledgeBaseView(self.kb)
        self.update_array = rospy.ServiceProxy(self.kb + "/update_array", KnowledgeUpdateServiceArray)
        self.pub = rospy.Publisher(rospy.get_param("~action_dispatch_topic",
                                                   "/kcl_rosplan/action_dispatch"),
                                   ActionDispatch, queue_size=100)
        rospy.Subscriber(rospy.get_param("~action_feedback_topic", "/kcl_rosplan/action_feedback"),
                         ActionFeedback, self.on_feedback, queue_size=100)
        rospy.Subscriber(rospy.get_param("~plan_topic", "/rosplan_parsing_interface/complete_plan"),
                         CompletePlan, self.on_plan)
        rospy.Subscriber(rospy.get_param("~plan_graph_topic", "/rosplan_parsing_interface/plan_graph"),
                         EsterelPlan, self.on_graph)
        rospy.Service("~dispatch_plan", DispatchService, self.dispatch_plan)
        rospy.Service("~cancel_dispatch", Empty, self.cancel_dispatch)
        rospy.loginfo("rosplan_plan_dispatcher: mode %s, knowledge base %s, apply_effects %s, "
                      "action timeout %s", self.mode, self.kb, self.apply_effects,
                      "off" if self.timeout_factor is None else "x%g" % self.timeout_factor)

    # ------------------------------------------------------------ callbacks
    def on_plan(self, msg):
        with self.lock:
            self.plan = msg
        rospy.loginfo("received a plan of %d actions", len(msg.plan))

    def on_graph(self, msg):
        with self.lock:
            self.graph = msg

    def on_feedback(self, msg):
        with self.lock:
            core = self.core
            if core is None:
                rospy.loginfo("feedback for action %d while no plan is dispatched: ignored",
                              msg.action_id)
                return
            if self.apply_effects:
                self.apply_feedback_effects(core, msg)
            self.knowledge.invalidate()
            core.feedback(msg.action_id, msg.status, plan_id=msg.plan_id)

    def apply_feedback_effects(self, core, msg):
        """~apply_effects: what an action interface would write to the KB, for robots that only
        report. Only feedback the core will accept counts (same plan, active action, no
        duplicate), so no effect is applied twice; a success without ENABLED gets both halves."""
        code = fb.status_code(msg.status)
        key = (msg.plan_id, msg.action_id)
        if key in self.started and code in (fb.SUCCEEDED, fb.FAILED, fb.PRECONDITION_FALSE):
            rec = core.records[msg.action_id] if msg.plan_id == core.plan_id else None
            if core.finished or msg.plan_id != core.plan_id or rec.status not in ACTIVE:
                # the answer of an action the dispatcher cancelled or gave up on: what the
                # robot did still goes to the knowledge base the replan reads
                item, before, after = self.started.pop(key)
                if code == fb.SUCCEEDED:
                    self.apply(item, "at_end")
                else:
                    self.undo_start(item, before, after)
                return
        if core.finished or msg.plan_id != core.plan_id or not 0 <= msg.action_id < len(core.items):
            return
        rec, item = core.records[msg.action_id], core.items[msg.action_id]
        started = rec.enable_time is not None
        if code == fb.ENABLED and rec.status == "dispatched" and not started:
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
            self.update(state_change_request(self.domain, before, after),
                        "the %s effects of action %d" % (when, item.action_id))
        except (rospy.ServiceException, ValueError) as e:
            rospy.logerr("cannot apply the %s effects of action %d: %s", when, item.action_id, e)
        finally:
            self.knowledge.invalidate()
        return before, after

    def undo_start(self, item, before, after):
        """Put back what item's at-start effects changed (before -> after), nothing else."""
        if before is None or after is None:
            return
        try:
            self.update(state_change_request(self.domain, after, before),
                        "the rollback of action %d's at-start effects" % item.action_id)
            rospy.loginfo("action %d failed: its at-start effects are rolled back", item.action_id)
        except (rospy.ServiceException, ValueError) as e:
            rospy.logerr("cannot roll back action %d: %s", item.action_id, e)
        finally:
            self.knowledge.invalidate()

    def update(self, req, what):
        if req.knowledge and not self.update_array(req).success:
            rospy.logerr("knowledge base refused %s", what)

    def publish(self, item, plan_id):
        self.pub.publish(action_dispatch(self.domain, item.step, item.action_id, plan_id))

    def publish_cancel(self, item, plan_id):
        msg = action_dispatch(self.domain, item.step, item.action_id, plan_id)
        msg.name = CANCEL_ACTION
        self.pub.publish(msg)

    def cancel_dispatch(self, _req):
        with self.lock:
            if self.core is not None:
                self.core.cancel()
        return EmptyResponse()

    # ------------------------------------------------------------ dispatch_plan
    def build_core(self):
        """The PlanDispatcher for the latest plan, or a reason why there is none."""
        if self.plan is None or not self.plan.plan:
            return None, "no plan received on the plan topic"
        if self.domain is None:
            return None, "no domain (param ~domain_path unset or unreadable)"
        plan_id = self.plan.plan[0].plan_id
        try:
            steps = complete_plan_to_steps(self.domain, self.plan)
            objects = PlanObjects(self.domain, steps)
            items = [PlanItem(i, s, ground_action(self.domain, objects, s.name, s.args),
                              robot_key=self.robot_key)
                     for i, s in enumerate(steps)]
        except (PlanMessageError, ValueError) as e:
            return None, "plan does not fit the domain: %s" % e
        precedences = None
        if self.mode == "graph":
            if self.graph is None or not self.graph.nodes:
                return None, "mode graph needs the plan graph (no EsterelPlan received)"
            graph_plan_ids = {n.action.plan_id for n in self.graph.nodes if n.node_type != n.PLAN_START}
            if graph_plan_ids != {plan_id}:
                return None, "the plan graph is of plan %s, the plan is %d" % (
                    sorted(graph_plan_ids), plan_id)
            try:
                graph = graph_from_esterel(self.domain, self.graph)
            except (PlanMessageError, ValueError) as e:
                return None, "plan graph not usable: %s" % e
            if len(graph.steps) != len(steps):
                return None, "the plan graph has %d actions, the plan %d" % (len(graph.steps), len(steps))
            precedences = precedences_from_plan_graph(graph)
        try:
            goal = self.knowledge.goal()
        except rospy.ServiceException as e:
            return None, "cannot read the goals: %s" % e
        try:
            core = PlanDispatcher(items, self.mode, self.knowledge,
                                  lambda item: self.publish(item, plan_id), RosClock(),
                                  precedences=precedences, goal=goal,
                                  late_tolerance=self.late_tolerance,
                                  action_timeout_factor=self.timeout_factor, plan_id=plan_id,
                                  log=RosLog(),
                                  cancel_sink=lambda item: self.publish_cancel(item, plan_id))
        except ValueError as e:
            return None, str(e)
        return core, ""

    def dispatch_plan(self, _req):
        try:
            return self._dispatch_plan()
        except Exception as e:   # a service answers, the node stays up
            rospy.logerr("dispatch_plan failed unexpectedly: %s", e)
            with self.lock:
                if self.core is not None:
                    self.core.cancel()
            return DispatchServiceResponse(False, False)

    def wait_for_new_plan(self):
        """dispatch_plan usually follows parse_plan at once, and the new CompletePlan may still
        be on its way: give it ~new_plan_wait seconds before dispatching the one already run."""
        deadline = rospy.get_time() + self.new_plan_wait
        while not rospy.is_shutdown() and rospy.get_time() < deadline:
            with self.lock:
                plan_id = self.plan.plan[0].plan_id if self.plan is not None and self.plan.plan else None
            if plan_id is None or plan_id != self.last_dispatched_plan_id:
                return
            rospy.sleep(0.02)
        rospy.loginfo("dispatch_plan: no plan newer than plan %s arrived: dispatching it again",
                      self.last_dispatched_plan_id)

    def _dispatch_plan(self):
        self.wait_for_new_plan()
        with self.lock:
            if self.core is not None and not self.core.finished:
                rospy.logwarn("dispatch_plan: a plan is already being dispatched")
                return DispatchServiceResponse(False, False)
            core, why = self.build_core()
            if core is None:
                rospy.logerr("dispatch_plan: %s", why)
                self.last_failure = why
                return DispatchServiceResponse(False, False)
            self.core = core
            self.last_dispatched_plan_id = core.plan_id
            try:
                core.start()
            except rospy.ServiceException as e:
                rospy.logerr("dispatch_plan: knowledge base unreachable: %s", e)
                core.cancel()
        rate = rospy.Rate(self.rate)
        while not rospy.is_shutdown():
            with self.lock:
                if core.finished:
                    break
                try:
                    core.tick()
                except rospy.ServiceException as e:
                    rospy.logerr("knowledge base unreachable: %s", e)
            rate.sleep()
        if not core.finished:   # shutting down
            core.cancel()
        ok = core.outcome == SUCCEEDED
        rospy.loginfo("dispatch_plan: %s%s", core.outcome, (" (%s)" % core.failure) if core.failure else "")
        self.last_failure = core.failure
        return DispatchServiceResponse(ok, ok and core.goal_achieved)


def main():
    rospy.init_node("rosplan_plan_dispatcher")
    DispatcherNode()
    rospy.spin()
