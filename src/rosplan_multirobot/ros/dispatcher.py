"""ROS glue of the plan dispatcher: messages in and out, the core (dispatch/) decides.

Node `rosplan_plan_dispatcher`: services ~dispatch_plan (DispatchService, returns when the plan
has finished) and ~cancel_dispatch (std_srvs/Empty); publishes ActionDispatch, listens to
ActionFeedback, keeps the latest CompletePlan and EsterelPlan of the parsing interface, and reads
the knowledge base through its state services.
"""
import threading

import rospy
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.dispatch import PlanDispatcher, PlanItem, Precedence, SUCCEEDED
from rosplan_multirobot.dispatch import feedback as fb
from rosplan_multirobot.dispatch.knowledge import KnowledgeView
from rosplan_multirobot.msg import (ActionDispatch, ActionFeedback, CompletePlan, EsterelPlan,
                                    EsterelPlanEdge, EsterelPlanNode, KnowledgeItem, StatusUpdate)
from rosplan_multirobot.ros.knowledge_base import fact_item, function_item
from rosplan_multirobot.pddl import And, Atom, Not, PlanStep, State, ground_action, load_domain
from rosplan_multirobot.srv import (DispatchService, DispatchServiceResponse, GetAttributeService,
                                    KnowledgeUpdateServiceArray, KnowledgeUpdateServiceArrayRequest)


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
            for (_, ptype), arg in zip(action.parameters, step.args):
                old = self.objects.get(arg)
                if old is None or domain.is_subtype(ptype, old):
                    self.objects[arg] = ptype


def steps_from_plan(msg):
    return [PlanStep(a.dispatch_time, a.name, tuple(kv.value for kv in a.parameters), a.duration)
            for a in msg.plan]


def precedences_from_esterel(msg):
    """Precedences for action starts from an EsterelPlan (node ids are looked up, not assumed)."""
    events = {}
    for node in msg.nodes:
        if node.node_type == EsterelPlanNode.ACTION_START:
            events[node.node_id] = (node.action.action_id, "start")
        elif node.node_type == EsterelPlanNode.ACTION_END:
            events[node.node_id] = (node.action.action_id, "end")
    kinds = {EsterelPlanEdge.CONDITION_EDGE: "condition",
             EsterelPlanEdge.INTERFERENCE_EDGE: "interference"}
    out = []
    for edge in msg.edges:
        kind = kinds.get(edge.edge_type)
        for source in edge.source_ids if kind else ():
            for sink in edge.sink_ids:
                src, dst = events.get(source), events.get(sink)
                if src and dst and dst[1] == "start" and src[0] != dst[0]:
                    out.append(Precedence(src[0], src[1], dst[0], kind))
    return out


def effect_updates(domain, action, when, state, duration):
    """KB update_array request for what `action`'s `when` effects change in state."""
    after = state.copy()
    action.apply(when, after, duration)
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


class DispatcherNode:
    def __init__(self):
        self.mode = rospy.get_param("~dispatch_mode", "multirobot")
        self.kb = rospy.get_param("~knowledge_base", "rosplan_knowledge_base").rstrip("/")
        if not self.kb.startswith("/"):
            self.kb = "/" + self.kb
        self.domain_path = rospy.get_param("~domain_path", "")
        self.late_tolerance = float(rospy.get_param("~late_tolerance", 1.0))
        self.timeout_factor = float(rospy.get_param("~action_timeout_factor", 2.0))
        self.apply_effects = bool(rospy.get_param("~apply_effects", False))
        self.rate = float(rospy.get_param("~rate", 20.0))
        self.domain = load_domain(self.domain_path) if self.domain_path else None
        self.lock = threading.RLock()
        self.plan, self.graph, self.core = None, None, None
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
        rospy.loginfo("rosplan_plan_dispatcher: mode %s, knowledge base %s, apply_effects %s",
                      self.mode, self.kb, self.apply_effects)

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
            code = fb.status_code(msg.status)
            if self.apply_effects and 0 <= msg.action_id < len(core.items) and code in (
                    fb.ENABLED, fb.SUCCEEDED) and core.records[msg.action_id].status in (
                    "dispatched", "executing"):
                self.apply(core.items[msg.action_id], "at_start" if code == fb.ENABLED else "at_end")
            self.knowledge.invalidate()
            core.feedback(msg.action_id, msg.status, plan_id=msg.plan_id)

    def apply(self, item, when):
        try:
            req = effect_updates(self.domain, item.action, when, self.knowledge.state(), item.step.duration)
            if req.knowledge and not self.update_array(req).success:
                rospy.logerr("knowledge base refused the %s effects of action %d", when,
                             item.action_id)
        except (rospy.ServiceException, ValueError) as e:
            rospy.logerr("cannot apply the %s effects of action %d: %s", when, item.action_id, e)

    def publish(self, item, plan_id):
        msg = ActionDispatch(action_id=item.action_id, plan_id=plan_id, name=item.step.name,
                             duration=item.step.duration, dispatch_time=item.step.start)
        msg.parameters = list(self.plan_parameters[item.action_id])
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
            return None, "param ~domain_path is not set"
        steps = steps_from_plan(self.plan)
        objects = PlanObjects(self.domain, steps)
        try:
            items = [PlanItem(i, s, ground_action(self.domain, objects, s.name, s.args))
                     for i, s in enumerate(steps)]
        except ValueError as e:
            return None, "plan does not fit the domain: %s" % e
        precedences = None
        if self.mode == "graph":
            if self.graph is None:
                return None, "mode graph needs the plan graph (no EsterelPlan received)"
            precedences = precedences_from_esterel(self.graph)
        try:
            goal = self.knowledge.goal()
        except rospy.ServiceException as e:
            return None, "cannot read the goals: %s" % e
        plan_id = self.plan.plan[0].plan_id
        self.plan_parameters = [a.parameters for a in self.plan.plan]
        try:
            core = PlanDispatcher(items, self.mode, self.knowledge,
                                  lambda item: self.publish(item, plan_id), RosClock(),
                                  precedences=precedences, goal=goal,
                                  late_tolerance=self.late_tolerance,
                                  action_timeout_factor=self.timeout_factor, plan_id=plan_id,
                                  log=RosLog())
        except ValueError as e:
            return None, str(e)
        return core, ""

    def dispatch_plan(self, _req):
        with self.lock:
            if self.core is not None and not self.core.finished:
                rospy.logwarn("dispatch_plan: a plan is already being dispatched")
                return DispatchServiceResponse(False, False)
            core, why = self.build_core()
            if core is None:
                rospy.logerr("dispatch_plan: %s", why)
                return DispatchServiceResponse(False, False)
            self.core = core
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
        ok = core.outcome == SUCCEEDED
        rospy.loginfo("dispatch_plan: %s%s", core.outcome, (" (%s)" % core.failure) if core.failure else "")
        self.last_failure = core.failure
        return DispatchServiceResponse(ok, ok and core.goal_achieved)


def main():
    rospy.init_node("rosplan_plan_dispatcher")
    DispatcherNode()
    rospy.spin()
