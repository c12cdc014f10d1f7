"""ROS glue of the mission loop (dispatch/mission_loop.py): node `rosplan_mission`.

Service ~run_mission (RunMission) chains the upstream services; every attempt is published on the
latched topic ~status (MissionStatus). Params: ~max_replans, ~plan_path (the planner's plan file,
given to parse_plan_from_file), the typed services' names (~problem_service,
~planning_service, ~parsing_service: problem_generation_server_params, planning_server_params,
parse_plan_from_file by default), ~dispatcher, ~cancel_wait: after a failed plan, wall seconds to wait for the feedback of the
actions the dispatcher cancelled before the problem is regenerated (0: do not wait).
"""
import threading
import time

import rospy
from std_srvs.srv import Empty

from rosplan_multirobot.dispatch.ledger import ActionLedger
from rosplan_multirobot.dispatch.mission_loop import MissionLoop
from rosplan_multirobot.msg import ActionDispatch, ActionFeedback, MissionStatus
from rosplan_multirobot.srv import (
    DispatchService,
    ParsingService,
    PlanningService,
    ProblemService,
    RunMission,
    RunMissionResponse,
)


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
        planner = rospy.get_param("~planning_service", "/rosplan_planner_interface/planning_server_params")
        parser = rospy.get_param("~parsing_service", "/rosplan_parsing_interface/parse_plan_from_file")
        dispatcher = rospy.get_param("~dispatcher", "/rosplan_plan_dispatcher")
        self.generate = calling(problem, ProblemService, lambda: ProblemService._request_class(),
                                lambda r: (r.problem_generated, "" if r.problem_generated else "no problem"))
        self.plan = calling(planner, PlanningService, lambda: PlanningService._request_class(),
                            lambda r: (r.plan_found, "" if r.plan_found else "no plan found"))
        # The plan file the planner writes (<data_path>/plan.pddl): parsing it, rather than the
        # last planner_output the parser happened to receive, cannot pick up the previous plan
        # when parse_plan is called right after planning_server returns. "" = upstream's way.
        plan_path = rospy.get_param("~plan_path", "")
        self.parse = calling(parser, ParsingService, lambda: ParsingService._request_class(plan_path),
                             lambda r: (r.plan_parsed, "" if r.plan_parsed else "plan not parsed"))
        self.dispatch_proxy = rospy.ServiceProxy(dispatcher + "/dispatch_plan", DispatchService)
        self.cancel_proxy = rospy.ServiceProxy(dispatcher + "/cancel_dispatch", Empty)
        self.status = rospy.Publisher("~status", MissionStatus, queue_size=10, latch=True)
        self.busy = threading.Lock()
        self.replans = 0
        # wall seconds: a cancelled goto restores robot_at and its reservations through
        # service calls, which take wall time whatever the simulator's speed
        self.cancel_wait = float(rospy.get_param("~cancel_wait", 5.0))
        self.ledger = ActionLedger()
        self.ledger_lock = threading.Lock()
        rospy.Subscriber(rospy.get_param("~action_dispatch_topic", "/kcl_rosplan/action_dispatch"),
                         ActionDispatch, self.on_dispatch, queue_size=200)
        rospy.Subscriber(rospy.get_param("~action_feedback_topic", "/kcl_rosplan/action_feedback"),
                         ActionFeedback, self.on_feedback, queue_size=200)
        rospy.Service("~run_mission", RunMission, self.run_mission)

    def dispatch(self):
        try:
            self.dispatch_proxy.wait_for_service(5.0)
            r = self.dispatch_proxy()
        except (rospy.ROSException, rospy.ServiceException) as e:
            return False, False, "dispatch_plan: %s" % e
        detail = "" if r.success else "an action failed, timed out or found a false precondition"
        return r.success, r.goal_achieved, detail

    def on_dispatch(self, msg):
        with self.ledger_lock:
            self.ledger.on_dispatch(msg.plan_id, msg.action_id, msg.name)

    def on_feedback(self, msg):
        with self.ledger_lock:
            self.ledger.on_feedback(msg.plan_id, msg.action_id, msg.status)

    def settle(self):
        """Before replanning: wait up to ~cancel_wait for every action of the failed (latest)
        plan to end; older plans' leftovers (a dead robot's action) do not count."""
        end = time.time() + self.cancel_wait
        while not rospy.is_shutdown():
            with self.ledger_lock:
                left = self.ledger.unfinished(self.ledger.latest_plan)
            if not left:
                return
            if time.time() >= end:
                rospy.logwarn("mission: replanning while %s (plan, action) still run: no "
                              "feedback within %.1f s of the cancel", left, self.cancel_wait)
                return
            time.sleep(0.05)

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
            loop = MissionLoop(self.generate, self.plan, self.parse, self.dispatch,
                               max_replans=self.max_replans, report=self.report,
                               cancelled=rospy.is_shutdown, settle=self.settle)
            result = loop.run()
            detail = result.last.detail if result.last else "not started"
            return RunMissionResponse(result.succeeded, result.goal_achieved, result.replans, detail)
        finally:
            self.busy.release()


def main():
    rospy.init_node("rosplan_mission")
    MissionNode()
    rospy.spin()
