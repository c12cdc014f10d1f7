"""rosplan_planner_interface: runs a temporal planner on request and publishes its accepted plan.

Services as ROSPlan master: ~planning_server (std_srvs/Empty) plans with the parameters
~domain_path, ~problem_path, ~data_path, ~planner_command, ~use_problem_topic (no plan is an error
answer); ~planning_server_params (PlanningService) takes them from the request, empty fields
falling back to the parameters. ~planner_output (std_msgs/String, latched) carries the raw planner
text of the last accepted plan, which is also written to <data_path>/plan.pddl as ROSPlan does.
"""
import os
import threading

import rospkg
import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.pddl import PddlError, load_domain, load_problem
from rosplan_multirobot.planning import DEFAULT_COMMAND, FORMATS, plan_problem
from rosplan_multirobot.srv import PlanningService, PlanningServiceRequest, PlanningServiceResponse

PROBLEM_TOPIC = "/rosplan_problem_interface/problem_instance"


class PlannerInterface:
    def __init__(self):
        self.domain_path = rospy.get_param("~domain_path", "")
        self.problem_path = rospy.get_param("~problem_path", "")
        self.data_path = rospy.get_param("~data_path", os.path.join(rospkg.get_ros_home(), "rosplan_data"))
        self.planner_command = rospy.get_param("~planner_command", DEFAULT_COMMAND)
        self.use_problem_topic = bool(rospy.get_param("~use_problem_topic", False))
        self.timeout = float(rospy.get_param("~planner_timeout", 60.0))
        # '' disables the second try; the default retries LPG -quality with LPG's first plan
        self.fallback_command = rospy.get_param("~fallback_planner_command", "lpg_first")
        self.plan_format = rospy.get_param("~plan_format", "auto")
        if self.plan_format not in FORMATS:
            rospy.logwarn("~plan_format %r unknown (expected %s); using auto", self.plan_format, FORMATS)
            self.plan_format = "auto"
        self.last_problem_text = ""
        self.lock = threading.Lock()     # one planner run at a time: they share data_path
        self.output_pub = rospy.Publisher("~planner_output", String, queue_size=1, latch=True)
        rospy.Subscriber(rospy.get_param("~problem_topic", PROBLEM_TOPIC), String, self._on_problem)
        rospy.Service("~planning_server", Empty, self.plan_default)
        rospy.Service("~planning_server_params", PlanningService, self.plan)
        rospy.loginfo("planner interface ready: command %r, timeout %g s, data in %s",
                      self.planner_command, self.timeout, self.data_path)

    def _on_problem(self, message):
        self.last_problem_text = message.data

    def plan_default(self, _request) -> EmptyResponse:
        """Upstream's parameterless call: every setting from the ~parameters, read at each call
        as upstream does."""
        request = PlanningServiceRequest(
            domain_path=rospy.get_param("~domain_path", self.domain_path),
            problem_path=rospy.get_param("~problem_path", self.problem_path),
            data_path=rospy.get_param("~data_path", self.data_path),
            planner_command=rospy.get_param("~planner_command", self.planner_command),
            use_problem_topic=bool(rospy.get_param("~use_problem_topic", self.use_problem_topic)))
        if not self.plan(request).plan_found:
            raise rospy.ServiceException("no plan found (see the planner interface's log)")
        return EmptyResponse()

    def plan(self, request) -> PlanningServiceResponse:
        with self.lock:
            try:
                return PlanningServiceResponse(plan_found=self._plan(request))
            except Exception as error:   # a service must answer, never die
                rospy.logerr("planning failed unexpectedly: %s", error)
                return PlanningServiceResponse(plan_found=False)

    def _plan(self, request) -> bool:
        domain_path = request.domain_path or self.domain_path
        data_path = request.data_path or self.data_path
        command = request.planner_command or self.planner_command
        os.makedirs(data_path, exist_ok=True)
        if request.use_problem_topic:
            if not self.last_problem_text:
                rospy.logerr("planning refused: use_problem_topic is set but nothing was received on %s",
                             rospy.get_param("~problem_topic", PROBLEM_TOPIC))
                return False
            problem_path = os.path.join(data_path, "problem.pddl")
            with open(problem_path, "w") as stream:
                stream.write(self.last_problem_text)
        else:
            problem_path = request.problem_path or self.problem_path
        if not domain_path or not problem_path:
            rospy.logerr("planning refused: no domain_path or problem_path (request or ~params)")
            return False
        try:
            domain = load_domain(domain_path)
            problem = load_problem(problem_path, domain)
        except (PddlError, OSError) as error:
            rospy.logerr("planning refused: %s", error)
            return False
        result = plan_problem(domain, problem, domain_path, problem_path, command, self.timeout,
                              data_path, self.plan_format, fallback_command=self.fallback_command)
        if not result.ok:
            rospy.logerr("no plan for %s: %s", problem_path, result.reason)
            return False
        with open(os.path.join(data_path, "plan.pddl"), "w") as stream:
            stream.write(result.output)
        self.output_pub.publish(String(data=result.output))
        rospy.loginfo("plan found for %s: %d actions, makespan %.3f s, planner took %.3f s",
                      problem_path, len(result.steps), result.makespan, result.planning_time)
        return True


def main():
    rospy.init_node("rosplan_planner_interface")
    PlannerInterface()
    rospy.spin()
