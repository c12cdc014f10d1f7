"""rosplan_parsing_interface: turns planner output into a CompletePlan and an EsterelPlan.

Services as ROSPlan master: ~parse_plan (std_srvs/Empty) parses the last text seen on
~planner_topic (if nothing new arrived since the previous parse it waits up to ~fresh_output_wait
seconds for it, because planning_server returns before its latched output reaches this node; a
plan not parsed is an error answer); ~parse_plan_from_file (ParsingService) reads plan_path, or
the last planner text when plan_path is empty.
Publishes (latched) ~complete_plan, ~plan_graph and ~plan_graph_dot. The actions are grounded in
~domain_path and ~problem_path (or the last ~problem_topic text when ~use_problem_topic is set),
read again at every request because replanning regenerates the problem.
"""
import threading

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.msg import CompletePlan, EsterelPlan
from rosplan_multirobot.pddl import PddlError, load_domain, load_problem, parse_problem
from rosplan_multirobot.planning import (
    FORMATS,
    PlanReadError,
    build_plan_graph,
    read_plan_output,
    to_plan_steps,
)
from rosplan_multirobot.srv import ParsingService, ParsingServiceRequest, ParsingServiceResponse

from .plan_conversion import complete_plan, esterel_plan

PLANNER_TOPIC = "/rosplan_planner_interface/planner_output"
PROBLEM_TOPIC = "/rosplan_problem_interface/problem_instance"


class ParsingInterface:
    def __init__(self):
        self.domain_path = rospy.get_param("~domain_path", "")
        self.problem_path = rospy.get_param("~problem_path", "")
        self.use_problem_topic = bool(rospy.get_param("~use_problem_topic", False))
        self.plan_format = rospy.get_param("~plan_format", "auto")
        if self.plan_format not in FORMATS:
            rospy.logwarn("~plan_format %r unknown (expected %s); using auto", self.plan_format, FORMATS)
            self.plan_format = "auto"
        self.last_output = ""
        self.output_seq = 0        # planner outputs received
        self.parsed_seq = 0        # the output the previous parse used
        self.fresh_output_wait = float(rospy.get_param("~fresh_output_wait", 2.0))
        self.output_arrived = threading.Condition()
        self.last_problem_text = ""
        self.plan_id = 0
        self.lock = threading.Lock()
        self.plan_pub = rospy.Publisher("~complete_plan", CompletePlan, queue_size=1, latch=True)
        self.graph_pub = rospy.Publisher("~plan_graph", EsterelPlan, queue_size=1, latch=True)
        self.dot_pub = rospy.Publisher("~plan_graph_dot", String, queue_size=1, latch=True)
        rospy.Subscriber(rospy.get_param("~planner_topic", PLANNER_TOPIC), String, self._on_output)
        rospy.Subscriber(rospy.get_param("~problem_topic", PROBLEM_TOPIC), String, self._on_problem)
        rospy.Service("~parse_plan", Empty, self.parse_default)
        rospy.Service("~parse_plan_from_file", ParsingService, self.parse)

    def _on_output(self, message):
        with self.output_arrived:
            self.last_output = message.data
            self.output_seq += 1
            self.output_arrived.notify_all()

    def _on_problem(self, message):
        self.last_problem_text = message.data

    def parse_default(self, _request) -> EmptyResponse:
        if not self.parse(ParsingServiceRequest(plan_path="")).plan_parsed:
            raise rospy.ServiceException("plan not parsed (see the parsing interface's log)")
        return EmptyResponse()

    def parse(self, request) -> ParsingServiceResponse:
        with self.lock:
            try:
                return ParsingServiceResponse(plan_parsed=self._parse(request.plan_path))
            except Exception as error:   # a service must answer, never die
                rospy.logerr("plan parsing failed unexpectedly: %s", error)
                return ParsingServiceResponse(plan_parsed=False)

    def _parse(self, plan_path: str) -> bool:
        text = self._plan_text(plan_path)
        if text is None:
            return False
        try:
            domain = load_domain(self.domain_path)
            if self.use_problem_topic:
                problem = parse_problem(self.last_problem_text, domain)
            else:
                problem = load_problem(self.problem_path, domain)
            steps = to_plan_steps(domain, problem, read_plan_output(text, self.plan_format))
            graph = build_plan_graph(domain, problem, steps)
        except (PddlError, PlanReadError, OSError, ValueError) as error:
            rospy.logerr("plan not parsed: %s", error)
            return False
        self.plan_id += 1
        self.plan_pub.publish(complete_plan(domain, steps, self.plan_id))
        self.graph_pub.publish(esterel_plan(domain, graph, self.plan_id))
        self.dot_pub.publish(String(data=graph.to_dot()))
        rospy.loginfo("plan %d parsed: %d actions, %d edges", self.plan_id, len(steps), len(graph.edges))
        return True

    def _plan_text(self, plan_path: str):
        if not plan_path:
            with self.output_arrived:
                if self.output_seq == self.parsed_seq:
                    self.output_arrived.wait_for(lambda: self.output_seq != self.parsed_seq,
                                                 timeout=self.fresh_output_wait)
                if not self.last_output:
                    rospy.logerr("plan not parsed: no plan_path and no planner output received yet on %s",
                                 rospy.get_param("~planner_topic", PLANNER_TOPIC))
                    return None
                if self.output_seq == self.parsed_seq:
                    rospy.logwarn("parse_plan: no planner output since the last parse; parsing the same plan again")
                self.parsed_seq = self.output_seq
                return self.last_output
        try:
            with open(plan_path, encoding="utf-8", errors="replace") as stream:
                return stream.read()
        except OSError as error:
            rospy.logerr("plan not parsed: cannot read %s: %s", plan_path, error)
            return None


def main():
    rospy.init_node("rosplan_parsing_interface")
    ParsingInterface()
    rospy.spin()
