"""rosplan_parsing_interface: turns planner output into a CompletePlan and an EsterelPlan.

Services as ROSPlan master: ~parse_plan (std_srvs/Empty) parses the last text seen on
~planner_topic (if nothing new arrived since the previous parse it waits up to ~fresh_output_wait
seconds for it, because planning_server returns before its latched output reaches this node; a
plan not parsed is an error answer); ~parse_plan_from_file (ParsingService) reads plan_path, or
the last planner text when plan_path is empty.

Publishes (latched) the CompletePlan on ~plan_topic (default ~complete_plan), the EsterelPlan on
~plan_graph and its DOT text on ~plan_graph_dot; with ~plan_topic_type esterel (upstream's
pddl_esterel_plan_parser) ~plan_topic carries instead the EsterelPlan master's parser builds
(planning/upstream_graph.py: its edges, ids and names). The actions are grounded in the domain
(~domain_path, or the knowledge base's own domain_path parameter when unset: upstream's parser
reads the domain from the knowledge base) and the problem (~problem_path, or the latest text on
~problem_topic when ~use_problem_topic is set or no ~problem_path is given; before any problem
arrived there, the knowledge base's current objects and state, as upstream's parser needs no
problem), read again at every request because replanning regenerates the problem. A planner text without plan lines is the
empty plan when the goal already holds. Plans are bounded: ~max_plan_bytes (default 4 MB) and
~max_plan_actions (default 10,000) refuse a larger one with the reason.

A request's plan_path must lie under one of the plan roots: ~plan_roots (a list, or directories
separated by ':'), ~data_path (where the planner interface writes its plans), the directory of
~problem_path and the directory of the domain; ~trust_requests true reads any file (ROSPlan's
behaviour: any file the node can read, whose first lines its error answers then quote). Only
regular files are read (a FIFO, a device or a directory is refused before it is opened), and the
file is read before the parse lock is taken, so a slow read holds back no other request.

Every plan gets an id (ActionDispatch.plan_id of every action, in both messages) larger than the
last one, kept across restarts of this node in the parameter ``last_plan_id`` beside the plan
topic (/rosplan_parsing_interface/last_plan_id): the dispatcher reads it and refuses to dispatch
a plan older than the last one parsed. Both messages are converted and serialised before the id
is taken or anything published: a plan the wire cannot carry is an error answer, never a
publisher left serving the plan before it.
"""
import os
import threading
from typing import Any, Optional, Tuple

import genpy
import rospy
from rosplan_dispatch_msgs.msg import CompletePlan, EsterelPlan
from rosplan_dispatch_msgs.srv import ParsingService, ParsingServiceResponse
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.pddl import (
    PddlError,
    load_domain,
    load_problem,
    parse_problem,
    write_problem_as_rosplan,
)
from rosplan_multirobot.planning import FORMATS, PlanReadError, build_plan_graph, read_plan_steps
from rosplan_multirobot.planning.plan_file import read_plan_file
from rosplan_multirobot.planning.steps import MAX_PLAN_ACTIONS, MAX_PLAN_BYTES
from rosplan_multirobot.planning.trust import plan_roots, request_refusal
from rosplan_multirobot.planning.upstream_graph import build_upstream_plan_graph
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, KnowledgeBaseError
from rosplan_multirobot.ros.adapters.kb_snapshot import snapshot
from rosplan_multirobot.ros.adapters.topics import absolute_name, plan_id_param, private_name
from rosplan_multirobot.ros.convert.plan_conversion import complete_plan, esterel_plan, serialised

PLANNER_TOPIC = "/rosplan_planner_interface/planner_output"
PROBLEM_TOPIC = "/rosplan_problem_interface/problem_instance"
class ParsingInterface:
    def __init__(self) -> None:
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
        self._kb_client: Optional[KnowledgeBaseClient] = None
        self.lock = threading.Lock()
        self.planner_topic = private_name("planner_topic", PLANNER_TOPIC)
        self.problem_topic = private_name("problem_topic", PROBLEM_TOPIC)
        plan_topic = private_name("plan_topic", "complete_plan")
        self.plan_id_param = plan_id_param(plan_topic)
        # ids go on from the last run's: a restarted parser's plan 1 is not older than the last one
        try:
            self.plan_id = int(rospy.get_param(self.plan_id_param, 0))
        except (TypeError, ValueError):
            self.plan_id = 0
        if not 0 <= self.plan_id < 2**31 - 1:    # ActionDispatch.plan_id is an int32
            self.plan_id = 0
        # ~plan_topic_type esterel (upstream's pddl_esterel_plan_parser): the EsterelPlan goes on
        # ~plan_topic, as upstream's esterel parser sends it, and no CompletePlan is published
        self.esterel_on_plan_topic = rospy.get_param("~plan_topic_type", "complete") == "esterel"
        self.plan_pub = rospy.Publisher(plan_topic, EsterelPlan if self.esterel_on_plan_topic else CompletePlan,
                                        queue_size=1, latch=True)
        self.graph_pub = rospy.Publisher("~plan_graph", EsterelPlan, queue_size=1, latch=True)
        self.dot_pub = rospy.Publisher("~plan_graph_dot", String, queue_size=1, latch=True)
        rospy.Subscriber(self.planner_topic, String, self._on_output)
        rospy.Subscriber(self.problem_topic, String, self._on_problem)
        rospy.Service("~parse_plan", Empty, self.parse_default)
        rospy.Service("~parse_plan_from_file", ParsingService, self.parse)

    def _on_output(self, message: Any) -> None:
        with self.output_arrived:
            self.last_output = message.data
            self.output_seq += 1
            self.output_arrived.notify_all()

    def _on_problem(self, message: Any) -> None:
        self.last_problem_text = message.data

    def parse_default(self, _request: Any) -> EmptyResponse:
        ok, why = self.run("")
        if not ok and why == self._no_output():
            # upstream's parse_plan answers success when there is nothing to parse yet (its
            # ParsingInterfaceTests call it first); only a plan that does not parse is an error
            rospy.loginfo("parse_plan: %s: nothing to parse", why)
            return EmptyResponse()
        if not ok:
            raise rospy.ServiceException("plan not parsed: %s" % why)
        return EmptyResponse()

    def _no_output(self) -> str:
        return "no plan_path and no planner output received yet on %s" % self.planner_topic

    def parse(self, request: Any) -> ParsingServiceResponse:
        return ParsingServiceResponse(plan_parsed=self.run(request.plan_path)[0])

    def run(self, plan_path: str) -> Tuple[bool, str]:
        try:
            # outside the lock: a slow file (or the wait for planner output) holds back no
            # other request
            text, why = self._plan_text(plan_path)
            if text is None:
                ok = False
            else:
                with self.lock:
                    ok, why = self._parse(text)
        except Exception as error:   # a service must answer, never die
            ok, why = False, "plan parsing failed unexpectedly: %s" % error
        if not ok and why != self._no_output():
            rospy.logerr("plan not parsed: %s", why)
        return ok, why

    def domain_file(self) -> str:
        return str(self.domain_path or rospy.get_param(self.kb + "/domain_path", ""))

    def _parse(self, text: str) -> Tuple[bool, str]:
        domain_path = self.domain_file()
        if not domain_path:
            return False, ("no domain: ~domain_path is unset and the knowledge base %s has no "
                           "domain_path parameter" % self.kb)
        try:
            domain = load_domain(domain_path)
            if self.use_problem_topic and self.last_problem_text:
                problem = parse_problem(self.last_problem_text, domain)
            elif self.use_problem_topic:
                # no problem published yet (upstream's parser needs none: its ParsingInterfaceTests
                # run without a problem interface): the knowledge base's objects and state now
                problem = parse_problem(self._knowledge_base_problem(), domain)
            else:
                problem = load_problem(self.problem_path, domain)
            steps = read_plan_steps(domain, problem, text, self.plan_format, self.max_bytes,
                                    self.max_actions)
            graph = build_plan_graph(domain, problem, steps)
            plan_id = self.plan_id + 1
            plan, plan_graph = complete_plan(domain, steps, plan_id), esterel_plan(domain, graph, plan_id)
            # as upstream's pddl_esterel_plan_parser: ~plan_topic carries master's graph of the
            # plan (its edges, ids and names); ~plan_graph keeps this project's
            on_plan_topic = (esterel_plan(domain, build_upstream_plan_graph(domain, problem, steps), plan_id)
                             if self.esterel_on_plan_topic else plan)
            # rospy serialises inside publish(): a field that does not fit fails half way,
            # after the message is latched, and leaves the publisher's buffer dirty for good
            serialised(plan_graph)
            serialised(on_plan_topic)
        except (PddlError, PlanReadError, OSError, ValueError, KnowledgeBaseError) as error:
            return False, str(error)
        # the id is known as parsed before the plan goes out: a dispatcher that misses the
        # message refuses the older plan it holds instead of running it
        self.plan_id = plan_id
        rospy.set_param(self.plan_id_param, plan_id)
        try:
            self.plan_pub.publish(on_plan_topic)
            self.graph_pub.publish(plan_graph)
            self.dot_pub.publish(String(data=graph.to_dot()))
        except (rospy.ROSException, genpy.SerializationError, OSError) as error:
            return False, "plan %d parsed but not published: %s" % (plan_id, error)
        rospy.loginfo("plan %d parsed: %d actions, %d edges", plan_id, len(steps), len(graph.edges))
        return True, ""

    def _knowledge_base_problem(self) -> str:
        """The problem text of the knowledge base's current knowledge, as the problem interface
        writes it; KnowledgeBaseError (naming what was missing) when it cannot be read."""
        try:
            domain, objects, state, goals, metric, fact_order = snapshot(self.kb_client())
        except KnowledgeBaseError as error:
            raise KnowledgeBaseError(error.service, "no problem received on %s and the knowledge base "
                                     "cannot be read: %s" % (self.problem_topic, error.why)) from error
        return write_problem_as_rosplan(domain, "task", objects, state, goals, metric, fact_order)

    def kb_client(self) -> KnowledgeBaseClient:
        if self._kb_client is None:
            self._kb_client = KnowledgeBaseClient(self.kb, timeout=5.0, wait=True)
        return self._kb_client

    def _plan_text(self, plan_path: str) -> Tuple[Optional[str], str]:
        """(text, '') or (None, why): the latest planner output for an empty plan_path, else the
        file, when it lies under the plan roots (or the node trusts requests)."""
        if not plan_path:
            with self.output_arrived:
                if self.output_seq == self.parsed_seq:
                    self.output_arrived.wait_for(lambda: self.output_seq != self.parsed_seq,
                                                 timeout=self.fresh_output_wait)
                if not self.last_output:
                    return None, self._no_output()
                if self.output_seq == self.parsed_seq:
                    rospy.logwarn("parse_plan: no planner output since the last parse; parsing the same plan again")
                self.parsed_seq = self.output_seq
                return self.last_output, ""
        if "\0" in plan_path:   # before any path function: they raise on it
            return None, "plan_path %r holds a NUL byte" % plan_path[:200]
        if not self.trust_requests:
            domain = self.domain_file()
            roots = self.plan_roots + ([os.path.dirname(os.path.abspath(domain))] if domain else [])
            refusal = request_refusal("", {"plan_path": plan_path}, (), {"plan_path": roots})
            if refusal:
                return None, refusal + " (or list its directory in ~plan_roots)"
        try:
            return read_plan_file(plan_path, self.max_bytes, "~max_plan_bytes"), ""
        except PlanReadError as error:
            return None, str(error)


def main() -> None:
    rospy.init_node("rosplan_parsing_interface")
    ParsingInterface()
    rospy.spin()
