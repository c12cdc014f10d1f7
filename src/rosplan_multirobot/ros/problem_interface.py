"""rosplan_problem_interface: the knowledge base's current knowledge as a PDDL problem.

Reads everything through the knowledge base's services (as upstream does), writes the problem with
the one PDDL writer, and publishes it on ~problem_topic (default ~problem_instance, latched).
Services as ROSPlan master: ~problem_generation_server (std_srvs/Empty: writes ~problem_path; a
failure is an error answer) and ~problem_generation_server_params (ProblemService: the request's
path, or the text back). A request's problem_path must lie in the directory of ~problem_path or
under ~data_path unless ~trust_requests is true (ROSPlan writes anywhere: unsafe).

~excluded_objects (a list, read at every generation; the mission sets it for robots whose
interfaces are gone): those objects are left out of the problem with every fact and value that
names them; a goal that names one makes the generation fail with the reason.
"""
import os

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.pddl import Domain, State, write_problem
from rosplan_multirobot.planning.trust import under
from rosplan_multirobot.ros.knowledge_base import tokens_text
from rosplan_multirobot.ros.topics import private_name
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


def without_objects(objects, state, goals, excluded):
    """The snapshot minus the excluded objects and whatever names them; ValueError when a goal
    names one (the planner could not reach it without that object)."""
    excluded = set(excluded) & set(objects)
    if not excluded:
        return objects, state, goals
    needed = sorted({a for _, atom in goals for a in atom[1:] if a in excluded})
    if needed:
        raise ValueError("the goal needs %s, excluded from the problem (~excluded_objects)"
                         % ", ".join(needed))
    kept = State({f for f in state.facts if excluded.isdisjoint(f[1:])},
                 {k: v for k, v in state.fluents.items() if excluded.isdisjoint(k[1:])})
    return {o: t for o, t in objects.items() if o not in excluded}, kept, goals


class ProblemInterfaceNode:
    def __init__(self, reader, problem_path, problem_name):
        self.reader = reader
        self.problem_path = problem_path
        self.problem_name = problem_name
        self.trust_requests = bool(rospy.get_param("~trust_requests", False))
        self.roots = [os.path.dirname(os.path.abspath(problem_path)),
                      rospy.get_param("~data_path", "")]
        self.pub = rospy.Publisher(private_name("problem_topic", "problem_instance"), String,
                                   queue_size=1, latch=True)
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
        if req.problem_path and not req.problem_string_response and not self.trust_requests \
                and not under(req.problem_path, self.roots):
            rospy.logerr("problem generation refused: problem_path %r is outside %s; "
                         "~trust_requests true accepts any path (unsafe)", req.problem_path[:200],
                         " and ".join(r for r in self.roots if r))
            return ProblemServiceResponse(problem_generated=False)
        text, _ = self.generate(path, write=not req.problem_string_response)
        if text is None:
            return ProblemServiceResponse(problem_generated=False)
        return ProblemServiceResponse(problem_generated=True,
                                      problem_string=text if req.problem_string_response else "")

    def generate(self, path: str, write: bool):
        """(problem text, '') after publishing it (and writing it to path), or (None, why)."""
        try:
            domain, objects, state, goals, metric = self.reader.snapshot()
        except (rospy.ROSException, rospy.ServiceException, ValueError) as e:
            rospy.logerr("problem generation: cannot read the knowledge base: %s", e)
            return None, "cannot read the knowledge base: %s" % e
        try:
            excluded = rospy.get_param("~excluded_objects", [])
            objects, state, goals = without_objects(objects, state, goals, excluded)
            text = write_problem(domain, self.problem_name, objects, state, goals, metric)
        except ValueError as e:
            rospy.logerr("problem generation: %s", e)
            return None, str(e)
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
