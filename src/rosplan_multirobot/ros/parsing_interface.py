"""rosplan_parsing_interface: turns planner output into a CompletePlan and an EsterelPlan.

Services as ROSPlan master: ~parse_plan (std_srvs/Empty) parses the last text seen on
~planner_topic (if nothing new arrived since the previous parse it waits up to ~fresh_output_wait
seconds for it, because planning_server returns before its latched output reaches this node; a
plan not parsed is an error answer); ~parse_plan_from_file (ParsingService) reads plan_path, or
the last planner text when plan_path is empty.

Publishes (latched) the CompletePlan on ~plan_topic (default ~complete_plan), the EsterelPlan on
~plan_graph and its DOT text on ~plan_graph_dot. The actions are grounded in the domain
(~domain_path, or the knowledge base's own domain_path parameter when unset: upstream's parser
reads the domain from the knowledge base) and the problem (~problem_path, or the latest text on
~problem_topic when ~use_problem_topic is set or no ~problem_path is given), read again at every
request because replanning regenerates the problem. A planner text without plan lines is the
empty plan when the goal already holds. Plans are bounded: ~max_plan_bytes (default 4 MB) and
~max_plan_actions (default 10,000) refuse a larger one with the reason.

A request's plan_path must lie under one of the plan roots: ~plan_roots (a list, or directories
separated by ':'), ~data_path (where the planner interface writes its plans), the directory of
~problem_path and the directory of the domain; ~trust_requests true reads any file (ROSPlan's
behaviour: any file the node can read, whose first lines its error answers then quote).
"""
import os
import threading

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.msg import CompletePlan, EsterelPlan
from rosplan_multirobot.pddl import PddlError, load_domain, load_problem, parse_problem
from rosplan_multirobot.planning import FORMATS, PlanReadError, build_plan_graph, read_plan_steps
from rosplan_multirobot.planning.steps import MAX_PLAN_ACTIONS, MAX_PLAN_BYTES
from rosplan_multirobot.planning.trust import plan_roots, request_refusal
from rosplan_multirobot.ros.topics import absolute_name, private_name
from rosplan_multirobot.srv import ParsingService, ParsingServiceResponse

from .plan_conversion import complete_plan, esterel_plan

PLANNER_TOPIC = "/rosplan_planner_interface/planner_output"
PROBLEM_TOPIC = "/rosplan_problem_interface/problem_instance"


class ParsingInterface:
    def __init__(self):
        self.domain_path = rospy.get_param("~domain_path", "")
        self.problem_path = rospy.get_param("~problem_path", "")
        self.kb = absolute_name(rospy.get_param("~knowledge_base", "rosplan_knowledge_base"))
        self.use_problem_topic = (bool(rospy.get_param("~use_problem_topic", False))
                                  or not self.problem_path)
        self.plan_format = rospy.get_param("~plan_format", "auto")
        if self.plan_format not in FORMATS:
            rospy.logwarn("~plan_format %r unknown (expected %s); using auto", self.plan_format, FORMATS)
            self.plan_format = "auto"
        self.trust_requests = bool(rospy.get_param("~trust_requests", False))
        self.plan_roots = plan_roots(rospy.get_param("~plan_roots", []),
                                     rospy.get_param("~data_path", ""), self.problem_path)
        self.max_bytes = int(rospy.get_param("~max_plan_bytes", MAX_PLAN_BYTES))
        self.max_actions = int(rospy.get_param("~max_plan_actions", MAX_PLAN_ACTIONS))
        self.last_output = ""
        self.output_seq = 0        # planner outputs received
        self.parsed_seq = 0        # the output the previous parse used
        self.fresh_output_wait = float(rospy.get_param("~fresh_output_wait", 2.0))
        self.output_arrived = threading.Condition()
        self.last_problem_text = ""
        self.plan_id = 0
        self.lock = threading.Lock()
        self.planner_topic = private_name("planner_topic", PLANNER_TOPIC)
        self.problem_topic = private_name("problem_topic", PROBLEM_TOPIC)
        self.plan_pub = rospy.Publisher(private_name("plan_topic", "complete_plan"), CompletePlan,
                                        queue_size=1, latch=True)
        self.graph_pub = rospy.Publisher("~plan_graph", EsterelPlan, queue_size=1, latch=True)
        self.dot_pub = rospy.Publisher("~plan_graph_dot", String, queue_size=1, latch=True)
        rospy.Subscriber(self.planner_topic, String, self._on_output)
        rospy.Subscriber(self.problem_topic, String, self._on_problem)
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
        ok, why = self.run("")
        if not ok:
            raise rospy.ServiceException("plan not parsed: %s" % why)
        return EmptyResponse()

    def parse(self, request) -> ParsingServiceResponse:
        return ParsingServiceResponse(plan_parsed=self.run(request.plan_path)[0])

    def run(self, plan_path: str):
        with self.lock:
            try:
                ok, why = self._parse(plan_path)
            except Exception as error:   # a service must answer, never die
                ok, why = False, "plan parsing failed unexpectedly: %s" % error
            if not ok:
                rospy.logerr("plan not parsed: %s", why)
            return ok, why

    def domain_file(self) -> str:
        return self.domain_path or rospy.get_param(self.kb + "/domain_path", "")

    def _parse(self, plan_path: str):
        text, why = self._plan_text(plan_path)
        if text is None:
            return False, why
        domain_path = self.domain_file()
        if not domain_path:
            return False, ("no domain: ~domain_path is unset and the knowledge base %s has no "
                           "domain_path parameter" % self.kb)
        try:
            domain = load_domain(domain_path)
            if self.use_problem_topic:
                if not self.last_problem_text:
                    return False, "no problem received on %s (and no ~problem_path)" % self.problem_topic
                problem = parse_problem(self.last_problem_text, domain)
            else:
                problem = load_problem(self.problem_path, domain)
            steps = read_plan_steps(domain, problem, text, self.plan_format, self.max_bytes,
                                    self.max_actions)
            graph = build_plan_graph(domain, problem, steps)
        except (PddlError, PlanReadError, OSError, ValueError) as error:
            return False, str(error)
        self.plan_id += 1
        self.plan_pub.publish(complete_plan(domain, steps, self.plan_id))
        self.graph_pub.publish(esterel_plan(domain, graph, self.plan_id))
        self.dot_pub.publish(String(data=graph.to_dot()))
        rospy.loginfo("plan %d parsed: %d actions, %d edges", self.plan_id, len(steps), len(graph.edges))
        return True, ""

    def _plan_text(self, plan_path: str):
        """(text, '') or (None, why): the latest planner output for an empty plan_path, else the
        file, when it lies under the plan roots (or the node trusts requests)."""
        if not plan_path:
            with self.output_arrived:
                if self.output_seq == self.parsed_seq:
                    self.output_arrived.wait_for(lambda: self.output_seq != self.parsed_seq,
                                                 timeout=self.fresh_output_wait)
                if not self.last_output:
                    return None, "no plan_path and no planner output received yet on %s" % self.planner_topic
                if self.output_seq == self.parsed_seq:
                    rospy.logwarn("parse_plan: no planner output since the last parse; parsing the same plan again")
                self.parsed_seq = self.output_seq
                return self.last_output, ""
        if not self.trust_requests:
            domain = self.domain_file()
            roots = self.plan_roots + ([os.path.dirname(os.path.abspath(domain))] if domain else [])
            refusal = request_refusal("", {"plan_path": plan_path}, (), {"plan_path": roots})
            if refusal:
                return None, refusal + " (or list its directory in ~plan_roots)"
        try:
            size = os.stat(plan_path).st_size
            if size > self.max_bytes:
                return None, "%s has %d bytes, more than ~max_plan_bytes %d" % (plan_path, size,
                                                                                self.max_bytes)
            with open(plan_path, encoding="utf-8", errors="replace") as stream:
                return stream.read(self.max_bytes + 1), ""
        except OSError as error:
            return None, "cannot read %s: %s" % (plan_path, error.strerror or error)


def main():
    rospy.init_node("rosplan_parsing_interface")
    ParsingInterface()
    rospy.spin()
