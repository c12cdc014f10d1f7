"""ROS glue of the mission loop (dispatch/mission_loop.py): node `rosplan_mission`.

Service ~run_mission (RunMission) chains the upstream services; every attempt is published on the
latched topic ~status (MissionStatus), whose detail (and the service's) carries the reason the
stage gave: the planner's result_status, the dispatcher's ~dispatch_report reason.

- Before each attempt the goal is checked against the knowledge base (state/goals, query_state):
  a goal that already holds ends the mission successfully without calling the planner.
- Planning calls ~planning_service (default /rosplan_planner_interface/planning_server_params),
  then the planner's ~planning_report, which says how the plan was found (a fallback planner,
  and why) or why there is none.
- A robot whose action interface the dispatcher found dead is left out of the next problems
  (the problem interface's ~excluded_objects); a goal that needs it fails with that reason.
- After a failed dispatch, a dead node of the dispatcher's ~required_nodes (the simulator, nav)
  ends the mission with the dispatcher's reason: the dispatcher dispatches no plan while it is
  dead, so a replan could only bury that reason under another.

Params: ~max_replans, ~plan_path (the planner's plan file, given to parse_plan_from_file), the
typed services' names (~problem_service, ~planning_service, ~parsing_service), ~dispatcher, ~knowledge_base, ~cancel_wait: after a failed
plan, wall seconds to wait for the feedback of the actions the dispatcher cancelled before the
problem is regenerated (0: do not wait), ~simulator: the simulator whose physics is paused while
the planner runs (default /bullet_sim, '' never pauses; see ros/adapters/sim_pause.py).

Goal orders that arrive while the fleet works: ~add_goals (ros/adapters/mission_goals.py).

Between attempts (ros/adapters/mission_replan.py): the robots it cannot plan for and, after a
repeated failure (issue 26, dispatch/repeats.py), static facts are left out of the next problem;
~max_avoid, ~max_repeats, ~avoid_repeats (false, or ~plan_path '': the former behaviour).
"""
import threading
from collections import Counter
from typing import Any, Callable, List, Set, Tuple

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService, PlanningService, ProblemService
from std_srvs.srv import Empty

from rosplan_multirobot.dispatch.mission_loop import MissionLoop
from rosplan_multirobot.msg import MissionStatus
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, KnowledgeBaseError
from rosplan_multirobot.ros.adapters.liveness import NodeState, ping
from rosplan_multirobot.ros.adapters.mission_goals import MissionGoals
from rosplan_multirobot.ros.adapters.mission_replan import ReplanChanges
from rosplan_multirobot.ros.adapters.sim_pause import SimulationPause
from rosplan_multirobot.ros.adapters.topics import absolute_name, private_name
from rosplan_multirobot.srv import DispatchReport, PlanningReport, RunMission, RunMissionResponse


def calling(name: str, srv_type: Any, make_request: Callable[[], Any], judge: Callable[[Any], Tuple[bool, str]],
            wait: float = 5.0) -> Callable[[], Tuple[bool, str]]:
    """A stage callable: call service `name`, (ok, detail) from the response; never raises."""
    proxy = rospy.ServiceProxy(name, srv_type)

    def call() -> Tuple[bool, str]:
        try:
            proxy.wait_for_service(wait)
            return judge(proxy(make_request()))
        except (rospy.ROSException, rospy.ServiceException) as e:
            return False, "%s: %s" % (name, e)
    return call


class MissionNode:
    def __init__(self) -> None:
        self.max_replans = int(rospy.get_param("~max_replans", 3))
        problem = rospy.get_param("~problem_service",
                                  "/rosplan_problem_interface/problem_generation_server_params")
        self.problem_node = rospy.names.namespace(problem).rstrip("/") or "/"
        parser = rospy.get_param("~parsing_service", "/rosplan_parsing_interface/parse_plan_from_file")
        dispatcher = rospy.get_param("~dispatcher", "/rosplan_plan_dispatcher")
        self.dispatcher = dispatcher
        self.kb = absolute_name(rospy.get_param("~knowledge_base", "rosplan_knowledge_base"))
        self.generate = calling(problem, ProblemService, lambda: ProblemService._request_class(),
                                lambda r: (r.problem_generated, "" if r.problem_generated else
                                           "no problem (see the problem interface's log)"))
        planner = rospy.get_param("~planning_service", "/rosplan_planner_interface/planning_server_params")
        self.planning_proxy = rospy.ServiceProxy(planner, PlanningService)
        self.planning_report = rospy.ServiceProxy(
            rospy.names.namespace(planner).rstrip("/") + "/planning_report", PlanningReport)
        # sim time stands still while the planner runs ('' for ~simulator: it never pauses)
        self.sim_pause = SimulationPause(rospy.get_param("~simulator", "/bullet_sim"))
        # The plan file the planner writes (<data_path>/plan.pddl): parsing it, rather than the
        # last planner_output the parser happened to receive, cannot pick up the previous plan
        # when parse_plan is called right after planning returns. "" = upstream's way.
        plan_path = rospy.get_param("~plan_path", "")
        self.plan_path = plan_path
        self.avoid_repeats = bool(rospy.get_param("~avoid_repeats", True)) and bool(plan_path)
        self.max_avoid = int(rospy.get_param("~max_avoid", 2))
        self.max_repeats = int(rospy.get_param("~max_repeats", 1))
        # what "a robot at a waypoint" is in the domain (robots at none are left out of replans)
        robot_type = str(rospy.get_param("~robot_type", DEFAULT_VOCABULARY.robot_type))
        location_predicate = str(rospy.get_param("~location_predicate", DEFAULT_VOCABULARY.at))
        robot_names = str(rospy.get_param("~robots", "")).split()
        self.parse = calling(parser, ParsingService, lambda: ParsingService._request_class(plan_path),
                             lambda r: (r.plan_parsed, "" if r.plan_parsed else
                                        "plan not parsed (see the parsing interface's log)"))
        self.dispatch_proxy = rospy.ServiceProxy(dispatcher + "/dispatch_plan", DispatchService)
        self.stage_services = [absolute_name(problem), absolute_name(planner), absolute_name(parser)]
        self.report_proxy = rospy.ServiceProxy(dispatcher + "/dispatch_report", DispatchReport)
        self.cancel_proxy = rospy.ServiceProxy(dispatcher + "/cancel_dispatch", Empty)
        self.knowledge = KnowledgeBaseClient(self.kb, timeout=10.0)
        self.status = rospy.Publisher("~status", MissionStatus, queue_size=10, latch=True)
        self.busy = threading.Lock()
        self.replans = 0
        self.lost_robots: Set[str] = set()
        self.changes = ReplanChanges(self.knowledge, self.problem_node, plan_path,
                                     float(rospy.get_param("~cancel_wait", 5.0)), robot_names,
                                     robot_type, location_predicate)
        rospy.Subscriber(private_name("action_dispatch_topic", "/kcl_rosplan/action_dispatch"),
                         ActionDispatch, self.on_dispatch, queue_size=200)
        rospy.Subscriber(private_name("action_feedback_topic", "/kcl_rosplan/action_feedback"),
                         ActionFeedback, self.on_feedback, queue_size=200)
        self.goal_msgs: List[Any] = []
        self.goals = MissionGoals(self)      # ~add_goals (service and action)
        # last: a caller may find the service as soon as it is advertised, and run_mission
        # reads self.goals
        rospy.Service("~run_mission", RunMission, self.run_mission)

    # ------------------------------------------------------------ stages
    def goal_holds(self) -> Tuple[bool, str]:
        """(True, why) when every goal of the knowledge base holds now; (False, '') otherwise or
        when the knowledge base cannot tell (the planner is asked then)."""
        try:
            goals = self.knowledge.goal_literals()
            if not goals:
                return True, "the knowledge base has no goal: nothing to plan"
            if all(self.knowledge.literals_hold(goals)):
                return True, "the goal already holds in the knowledge base: nothing to plan"
        except KnowledgeBaseError as e:
            rospy.logwarn("mission: cannot check the goal in %s: %s", self.kb, e)
        return False, ""

    def plan(self) -> Tuple[bool, str]:
        """(found, how or why not): planning_server_params, then the planner's report."""
        try:
            self.planning_proxy.wait_for_service(5.0)
            found = self.planning_proxy().plan_found
        except (rospy.ROSException, rospy.ServiceException) as e:
            return False, "%s: %s" % (self.planning_proxy.resolved_name, e)
        try:
            return found, self.planning_report().status
        except (rospy.ROSException, rospy.ServiceException):
            return found, "" if found else "no plan found"

    def dispatch(self) -> Tuple[bool, bool, str]:
        try:
            self.dispatch_proxy.wait_for_service(5.0)
            r = self.dispatch_proxy()
        except (rospy.ROSException, rospy.ServiceException) as e:
            return False, False, "dispatch_plan: %s" % e
        detail = ""
        try:
            report = self.report_proxy()
            detail = report.reason
            self.lost_robots.update(report.lost_robots)
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logwarn("mission: no dispatch report: %s", e)
        if not r.success and not detail:
            detail = "an action failed, timed out or found a false precondition"
        return r.success, r.goal_achieved, detail

    def dead_required_nodes(self, attempt: Any) -> str:
        """Why not to replan after `attempt`: the dispatcher's required nodes found dead."""
        if attempt.stage != "dispatch":
            return ""
        names = rospy.get_param(self.dispatcher + "/required_nodes", "")
        names = names.split() if isinstance(names, str) else [str(n) for n in names or []]
        dead = [absolute_name(n) for n in names if ping(absolute_name(n))[0] is NodeState.DEAD]
        if not dead:
            return ""
        many = len(dead) > 1
        return "required node%s %s %s still dead: no plan is dispatched while %s" % (
            "s" if many else "", ", ".join(dead), "are" if many else "is", "they are" if many else "it is")

    def on_dispatch(self, msg: Any) -> None:
        with self.changes.ledger_lock:
            self.changes.ledger.on_dispatch(msg.plan_id, msg.action_id, msg.name)

    def on_feedback(self, msg: Any) -> None:
        with self.changes.ledger_lock:
            self.changes.ledger.on_feedback(msg.plan_id, msg.action_id, msg.status)

    def report(self, attempt: Any, final: Any) -> None:
        self.status.publish(MissionStatus(attempt=attempt.number, stage=attempt.stage,
                                          ok=attempt.ok, goal_achieved=attempt.goal_achieved,
                                          final=final, replans=attempt.number,
                                          detail=attempt.detail, goals=self.goal_msgs))
        log = rospy.loginfo if attempt.ok else rospy.logwarn
        log("mission attempt %d: %s (%s)", attempt.number, attempt.stage, attempt.detail)

    def publish_goals(self, goals: List[Any]) -> None:
        """~status after a goal order changed: stage 'goals', its detail the orders by state."""
        self.goal_msgs = goals
        states = Counter(g.state for g in goals)
        self.status.publish(MissionStatus(stage="goals", ok="failed" not in states,
                                          goal_achieved=set(states) <= {"achieved"}, final=False,
                                          detail="goal orders: " + ", ".join(
                                              "%d %s" % (n, s) for s, n in sorted(states.items())),
                                          goals=goals))

    def run_mission(self, _req: Any) -> Any:
        why = self.goals.active()
        if why:
            return RunMissionResponse(False, False, 0, "not started: %s" % why)
        if not self.busy.acquire(blocking=False):
            return RunMissionResponse(False, False, 0, "a mission is already running")
        try:
            self.lost_robots = set()
            self.changes.new_mission()
            loop = MissionLoop(self.generate, self.sim_pause.around(self.plan), self.parse, self.dispatch,
                               max_replans=self.max_replans, report=self.report,
                               cancelled=rospy.is_shutdown,
                               settle=lambda: self.changes.settle(self.lost_robots),
                               goal_holds=self.goal_holds, stop=self.dead_required_nodes,
                               plan_actions=self.changes.plan_actions if self.avoid_repeats else None,
                               state=self.changes.facts, avoid=self.changes.avoid,
                               restore=self.changes.restore,
                               max_avoid=self.max_avoid, max_repeats=self.max_repeats)
            result = loop.run()
            detail = result.last.detail if result.last else "not started"
            earlier = [c for a in result.attempts[:-1] for c in a.changes]
            if earlier:   # the last attempt's detail names its own changes
                detail = "%s (replans changed: %s)" % (detail, "; ".join(earlier))
            return RunMissionResponse(result.succeeded, result.goal_achieved, result.replans, detail)
        finally:
            self.busy.release()


def main() -> None:
    rospy.init_node("rosplan_mission")
    MissionNode()
    rospy.spin()
