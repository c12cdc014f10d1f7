"""What the plan dispatcher watches around the core: which interfaces serve which robot, whose
feedback counts, who refused an action and why, the liveness of the interfaces running actions
and of ~required_nodes, and the check that every action of a plan has a live interface before
anything is dispatched (dispatch/interfaces.py decides; this asks the master). Every method but
missing_interfaces and interface_offers runs under the dispatcher's lock; those two call the
master and run outside it.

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
import time
from typing import Any, Callable, Dict, List, Optional, Set, Tuple

import rosgraph
import rospy

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.actions.feedback import Feedback
from rosplan_multirobot.dispatch import PlanDispatcher, PlanItem
from rosplan_multirobot.dispatch.dispatcher import SUCCEEDED, FailureKind
from rosplan_multirobot.dispatch.effects import DispatcherEffects
from rosplan_multirobot.dispatch.feedback_source import FeedbackSources
from rosplan_multirobot.dispatch.interfaces import Offer, missing_text, offers_from_graph, unserved
from rosplan_multirobot.dispatch.plan import ActionStatus
from rosplan_multirobot.ros.adapters.dispatcher_params import DispatcherParams
from rosplan_multirobot.ros.adapters.liveness import NodeState, NodeWatch, ping
from rosplan_multirobot.ros.adapters.log_limit import WarningLimiter


class DispatchMonitor:
    def __init__(self, params: DispatcherParams, describe_params: Callable[[PlanItem], str]) -> None:
        self.params = params
        self.dispatch_topic, self.feedback_topic = params.dispatch_topic, params.feedback_topic
        self.describe_params = describe_params    # item -> its dispatch parameters as text
        self.watch = NodeWatch(params.liveness_period, params.liveness_timeout, params.liveness_ping_timeout)
        self.interfaces_of: Dict[str, Set[str]] = {}   # robot -> interface nodes seen for it (all plans)
        # whose feedback counts for which action (the plan it was built for)
        self.sources = FeedbackSources()
        self.sources_plan: Optional[int] = None
        self.feedback_warnings = WarningLimiter()
        self.lost_robots: List[str] = []
        self.new_plan()

    def new_plan(self) -> None:
        """Forget what arrived for the previous plan."""
        self.enabled_by: Dict[int, str] = {}      # action_id -> node that sent its ACTION_ENABLED
        self.robot_of: Dict[int, str] = {}        # action_id -> robot named in that feedback
        self.refusals: Dict[Tuple[int, int], List[Tuple[str, str, str]]] = {}
        self.warned: Set[int] = set()
        self.dispatched_at: Dict[int, float] = {}   # action_id -> wall time of its dispatch
        self.lost_robots = []

    # ------------------------------------------------------------ interfaces and feedback
    def note_interface(self, robot: str, node: str) -> None:
        nodes = self.interfaces_of.setdefault(robot, set())
        if len(nodes) < 16:
            nodes.add(node)
        self.sources.note_interface(robot, node)

    def on_refusal(self, msg: Any) -> None:
        if msg.robot and msg.interface:
            self.note_interface(msg.robot, msg.interface)
        seen = self.refusals.setdefault((msg.plan_id, msg.action_id), [])
        if len(seen) < 64:      # bounded: a fleet's interfaces, not a flood
            seen.append((msg.interface, msg.verdict, msg.reason[:200]))

    def refused_feedback(self, core: Optional[PlanDispatcher], msg: Any, code: Optional[Feedback],
                         sender: Optional[str]) -> str:
        """Why this feedback must not reach the core ('' when it may): no plan runs, garbage (an
        unknown status, an action the plan does not have) or a sender that is not the action's
        interface (dispatch/feedback_source.py). Refusals are logged, rate limited."""
        if core is None:
            self.feedback_warnings.warn("feedback %s for action %s from %s while no plan is "
                                        "dispatched: ignored", fb.status_text(msg.status),
                                        msg.action_id, sender or "?")
            return "no plan is dispatched"
        if code is None:
            why = fb.status_text(msg.status)
        elif msg.plan_id in (0, core.plan_id) and not 0 <= msg.action_id < len(core.items):
            why = "plan %d has no action %d" % (core.plan_id, msg.action_id)
        elif msg.plan_id in (0, core.plan_id):
            if self.sources_plan != core.plan_id:
                self.sources.new_plan()
                self.sources_plan = core.plan_id
            why = self.sources.refusal(msg.action_id, code, sender, core.items[msg.action_id].robot)
        else:
            return ""   # another plan's: the core and the effects' bookkeeping judge it
        if why:
            self.feedback_warnings.warn("refused feedback %s for action %s of plan %s from %s: %s",
                                        fb.status_text(msg.status), msg.action_id, msg.plan_id,
                                        sender or "?", why)
        return why

    def accept(self, core: PlanDispatcher, msg: Any, code: Optional[Feedback], sender: Optional[str],
               info: Dict[str, str]) -> None:
        """Feedback that reaches the core: its sender becomes the action's source and, for an
        ACTION_ENABLED, the node whose liveness the action's outcome depends on."""
        if msg.plan_id not in (0, core.plan_id):
            return
        self.sources.accept(msg.action_id, code, sender, core.items[msg.action_id].robot)
        if code == fb.ENABLED:
            node = sender or info.get("interface")    # the transport's word, not the message's own
            if node:
                self.enabled_by[msg.action_id] = node
            if info.get("robot"):
                self.robot_of[msg.action_id] = info["robot"]
                if node:
                    self.note_interface(info["robot"], node)

    # ------------------------------------------------------------ diagnosis
    def unaccepted(self, core: PlanDispatcher, item: PlanItem) -> str:
        """Who saw a dispatched action that nobody accepted, and why they refused it."""
        seen = self.refusals.get((core.plan_id, item.action_id), [])
        if seen:
            said = "; ".join("%s: %s (%s)" % (who, verdict, why) for who, verdict, why in seen)
        else:
            said = "no interface serving '%s' answered" % item.step.name
        return "parameters %s; %s" % (self.describe_params(item), said)

    def warn_unaccepted(self, core: PlanDispatcher) -> None:
        """Once per action: a warning when no interface has accepted it ~accept_warning wall
        seconds after its dispatch (acceptance takes wall time whatever the sim clock does)."""
        now = time.monotonic()
        for item in core.active_items():
            rec = core.records[item.action_id]
            sent = self.dispatched_at.get(item.action_id, now)
            if (rec.enable_time is None and item.action_id not in self.warned
                    and now - sent >= self.params.accept_warning):
                self.warned.add(item.action_id)
                rospy.logwarn("plan %d: %s not accepted after %.1f s: %s", core.plan_id,
                              core.describe(item), now - sent, self.unaccepted(core, item))

    def interface_offers(self) -> List[Offer]:
        """What the live action interfaces serve: the nodes the master lists as subscribers of
        the dispatch topic and publishers of the feedback topic, read through their private
        parameters."""
        publishers, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()

        def nodes(table: List[Any], topic: str) -> List[str]:
            return next((n for t, n in table if t == topic), [])

        def params_of(node: str) -> Dict[str, Any]:
            try:
                value = rospy.get_param(node, {})
            except (KeyError, rospy.ROSException):
                return {}
            return value if isinstance(value, dict) else {}
        return offers_from_graph(nodes(subscribers, self.dispatch_topic),
                                 nodes(publishers, self.feedback_topic), params_of,
                                 exclude=[rospy.get_name()])

    def missing_interfaces(self, core: PlanDispatcher) -> str:
        """'' when every action of the plan has a live interface serving its robot and operator
        (or the check is off, or cannot be made), else why the plan is not dispatched. Nodes
        still starting get ~interface_wait wall seconds."""
        if not self.params.check_interfaces or not core.items:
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
            if waited >= self.params.interface_wait or rospy.is_shutdown():
                return missing_text(missing, offers, waited)
            time.sleep(min(0.25, max(0.01, self.params.interface_wait - waited)))

    # ------------------------------------------------------------ liveness
    def dead_required_nodes(self) -> List[Tuple[str, str]]:
        """(node, why) for each node of ~required_nodes the watch has found dead."""
        dead = self.watch.dead()
        return [(node, dead[node]) for node in self.params.required_nodes if node in dead]

    def check_liveness(self, core: PlanDispatcher, effects: DispatcherEffects) -> None:
        """Dead interfaces fail their actions (their at-start effects undone); a dead required
        node aborts the plan."""
        for node, why in self.dead_required_nodes():
            core.abort(FailureKind.NODE_LOST, "required node %s is dead: %s" % (node, why))
            return
        dead = self.watch.dead()
        for action_id, node in list(self.enabled_by.items()):
            if node in dead and core.interface_lost(
                    action_id, "its interface %s is dead: %s" % (node, dead[node])):
                effects.restore_orphaned(core, action_id, node)
                robot = self.robot_of.get(action_id) or core.items[action_id].robot
                if robot and robot not in self.lost_robots:
                    self.lost_robots.append(robot)
        running = {self.enabled_by[i.action_id] for i in core.active_items()
                   if i.action_id in self.enabled_by}
        self.watch.watch(running | set(self.params.required_nodes))

    def note_lost_robots(self, core: PlanDispatcher) -> None:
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
            if not robot or robot in self.lost_robots:
                continue
            node = self.enabled_by.get(item.action_id)
            nodes = {node} if node else set(self.interfaces_of.get(robot, ()))
            answers = [ping(n) for n in sorted(nodes)]
            if answers and all(state == NodeState.DEAD for state, _ in answers):
                rospy.logwarn("plan %d: the interface(s) %s of %s (action %d) are gone: %s",
                              core.plan_id, ", ".join(sorted(nodes)), robot, item.action_id,
                              answers[0][1])
                self.lost_robots.append(robot)
