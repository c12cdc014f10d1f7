"""Goal orders of rosplan_mission (issue 30; the rules: dispatch/goal_stream.py and
dispatch/goal_rounds.py): service ~add_goals (AddGoals) and the actionlib action ~add_goals
(AddGoalsAction, one goal per order, its result when the order is achieved or failed), every
order's state in ~status (MissionStatus.goals).

A worker thread plans the queued orders, one round at a time, whenever no ~run_mission call runs
(a mission pursues the knowledge base's goals, which a round replaces): into the plan being
dispatched through the dispatcher's ~projection and ~splice_plan, or as a plan of its own,
dispatched on a thread of this node. Orders are closed from the knowledge base's state (all
their facts hold: achieved; the deadline passed: failed) at every action feedback and at least
every ~goal_check_period wall seconds, when goals added to the knowledge base by anyone else
(its update services) are also taken as one order; the orders of a plan that ended without achieving them go
back to the queue with the dispatcher's reason, at most ~max_goal_attempts plans each.
The simulation is not paused while a round plans (~run_mission pauses it): the fleet works on.
~splice_goals false (the baseline of `make bench-lifelong`): orders that arrive while a plan
runs wait for it to end, then are planned together from the state it left.
"""
import threading
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Set, Tuple

import actionlib
import rosgraph
import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.dispatch.goal_rounds import GoalRounds, Projection, RoundStages, Splice, fact_checker
from rosplan_multirobot.dispatch.goal_stream import OPEN, GoalOrder, GoalRequestError, GoalState, GoalStream
from rosplan_multirobot.knowledge.base import UpdateOp, fact_update
from rosplan_multirobot.msg import AddGoalsAction, AddGoalsFeedback, AddGoalsResult
from rosplan_multirobot.msg import GoalOrder as GoalOrderMsg
from rosplan_multirobot.pddl.state import atom_text
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseError
from rosplan_multirobot.ros.adapters.kb_snapshot import snapshot
from rosplan_multirobot.ros.adapters.topics import plan_id_param, private_name
from rosplan_multirobot.srv import AddGoals, AddGoalsResponse, PlanProjection, SplicePlan

# how long a started dispatch may take to show as running before the round gives up on it
DISPATCH_START_WAIT = 10.0


def atom_of(fact: str) -> Tuple[str, ...]:
    return tuple(fact.strip().strip("()").split())


def order_msg(o: GoalOrder) -> Any:
    return GoalOrderMsg(id=o.id, goals=list(o.facts), priority=o.priority, state=o.state.value,
                        reason=o.reason, plan=-1 if o.plan is None else o.plan, attempts=o.attempts,
                        received=o.received, deadline=o.deadline or 0.0, finished=o.finished or 0.0)


class MissionGoals:
    def __init__(self, node: Any) -> None:
        self.node = node        # the MissionNode: its stages, knowledge base, status and lock
        self.stream = GoalStream(clock=rospy.get_time, check=self._check,
                                 max_attempts=int(rospy.get_param("~max_goal_attempts", 3)))
        self.period = float(rospy.get_param("~goal_check_period", 0.5))
        self.splice_goals = bool(rospy.get_param("~splice_goals", True))
        self.plan_id_param = plan_id_param(rospy.get_param(
            "~plan_topic", "/rosplan_parsing_interface/complete_plan"))
        self.projection_proxy = rospy.ServiceProxy(node.dispatcher + "/projection", PlanProjection)
        self.splice_proxy = rospy.ServiceProxy(node.dispatcher + "/splice_plan", SplicePlan)
        self.wake = threading.Event()
        self.adding = threading.Lock()
        self._checker: Optional[Callable[[str], str]] = None
        # the knowledge base's goal facts as last seen or set here: a goal added to it by
        # anyone else after that is adopted as an order (None: not read yet)
        self.known_goals: Optional[Set[str]] = None
        self.dispatching: Optional[threading.Thread] = None
        self.handles: Dict[int, Any] = {}        # order id -> its actionlib goal handle
        self.reported: Dict[int, str] = {}       # order id -> the state last published
        self.rounds = GoalRounds(self.stream, RoundStages(
            project=self.project, set_goals=self.set_goals, assume=self.assume,
            generate=node.generate, plan=node.plan, parse=node.parse,
            splice=self.splice, dispatch=self.dispatch, ready=self.ready, robots=self.robots,
            exclude=node.changes.exclude), log=rospy.loginfo)
        self.dispatched: Dict[Tuple[int, int], Tuple[str, Dict[str, str]]] = {}
        self.operators: Dict[str, Any] = {}      # name -> OperatorEffects (None: unknown)
        rospy.Subscriber(private_name("action_dispatch_topic", "/kcl_rosplan/action_dispatch"),
                         ActionDispatch, self.on_dispatch, queue_size=500)
        rospy.Subscriber(private_name("action_feedback_topic", "/kcl_rosplan/action_feedback"),
                         ActionFeedback, self.on_feedback, queue_size=500)
        rospy.Service("~add_goals", AddGoals, self.add_goals)
        self.action = actionlib.ActionServer(rospy.get_name() + "/add_goals", AddGoalsAction,
                                             self.on_goal, self.on_cancel, auto_start=False)
        self.action.start()
        threading.Thread(target=self.work, name="goal_orders", daemon=True).start()

    # ------------------------------------------------------------ requests
    def _check(self, text: str) -> str:
        """One fact of the request being added, against the knowledge base as it was read once
        for that request (a 1,000-fact order reads it once, not 1,000 times)."""
        if self._checker is None:
            try:
                domain, objects = snapshot(self.node.knowledge)[:2]
            except KnowledgeBaseError as e:
                raise ValueError("cannot read the knowledge base to check it: %s" % e) from None
            self._checker = fact_checker(domain, objects)
        return self._checker(text)

    def _add(self, goals: Sequence[str], priority: int, deadline: float) -> GoalOrder:
        if deadline < 0 or deadline != deadline:
            raise GoalRequestError("deadline: seconds from now, 0 for none, got %r" % deadline)
        with self.adding:     # requests come on threads of their own: one at a time, each checked whole
            self._checker = None
            order = self.stream.add(list(goals), int(priority), float(deadline) if deadline else None)
        rospy.loginfo("goal order %d: %s (priority %d%s)", order.id, " ".join(order.facts), order.priority,
                      ", deadline %.1f s" % deadline if deadline else "")
        self.publish()
        self.wake.set()
        return order

    def add_goals(self, req: Any) -> Any:
        try:
            order = self._add(req.goals, req.priority, req.deadline)
        except GoalRequestError as e:
            rospy.logwarn("add_goals refused: %s", e)
            return AddGoalsResponse(False, 0, str(e))
        return AddGoalsResponse(True, order.id, "")

    def on_goal(self, handle: Any) -> None:
        goal = handle.get_goal()
        try:
            order = self._add(goal.goals, goal.priority, goal.deadline)
        except GoalRequestError as e:
            handle.set_rejected(AddGoalsResult(id=0, achieved=False, state="refused", reason=str(e)), str(e))
            return
        handle.set_accepted()
        self.handles[order.id] = handle
        self._follow(order)

    def on_cancel(self, handle: Any) -> None:
        for order_id, h in list(self.handles.items()):
            if h == handle:
                o = self.stream.get(order_id)
                self.handles.pop(order_id, None)
                handle.set_canceled(AddGoalsResult(id=o.id, achieved=False, state=o.state.value,
                                                   reason="no longer followed; the order stays"))

    # ------------------------------------------------------------ facts the actions make
    def on_dispatch(self, msg: Any) -> None:
        if msg.name != "cancel_action":
            self.dispatched[(msg.plan_id, msg.action_id)] = (
                msg.name, {kv.key: kv.value for kv in msg.parameters})

    def on_feedback(self, msg: Any) -> None:
        """An action's success: its at-end add effects hold now (the interface wrote them
        before it answered), if only until the robot's next action starts."""
        if fb.status_code(msg.status) != fb.SUCCEEDED or not self.stream.status():
            return
        action = self.dispatched.get((msg.plan_id, msg.action_id))
        if action is None:
            return
        name, params = action
        if name not in self.operators:
            try:
                self.operators[name] = self.node.knowledge.operator(name)
            except KnowledgeBaseError as e:
                rospy.logwarn("goal orders: no effects of %s: %s", name, e)
                return
        op = self.operators[name]
        if op is None:
            return
        self.stream.reach("(%s)" % " ".join([predicate] + [params.get(k.lstrip("?"), k) for k in keys])
                          for predicate, keys in op.end_add)
        self.wake.set()

    # ------------------------------------------------------------ the worker
    def work(self) -> None:
        while not rospy.is_shutdown():
            self.wake.wait(self.period)
            self.wake.clear()
            try:
                self.refresh()
                waiting = not self.splice_goals and self.dispatching is not None and self.dispatching.is_alive()
                if self.stream.queued() and not waiting and not self.node.busy.locked():
                    with self.node.busy:
                        self.rounds.run()
                    self.assume([], [])
                    self.node.changes.exclude([])
                    self.publish()
            except Exception as e:   # the worker must outlive one bad round
                rospy.logerr("goal orders: round failed: %s", e)

    def adopt_kb_goals(self, literals: Optional[Sequence[Any]] = None) -> None:
        """Goals added to the knowledge base since it was last read become one order (its
        goal updates count as orders); those there when the node started are ~run_mission's."""
        try:
            current = {atom_text(atom) for positive, atom in (
                self.node.knowledge.goal_literals() if literals is None else literals) if positive}
        except KnowledgeBaseError as e:
            rospy.logwarn_throttle(10.0, "goal orders: cannot read the goals: %s" % e)
            return
        if self.known_goals is None:
            self.known_goals = current
            return
        new = sorted(current - self.known_goals - {f for o in self.orders() if o.state in OPEN for f in o.facts})
        self.known_goals = current
        if new:
            try:
                order = self._add(new, 0, 0.0)
                rospy.loginfo("goal orders: goals added to the knowledge base became order %d", order.id)
            except GoalRequestError as e:
                rospy.logwarn("goal orders: goals added to the knowledge base not taken: %s", e)

    def refresh(self) -> None:
        open_orders = [o for o in self.stream.status() if o["state"] in [s.value for s in OPEN]]
        if not open_orders:
            return
        try:
            facts = {tuple(w.lower() for w in f) for f in self.node.knowledge.state().facts}
        except KnowledgeBaseError as e:
            rospy.logwarn_throttle(10.0, "goal orders: cannot read the state: %s" % e)
            return
        if self.stream.refresh(lambda f: tuple(w.lower() for w in atom_of(f)) in facts):
            self.publish()

    def publish(self) -> None:
        """~status with every order, and each followed order's feedback or result on a change."""
        orders = self.orders()
        self.node.publish_goals([order_msg(o) for o in orders])
        for o in orders:
            if self.reported.get(o.id) != o.state.value:
                self.reported[o.id] = o.state.value
                self._follow(o)

    def _follow(self, o: GoalOrder) -> None:
        handle = self.handles.get(o.id)
        if handle is None:
            return
        if o.state in OPEN:
            handle.publish_feedback(AddGoalsFeedback(id=o.id, state=o.state.value, reason=o.reason))
            return
        result = AddGoalsResult(id=o.id, achieved=o.state is GoalState.ACHIEVED, state=o.state.value,
                                reason=o.reason)
        self.handles.pop(o.id, None)
        (handle.set_succeeded if o.state is GoalState.ACHIEVED else handle.set_aborted)(result, o.reason)

    # ------------------------------------------------------------ the round's stages
    def ready(self) -> str:
        """Which service of the pipeline is not up ('' when all are): a round then waits."""
        names = self.node.stage_services + [self.node.dispatch_proxy.resolved_name,
                                            self.projection_proxy.resolved_name, self.splice_proxy.resolved_name]
        master = rosgraph.Master(rospy.get_name())
        down = []
        for name in names:
            try:
                master.lookupService(name)
            except (rosgraph.MasterError, OSError):
                down.append(name)
        return "%s not up" % ", ".join(down) if down else ""

    def project(self) -> Projection:
        try:
            self.projection_proxy.wait_for_service(5.0)
            r = self.projection_proxy()
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logwarn("goal orders: no projection: %s", e)
            return Projection(False)
        return Projection(r.running, r.plan_id, list(r.added), list(r.deleted), list(r.busy_robots))

    def robots(self) -> List[str]:
        """The mission's robots: ~robots, else the instances of ~robot_type."""
        names = list(self.node.changes.robot_names)
        if names:
            return names
        try:
            return list(self.node.knowledge.instances_of(self.node.changes.robot_type))
        except KnowledgeBaseError:
            return []

    def set_goals(self, facts: Sequence[str]) -> Tuple[bool, str]:
        kb = self.node.knowledge
        try:
            literals = kb.goal_literals()
            self.adopt_kb_goals(literals)     # none added meanwhile is lost by the removal
            updates = [fact_update(UpdateOp.REMOVE_GOAL, atom, kb.predicate_parameters(atom[0]))
                       for positive, atom in literals if positive]
            updates += [fact_update(UpdateOp.ADD_GOAL, atom_of(f), kb.predicate_parameters(atom_of(f)[0]))
                        for f in facts]
            kb.apply_all(updates)
        except (KnowledgeBaseError, ValueError) as e:
            return False, str(e)
        self.known_goals = set(facts)
        return True, ""

    def assume(self, added: Sequence[str], deleted: Sequence[str]) -> None:
        rospy.set_param(self.node.problem_node + "/assumed_facts", list(added))
        rospy.set_param(self.node.problem_node + "/excluded_facts", list(deleted))

    def splice(self) -> Splice:
        try:
            self.splice_proxy.wait_for_service(5.0)
            r = self.splice_proxy()
        except (rospy.ROSException, rospy.ServiceException) as e:
            return Splice(False, 0, str(e))
        return Splice(r.success, r.plan_id, r.detail)

    def dispatch(self) -> Tuple[bool, int, str]:
        """Start dispatching the plan just parsed on a thread; (started, its id, why not)."""
        if self.dispatching is not None and self.dispatching.is_alive():
            return False, 0, "the previous plan's dispatch has not returned"
        plan_id = int(rospy.get_param(self.plan_id_param, 0) or 0)
        self.dispatching = threading.Thread(target=self._dispatch, args=(plan_id,), daemon=True)
        self.dispatching.start()
        deadline = time.monotonic() + DISPATCH_START_WAIT
        while time.monotonic() < deadline and self.dispatching.is_alive():
            if self.project().running:
                return True, plan_id, ""
            time.sleep(0.05)
        if not self.dispatching.is_alive():
            return True, plan_id, ""      # it ran already: its end requeues what it left open
        return False, 0, "the dispatcher did not start plan %d within %.0f s" % (plan_id, DISPATCH_START_WAIT)

    def _dispatch(self, plan_id: int) -> None:
        success, goal, detail = self.node.dispatch()
        self.refresh()
        reason = detail if not success else "plan %d ended without achieving it" % plan_id
        back = [o for o in self.stream.requeue(plan_id, reason) if o.state in OPEN]
        rospy.loginfo("goal orders: plan %d ended (%s)%s", plan_id, detail or "succeeded",
                      "; orders %s queued again" % ", ".join(str(o.id) for o in back) if back else "")
        self.publish()
        self.wake.set()

    def orders(self) -> List[GoalOrder]:
        return [self.stream.get(int(str(d["id"]))) for d in self.stream.status()]

    def active(self) -> str:
        """Why a ~run_mission call must wait ('' when it need not): open orders, or their plan."""
        open_orders = [o.id for o in self.orders() if o.state in OPEN]
        if open_orders:
            return "goal orders %s are open (see ~status)" % ", ".join(map(str, open_orders))
        if self.dispatching is not None and self.dispatching.is_alive():
            return "the goal orders' plan is still being dispatched"
        return ""
