"""rosplan_problem_interface: the knowledge base's current knowledge as a PDDL problem.

Reads everything through the knowledge base's services (as upstream does), writes the problem with
the one PDDL writer, and publishes it on ~problem_instance (latched). Services as ROSPlan master:
~problem_generation_server (std_srvs/Empty: writes ~problem_path; a failure is an error answer) and
~problem_generation_server_params (ProblemService: the request's path, or the text back).
"""
import os

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.pddl import Domain, State, write_problem
from rosplan_multirobot.ros.knowledge_base import tokens_text
from rosplan_multirobot.srv import (
    GetAttributeService,
    GetDomainAttributeService,
    GetDomainNameService,
    GetDomainTypeService,
    GetInstanceService,
    GetMetricService,
    ProblemService,
    ProblemServiceResponse,
)


class KnowledgeReader:
    """Fetches a snapshot of a knowledge base node: (domain stub, objects, state, goal literals, metric)."""

    def __init__(self, kb_name, timeout=10.0):
        self.prefix = "/" + kb_name.strip("/") + "/"
        self.timeout = timeout
        self.proxies = {}

    def call(self, name, srv, *args):
        if name not in self.proxies:
            rospy.wait_for_service(self.prefix + name, timeout=self.timeout)
            self.proxies[name] = rospy.ServiceProxy(self.prefix + name, srv, persistent=False)
        return self.proxies[name](*args)

    def snapshot(self):
        name = self.call("domain/name", GetDomainNameService).domain_name
        types = self.call("domain/types", GetDomainTypeService)
        parents = {t: (s or "object") for t, s in zip(types.types, types.super_types, strict=True)}
        preds = {f.name: [(kv.key, kv.value) for kv in f.typed_parameters]
                 for f in self.call("domain/predicates", GetDomainAttributeService).items}
        funcs = {f.name: [(kv.key, kv.value) for kv in f.typed_parameters]
                 for f in self.call("domain/functions", GetDomainAttributeService).items}
        domain = Domain(name, [], parents, {}, preds, funcs, {})
        objects = {}
        # Most specific type wins: ask from the root down, deeper types overwrite.
        for t in sorted(["object"] + list(parents), key=lambda t: _depth(parents, t)):
            for o in self.call("state/instances", GetInstanceService, t, False, False).instances:
                objects[o] = t
        state = State()
        for item in self.call("state/propositions", GetAttributeService, "").attributes:
            state.facts.add(_atom(item, preds))
        for item in self.call("state/functions", GetAttributeService, "").attributes:
            state.fluents[_atom(item, funcs)] = item.function_value
        goals = [(not item.is_negative, _atom(item, preds))
                 for item in self.call("state/goals", GetAttributeService, "").attributes]
        metric_item = self.call("state/metric", GetMetricService).metric
        metric = None
        if metric_item.optimization and metric_item.expr.tokens:
            metric = (metric_item.optimization, tokens_text(metric_item.expr.tokens))
        return domain, objects, state, goals, metric


def _depth(parents, t):
    d = 0
    while t in parents and d < 100:
        t = parents[t]
        d += 1
    return d


def _atom(item, signatures):
    by_key = {kv.key: kv.value for kv in item.values}
    params = [p for p, _ in signatures.get(item.attribute_name, [])]
    return (item.attribute_name,) + tuple(by_key.get(p, "") for p in params)


class ProblemInterfaceNode:
    def __init__(self, reader, problem_path, problem_name):
        self.reader = reader
        self.problem_path = problem_path
        self.problem_name = problem_name
        self.pub = rospy.Publisher("~problem_instance", String, queue_size=1, latch=True)
        rospy.Service("~problem_generation_server", Empty, self.generate_default)
        rospy.Service("~problem_generation_server_params", ProblemService, self.generate_params)

    def generate_default(self, _req) -> EmptyResponse:
        """Upstream's parameterless call: the problem goes to ~problem_path."""
        text, why = self.generate(self.problem_path, write=True)
        if text is None:
            raise rospy.ServiceException("problem not generated: %s" % why)
        return EmptyResponse()

    def generate_params(self, req) -> ProblemServiceResponse:
        path = req.problem_path or self.problem_path
        text, _ = self.generate(path, write=not req.problem_string_response)
        if text is None:
            return ProblemServiceResponse(problem_generated=False)
        return ProblemServiceResponse(problem_generated=True,
                                      problem_string=text if req.problem_string_response else "")

    def generate(self, path: str, write: bool):
        """(problem text, '') after publishing it (and writing it to path), or (None, why)."""
        try:
            domain, objects, state, goals, metric = self.reader.snapshot()
            text = write_problem(domain, self.problem_name, objects, state, goals, metric)
        except (rospy.ROSException, rospy.ServiceException, ValueError) as e:
            rospy.logerr("problem generation: cannot read the knowledge base: %s", e)
            return None, "cannot read the knowledge base: %s" % e
        if write:
            try:
                if os.path.dirname(path):
                    os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "w") as f:
                    f.write(text)
            except OSError as e:
                rospy.logerr("problem generation: cannot write %s: %s", path, e.strerror or e)
                return None, "cannot write %s: %s" % (path, e.strerror or e)
            rospy.loginfo("problem generation: wrote %s", path)
        self.pub.publish(String(data=text))
        return text, ""


def main():
    rospy.init_node("rosplan_problem_interface")
    kb = rospy.get_param("~knowledge_base", "rosplan_knowledge_base")
    path = rospy.get_param("~problem_path", os.path.join(os.environ.get("ROS_HOME", "/tmp"), "problem.pddl"))
    name = rospy.get_param("~problem_name", "task")
    ProblemInterfaceNode(KnowledgeReader(kb), path, name)
    rospy.loginfo("rosplan_problem_interface: reading /%s, default problem_path %s", kb, path)
    rospy.spin()
