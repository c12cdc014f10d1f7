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

Replans learn (issue 26, dispatch/repeats.py): after a plan failed on an action at the robots, a
plan (read from ~plan_path) that holds that ground action again while the facts its cause names
are unchanged is not dispatched: the failed operator's static conditions grounded with its
arguments (e.g. connected pick_5_12 corr_w) are left out of the next problem (the problem
interface's ~excluded_facts, for that planning call only) and it is planned again, at most
~max_avoid (default 2) times; with no change left the repeat is dispatched again at most
~max_repeats (default 1) times per action (the robot in the way may move on), then the mission
ends naming the repeat. ~avoid_repeats false (or
~plan_path '') keeps the former behaviour. The changes are in the attempts' details and the
mission's answer.
"""
import threading
import time
from typing import List, Optional, Set, Tuple

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService, PlanningService, ProblemService
from rosplan_knowledge_msgs.srv import GetDomainOperatorService
from std_srvs.srv import Empty

from rosplan_multirobot.dispatch.ledger import ActionLedger
from rosplan_multirobot.dispatch.mission_loop import MissionLoop
from rosplan_multirobot.dispatch.repeats import Remembered, blocking_facts
from rosplan_multirobot.msg import MissionStatus
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.planning.plan_file import read_plan_file
from rosplan_multirobot.planning.readers import PlanReadError, read_plan_output
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, KnowledgeBaseError
from rosplan_multirobot.ros.adapters.liveness import NodeState, ping
from rosplan_multirobot.ros.adapters.sim_pause import SimulationPause
from rosplan_multirobot.ros.adapters.topics import absolute_name, private_name
from rosplan_multirobot.srv import DispatchReport, PlanningReport, RunMission, RunMissionResponse


def calling(name, srv_type, make_request, judge, wait=5.0):
    """A stage callable: call service `name`, (ok, detail) from the response; never raises."""
    proxy = rospy.ServiceProxy(name, srv_type)

    def call():
        try:
            proxy.wait_for_service(wait)
            return judge(proxy(make_request()))
        except (rospy.ROSException, rospy.ServiceException) as e:
            return False, "%s: %s" % (name, e)
    return call


class MissionNode:
    def __init__(self):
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
        self.robot_type = str(rospy.get_param("~robot_type", DEFAULT_VOCABULARY.robot_type))
        self.location_predicate = str(rospy.get_param("~location_predicate", DEFAULT_VOCABULARY.at))
        # the mission's robots by name (the scenario tool lists them): an untyped domain's robot
        # type is `object`, whose instances are not all robots
        self.robot_names = str(rospy.get_param("~robots", "")).split()
        self.excluded_facts: List[str] = []
        self.changed_predicates: Optional[Set[str]] = None   # read once per mission
        self.parse = calling(parser, ParsingService, lambda: ParsingService._request_class(plan_path),
                             lambda r: (r.plan_parsed, "" if r.plan_parsed else
                                        "plan not parsed (see the parsing interface's log)"))
        self.dispatch_proxy = rospy.ServiceProxy(dispatcher + "/dispatch_plan", DispatchService)
        self.report_proxy = rospy.ServiceProxy(dispatcher + "/dispatch_report", DispatchReport)
        self.cancel_proxy = rospy.ServiceProxy(dispatcher + "/cancel_dispatch", Empty)
        self.knowledge = KnowledgeBaseClient(self.kb, timeout=10.0)
        self.status = rospy.Publisher("~status", MissionStatus, queue_size=10, latch=True)
        self.busy = threading.Lock()
        self.replans = 0
        self.lost_robots = set()
        # wall seconds: a cancelled goto restores robot_at and its reservations through
        # service calls, which take wall time whatever the simulator's speed
        self.cancel_wait = float(rospy.get_param("~cancel_wait", 5.0))
        self.ledger = ActionLedger()
        self.ledger_lock = threading.Lock()
        rospy.Subscriber(private_name("action_dispatch_topic", "/kcl_rosplan/action_dispatch"),
                         ActionDispatch, self.on_dispatch, queue_size=200)
        rospy.Subscriber(private_name("action_feedback_topic", "/kcl_rosplan/action_feedback"),
                         ActionFeedback, self.on_feedback, queue_size=200)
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

    def plan(self):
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

    def dispatch(self):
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

    def dead_required_nodes(self, attempt):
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

    def on_dispatch(self, msg):
        with self.ledger_lock:
            self.ledger.on_dispatch(msg.plan_id, msg.action_id, msg.name)

    def on_feedback(self, msg):
        with self.ledger_lock:
            self.ledger.on_feedback(msg.plan_id, msg.action_id, msg.status)

    def exclude(self, robots):
        rospy.set_param(self.problem_node + "/excluded_objects", sorted(robots))

    # ------------------------------------------------------------ repeats (issue 26)
    def plan_actions(self):
        """The ground actions of the plan just parsed (None when the file cannot be read: the
        plan is then not checked, as before)."""
        try:
            text = read_plan_file(self.plan_path, 16 * 1024 * 1024)
            return [(line.name,) + line.args for line in read_plan_output(text)]
        except PlanReadError as e:
            rospy.logwarn("mission: cannot read the plan to check it for repeats: %s", e)
            return None

    def facts(self):
        try:
            return frozenset(tuple(w.lower() for w in f) for f in self.knowledge.state().facts)
        except KnowledgeBaseError as e:
            rospy.logwarn("mission: cannot read the state to judge a repeated failure: %s", e)
            return None

    def _changed(self):
        """Every predicate some operator's effects name (the others are static)."""
        if self.changed_predicates is None:
            names = [f.name for f in self.knowledge.call("domain/operators",
                                                         GetDomainOperatorService).operators]
            changed: Set[str] = set()
            for name in names:
                op = self.knowledge.operator(name)
                if op is not None:
                    changed.update(n for n, _ in op.start_add + op.start_del + op.end_add + op.end_del)
            self.changed_predicates = {n.lower() for n in changed}
        return self.changed_predicates

    def avoid(self, repeat: Remembered, n: int) -> str:
        """Leave one more static condition of the repeated action out of the next problem:
        generic (any domain whose operator has one), it forbids exactly what failed, and the
        knowledge base keeps the fact. A planner seed was not chosen: the default portfolio's
        deterministic member usually wins, and a request may not change the command line."""
        action = repeat.failure.action
        try:
            op = self.knowledge.operator(action[0])
            facts = self.facts()
            if op is None or facts is None:
                return ""
            conditions = [c for when in op.conditions.values() for c in when]
            candidates = blocking_facts(op.parameters, conditions, self._changed(), action, facts)
        except (KnowledgeBaseError, rospy.ROSException, rospy.ServiceException) as e:
            rospy.logwarn("mission: no change to avoid repeating %s: %s", " ".join(action), e)
            return ""
        fresh = [" ".join(f) for f in candidates if " ".join(f) not in self.excluded_facts]
        if not fresh:
            return ""
        self.excluded_facts.append(fresh[0])
        rospy.set_param(self.problem_node + "/excluded_facts", list(self.excluded_facts))
        rospy.logwarn("mission: plan repeats %s, which failed (%s): planning again without (%s)",
                      " ".join(action), repeat.failure.cause, fresh[0])
        return "without (%s) in the problem" % fresh[0]

    def restore(self):
        self.excluded_facts = []
        rospy.set_param(self.problem_node + "/excluded_facts", [])

    def settle(self):
        """Before replanning: wait up to ~cancel_wait for every action of the failed (latest)
        plan to end (older plans' leftovers, a dead robot's action, do not count), then leave
        out of the problem the robots whose interfaces died and the robots at no waypoint (a
        failed goto's recovery could not drive them to one: without a location the planner
        cannot use them, and LPG refuses the whole problem). Returns what it left out ('' for
        nothing), named in the next attempt."""
        end = time.time() + self.cancel_wait
        while not rospy.is_shutdown():
            with self.ledger_lock:
                left = self.ledger.unfinished(self.ledger.latest_plan)
            if not left:
                break
            if time.time() >= end:
                rospy.logwarn("mission: replanning while %s (plan, action) still run: no "
                              "feedback within %.1f s of the cancel", left, self.cancel_wait)
                break
            time.sleep(0.05)
        notes = []
        if self.lost_robots:
            notes.append("planned without %s (their action interfaces are dead)"
                         % ", ".join(sorted(self.lost_robots)))
        nowhere = sorted(self.unlocated_robots() - self.lost_robots)
        if nowhere:
            notes.append("planned without %s: at no waypoint (no %s fact; the failed goto could "
                         "not drive %s to one)" % (", ".join(nowhere), self.location_predicate,
                                                   "them" if len(nowhere) > 1 else "it"))
        if notes:
            rospy.logwarn("mission: %s", "; ".join(notes))
        self.exclude(self.lost_robots | set(nowhere))
        return "; ".join(notes)

    def unlocated_robots(self):
        """The robots (~robots, else the instances of ~robot_type) that no ~location_predicate
        fact places; none when the knowledge base cannot tell or the domain has no such predicate."""
        try:
            robots = set(self.robot_names) or set(self.knowledge.instances_of(self.robot_type))
            if not robots:
                return set()
            placed = {f[1] for f in self.knowledge.facts(self.location_predicate) if len(f) > 1}
        except KnowledgeBaseError as e:
            rospy.logwarn("mission: cannot tell which robots are at a waypoint: %s", e)
            return set()
        if not placed:
            return set()        # no location facts at all: not this domain's vocabulary
        return robots - placed

    def report(self, attempt, final):
        self.status.publish(MissionStatus(attempt=attempt.number, stage=attempt.stage,
                                          ok=attempt.ok, goal_achieved=attempt.goal_achieved,
                                          final=final, replans=attempt.number,
                                          detail=attempt.detail))
        log = rospy.loginfo if attempt.ok else rospy.logwarn
        log("mission attempt %d: %s (%s)", attempt.number, attempt.stage, attempt.detail)

    def run_mission(self, _req):
        if not self.busy.acquire(blocking=False):
            return RunMissionResponse(False, False, 0, "a mission is already running")
        try:
            self.lost_robots = set()
            self.exclude([])
            self.restore()
            self.changed_predicates = None
            loop = MissionLoop(self.generate, self.sim_pause.around(self.plan), self.parse, self.dispatch,
                               max_replans=self.max_replans, report=self.report,
                               cancelled=rospy.is_shutdown, settle=self.settle,
                               goal_holds=self.goal_holds, stop=self.dead_required_nodes,
                               plan_actions=self.plan_actions if self.avoid_repeats else None,
                               state=self.facts, avoid=self.avoid, restore=self.restore,
                               max_avoid=self.max_avoid, max_repeats=self.max_repeats)
            result = loop.run()
            detail = result.last.detail if result.last else "not started"
            earlier = [c for a in result.attempts[:-1] for c in a.changes]
            if earlier:   # the last attempt's detail names its own changes
                detail = "%s (replans changed: %s)" % (detail, "; ".join(earlier))
            return RunMissionResponse(result.succeeded, result.goal_achieved, result.replans, detail)
        finally:
            self.busy.release()


def main():
    rospy.init_node("rosplan_mission")
    MissionNode()
    rospy.spin()
