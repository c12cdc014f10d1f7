"""rosplan_planner_interface: runs a temporal planner on request and publishes its accepted plan.

Services as ROSPlan master: ~planning_server (std_srvs/Empty) plans with the parameters
~domain_path, ~problem_path, ~data_path, ~planner_command, ~use_problem_topic (no plan is an error
answer); ~planning_server_params (PlanningService) takes them from the request, empty fields
falling back to the parameters; the actionlib server ~start_planning (Plan) does the same, its
result_status saying how the plan was found or why there is none; ~planning_report
(PlanningReport) says the same of the last run, whichever way it was asked for. ~planner_output
(std_msgs/String, latched; ~planner_topic) carries the raw planner text of the last accepted
plan, which is also written to <data_path>/plan.pddl as ROSPlan does.

A request may name a planner_command, problem_path or data_path only within what the node was
configured with: a command that is a template name or one of ~planner_command /
~fallback_planner_command, paths under the data directory (~data_path) or beside the configured
~problem_path. ~trust_requests true accepts any command and path, as ROSPlan does (unsafe: any
client can then run any command as this node's user and write anywhere it may). Commands, paths
and ~trust_requests are read at start-up; ~planning_server reads the ~parameters again at each
call, as upstream does, but a value changed since start-up is checked as a request's would be
(rosparam cannot make this node run a command or write where a request may not). A file that
exists and that this node did not write is never overwritten (planning/trust.WrittenFiles).
"""
import os
import threading
from typing import Any, Tuple

import actionlib
import rospkg
import rospy
from rosplan_dispatch_msgs.msg import PlanAction, PlanResult
from rosplan_dispatch_msgs.srv import PlanningService, PlanningServiceRequest, PlanningServiceResponse
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.pddl import PddlError, load_domain, load_problem
from rosplan_multirobot.planning import DEFAULT_COMMAND, FORMATS, plan_problem
from rosplan_multirobot.planning.planner import planner_files
from rosplan_multirobot.planning.trust import WrittenFiles, changed_settings, request_refusal
from rosplan_multirobot.ros.adapters.topics import private_name
from rosplan_multirobot.srv import PlanningReport, PlanningReportResponse

PROBLEM_TOPIC = "/rosplan_problem_interface/problem_instance"


class PlannerInterface:
    def __init__(self) -> None:
        self.domain_path = rospy.get_param("~domain_path", "")
        self.problem_path = rospy.get_param("~problem_path", "")
        self.data_path = rospy.get_param("~data_path", os.path.join(rospkg.get_ros_home(), "rosplan_data"))
        self.planner_command = rospy.get_param("~planner_command", DEFAULT_COMMAND)
        self.use_problem_topic = bool(rospy.get_param("~use_problem_topic", False))
        self.timeout = float(rospy.get_param("~planner_timeout", 60.0))
        # '' disables the second try; the default retries LPG -quality with LPG's first plan
        self.fallback_command = rospy.get_param("~fallback_planner_command", "lpg_first")
        self.trust_requests = bool(rospy.get_param("~trust_requests", False))
        self.plan_format = rospy.get_param("~plan_format", "auto")
        if self.plan_format not in FORMATS:
            rospy.logwarn("~plan_format %r unknown (expected %s); using auto", self.plan_format, FORMATS)
            self.plan_format = "auto"
        # what ~planning_server's parameters may differ from without being checked as a request
        self.configured = {"domain_path": self.domain_path, "problem_path": self.problem_path,
                           "data_path": self.data_path, "planner_command": self.planner_command}
        self.files = WrittenFiles(configured_dirs=[self.data_path])
        self.last_problem_text = ""
        self.report = PlanningReportResponse()
        self.lock = threading.Lock()     # one planner run at a time: they share data_path
        self.problem_topic = private_name("problem_topic", PROBLEM_TOPIC)
        self.output_pub = rospy.Publisher(private_name("planner_topic", "planner_output"), String,
                                          queue_size=1, latch=True)
        rospy.Subscriber(self.problem_topic, String, self._on_problem)
        rospy.Service("~planning_server", Empty, self.plan_default)
        rospy.Service("~planning_server_params", PlanningService, self.plan)
        rospy.Service("~planning_report", PlanningReport, lambda _req: self.report)
        self.action_server = actionlib.SimpleActionServer(
            rospy.get_name() + "/start_planning", PlanAction, execute_cb=self.plan_action,
            auto_start=False)
        self.action_server.start()
        rospy.loginfo("planner interface ready: command %r, timeout %g s, data in %s%s",
                      self.planner_command, self.timeout, self.data_path,
                      " (trusting any request: unsafe)" if self.trust_requests else "")

    def _on_problem(self, message: Any) -> None:
        self.last_problem_text = message.data

    def plan_default(self, _request: Any) -> EmptyResponse:
        """Upstream's parameterless call: every setting from the ~parameters, read at each call
        as upstream does; one changed since start-up is checked as a request field."""
        current = {key: str(rospy.get_param("~" + key, value))
                   for key, value in self.configured.items()}
        changed = changed_settings(current, self.configured)
        if changed:
            rospy.logwarn("planning_server: %s changed since start-up; checked as a request's",
                          ", ".join("~%s" % key for key in sorted(changed)))
        request = PlanningServiceRequest(
            use_problem_topic=bool(rospy.get_param("~use_problem_topic", self.use_problem_topic)),
            **{key: str(value) for key, value in changed.items()})
        ok, status = self.run(request)
        if not ok:
            raise rospy.ServiceException(status)
        return EmptyResponse()

    def plan(self, request: Any) -> PlanningServiceResponse:
        return PlanningServiceResponse(plan_found=self.run(request)[0])

    def plan_action(self, goal: Any) -> None:
        request = PlanningServiceRequest(domain_path=goal.domain_path, problem_path=goal.problem_path,
                                         data_path=goal.data_path,
                                         planner_command=goal.planner_command,
                                         use_problem_topic=goal.use_problem_topic)
        ok, status = self.run(request)
        result = PlanResult(result_status=status)
        if ok:
            self.action_server.set_succeeded(result, status)
        else:
            self.action_server.set_aborted(result, status)

    def run(self, request: Any) -> Tuple[bool, str]:
        """(plan found, one line saying how or why not), one planner run at a time."""
        with self.lock:
            self.report = PlanningReportResponse()
            try:
                ok, status = self._plan(request, self.trust_requests)
            except Exception as error:   # a service must answer, never die
                ok, status = False, "planning failed unexpectedly: %s" % error
            (rospy.loginfo if ok else rospy.logerr)("%s", status)
            self.report.plan_found, self.report.status = ok, status
            return ok, status

    def refused(self, request: Any) -> str:
        """Why an untrusted request may not run (a command or path it may not choose), or ''."""
        roots = [self.data_path, os.path.dirname(self.problem_path)]
        return request_refusal(
            request.planner_command, {"data_path": request.data_path,
                                      "problem_path": request.problem_path,
                                      "domain_path": request.domain_path},
            [self.planner_command, self.fallback_command],
            {"data_path": roots, "problem_path": roots,
             "domain_path": roots + [os.path.dirname(self.domain_path)]})

    def _plan(self, request: Any, trusted: bool) -> Tuple[bool, str]:
        if not trusted:
            why = self.refused(request)
            if why:
                return False, "planning refused: " + why
        domain_path = request.domain_path or self.domain_path
        data_path = request.data_path or self.data_path
        command = request.planner_command or self.planner_command
        refusal = "" if trusted else self._unwritable(data_path, bool(request.use_problem_topic))
        if refusal:
            return False, "planning refused: " + refusal
        os.makedirs(data_path, exist_ok=True)
        if request.use_problem_topic:
            if not self.last_problem_text:
                return False, ("planning refused: use_problem_topic is set but nothing was "
                               "received on %s" % self.problem_topic)
            problem_path = os.path.join(data_path, "problem.pddl")
            self.files.write(problem_path, self.last_problem_text, trusted)
        else:
            problem_path = request.problem_path or self.problem_path
        if not domain_path or not problem_path:
            return False, "planning refused: no domain_path or problem_path (request or ~params)"
        try:
            domain = load_domain(domain_path)
            problem = load_problem(problem_path, domain)
        except (PddlError, OSError) as error:
            return False, "planning refused: %s" % error
        result = plan_problem(domain, problem, domain_path, problem_path, command, self.timeout,
                              data_path, self.plan_format, fallback_command=self.fallback_command)
        for path in planner_files(data_path):
            self.files.claim(path)
        self.report.planner_command = result.command
        self.report.fallback_reason = result.fallback_reason
        if not result.ok:
            return False, "no plan for %s: %s" % (problem_path, result.reason)
        if result.note:
            rospy.logwarn("planning %s: %s", problem_path, result.note)
        if result.portfolio_summary:
            rospy.loginfo("planning %s with %s: %s", problem_path, result.command,
                          result.portfolio_summary)
        self.files.write(os.path.join(data_path, "plan.pddl"), result.output, trusted)
        self.output_pub.publish(String(data=result.output))
        if not result.steps:
            return True, "the goal already holds in %s: the empty plan" % problem_path
        chosen = " (%s's plan)" % result.chosen if result.chosen else ""
        return True, ("plan found for %s: %d actions, makespan %.3f s, planner took %.3f s%s%s"
                      % (problem_path, len(result.steps), result.makespan, result.planning_time,
                         chosen, "; " + result.note if result.note else ""))


    def _unwritable(self, data_path: str, writes_problem: bool) -> str:
        """Why a run may not write its files in data_path ('' when it may)."""
        files = planner_files(data_path) + [os.path.join(data_path, "plan.pddl")]
        if writes_problem:
            files.append(os.path.join(data_path, "problem.pddl"))
        if os.path.lexists(data_path) and not os.path.isdir(data_path):
            return "data_path %r is not a directory" % data_path[:200]
        return next((why for why in map(self.files.refusal, files) if why), "")


def main() -> None:
    rospy.init_node("rosplan_planner_interface")
    PlannerInterface()
    rospy.spin()
