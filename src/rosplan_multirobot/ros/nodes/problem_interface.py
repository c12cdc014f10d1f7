"""rosplan_problem_interface: the knowledge base's current knowledge as a PDDL problem.

Reads everything through the knowledge base's services (as upstream does), writes the problem in
the layout of upstream's generator (pddl.writer.write_problem_as_rosplan: objects in the domain's
type order, facts by predicate in the order the knowledge base added them), and publishes it
on ~problem_topic (default ~problem_instance, latched).
Services as ROSPlan master: ~problem_generation_server (std_srvs/Empty: writes ~problem_path; a
failure is an error answer) and ~problem_generation_server_params (ProblemService: the request's
path, or the text back). A request's problem_path must lie in the directory of ~problem_path or
under ~data_path unless ~trust_requests is true (ROSPlan writes anywhere: unsafe), and a file
there that exists is overwritten only if it is ~problem_path, lies in ~data_path or was written by
this node (a bag or a log beside the problem is never replaced; planning/trust.WrittenFiles).

~excluded_objects (a list, read at every generation; the mission sets it for robots whose
interfaces are gone): those objects are left out of the problem with every fact and value that
names them; a goal that names one makes the generation fail with the reason.

~excluded_facts (a list of "predicate arg ..." strings, read at every generation; the mission
sets it for one planning call when a plan would repeat an action that failed, issue 26): those
facts are left out of the problem's initial state, never out of the knowledge base.
~assumed_facts (same form, read at every generation, applied after ~excluded_facts): facts added
to the initial state; the mission plans goal orders from the state the running plan leaves this
way (issue 30), an entry naming an unknown predicate or object fails the generation.
"""
import os
from typing import Any

import rospy
from rosplan_dispatch_msgs.srv import ProblemService, ProblemServiceResponse
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_multirobot.pddl import State, write_problem_as_rosplan
from rosplan_multirobot.planning.trust import WrittenFiles, under
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, KnowledgeBaseError
from rosplan_multirobot.ros.adapters.kb_snapshot import snapshot
from rosplan_multirobot.ros.adapters.topics import private_name


def without_objects(objects: Any, state: Any, goals: Any, excluded: Any) -> Any:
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


def without_facts(state: Any, excluded: Any) -> Any:
    """The state minus the excluded facts ("predicate arg ..." strings, matched ignoring case);
    ValueError for an entry that is not a list of words."""
    if not excluded:
        return state
    if isinstance(excluded, str) or not all(isinstance(e, str) for e in excluded):
        raise ValueError("~excluded_facts must be a list of 'predicate arg ...' strings, not %r"
                         % (excluded,))
    gone = {tuple(e.lower().split()) for e in excluded}
    return State({f for f in state.facts if tuple(w.lower() for w in f) not in gone},
                 dict(state.fluents))


def with_facts(state: Any, assumed: Any, objects: Any, predicates: Any, excluded: Any = ()) -> Any:
    """The state plus the assumed facts ("predicate arg ..." strings, matched ignoring case to
    the predicates and objects as named here); one naming an excluded object is left out with
    it; ValueError naming an entry that is not a fact of these objects."""
    if not assumed:
        return state
    if isinstance(assumed, str) or not all(isinstance(e, str) for e in assumed):
        raise ValueError("~assumed_facts must be a list of 'predicate arg ...' strings, not %r" % (assumed,))
    named = {n.lower(): n for n in objects}
    predicate_names = {p.lower(): p for p in predicates}
    gone = {str(o).lower() for o in excluded}
    facts = set(state.facts)
    for entry in assumed:
        words = entry.split()
        if not words or words[0].lower() not in predicate_names:
            raise ValueError("~assumed_facts: %r is not a fact of a known predicate" % entry)
        if any(w.lower() in gone for w in words[1:]):
            continue
        unknown = [w for w in words[1:] if w.lower() not in named]
        if unknown:
            raise ValueError("~assumed_facts: %r names unknown object%s %s" % (
                entry, "s" if len(unknown) > 1 else "", ", ".join(unknown)))
        facts.add((predicate_names[words[0].lower()],) + tuple(named[w.lower()] for w in words[1:]))
    return State(facts, dict(state.fluents))


class ProblemInterfaceNode:
    def __init__(self, kb: KnowledgeBaseClient, problem_path: str, problem_name: str) -> None:
        self.kb = kb
        self.problem_path = problem_path
        self.problem_name = problem_name
        self.trust_requests = bool(rospy.get_param("~trust_requests", False))
        data_path = rospy.get_param("~data_path", "")
        self.roots = [os.path.dirname(os.path.abspath(problem_path)), data_path]
        self.files = WrittenFiles(configured_files=[problem_path], configured_dirs=[data_path])
        self.pub = rospy.Publisher(private_name("problem_topic", "problem_instance"), String,
                                   queue_size=1, latch=True)
        rospy.Service("~problem_generation_server", Empty, self.generate_default)
        rospy.Service("~problem_generation_server_params", ProblemService, self.generate_params)

    def generate_default(self, _req: Any) -> EmptyResponse:
        """Upstream's parameterless call: the problem goes to ~problem_path."""
        text, why = self.generate(self.problem_path, write=True)
        if text is None:
            raise rospy.ServiceException("problem not generated: %s" % why)
        return EmptyResponse()

    def generate_params(self, req: Any) -> ProblemServiceResponse:
        path = req.problem_path or self.problem_path
        if req.problem_path and not req.problem_string_response and not self.trust_requests \
                and not under(req.problem_path, self.roots):
            rospy.logerr("problem generation refused: problem_path %r is outside %s; "
                         "~trust_requests true accepts any path (unsafe)", req.problem_path[:200],
                         " and ".join(r for r in self.roots if r))
            return ProblemServiceResponse(problem_generated=False)
        why = "" if req.problem_string_response or self.trust_requests else self.files.refusal(path)
        if why:
            rospy.logerr("problem generation refused: %s", why)
            return ProblemServiceResponse(problem_generated=False)
        text, _ = self.generate(path, write=not req.problem_string_response)
        if text is None:
            return ProblemServiceResponse(problem_generated=False)
        return ProblemServiceResponse(problem_generated=True,
                                      problem_string=text if req.problem_string_response else "")

    def generate(self, path: str, write: bool) -> Any:
        """(problem text, '') after publishing it (and writing it to path), or (None, why)."""
        try:
            domain, objects, state, goals, metric, fact_order = snapshot(self.kb)
        except (KnowledgeBaseError, ValueError) as e:
            rospy.logerr("problem generation: cannot read the knowledge base: %s", e)
            return None, "cannot read the knowledge base: %s" % e
        try:
            excluded = rospy.get_param("~excluded_objects", [])
            objects, state, goals = without_objects(objects, state, goals, excluded)
            state = without_facts(state, rospy.get_param("~excluded_facts", []))
            state = with_facts(state, rospy.get_param("~assumed_facts", []), objects, domain.predicates,
                               excluded)
            text = write_problem_as_rosplan(domain, self.problem_name, objects, state, goals, metric, fact_order)
        except ValueError as e:
            rospy.logerr("problem generation: %s", e)
            return None, str(e)
        if write:
            try:
                if os.path.dirname(path):
                    os.makedirs(os.path.dirname(path), exist_ok=True)
                self.files.write(path, text, trusted=self.trust_requests)
            except ValueError as e:
                rospy.logerr("problem generation refused: %s", e)
                return None, str(e)
            except OSError as e:
                rospy.logerr("problem generation: cannot write %s: %s", path, e.strerror or e)
                return None, "cannot write %s: %s" % (path, e.strerror or e)
            rospy.loginfo("problem generation: wrote %s", path)
        self.pub.publish(String(data=text))
        return text, ""


def main() -> None:
    rospy.init_node("rosplan_problem_interface")
    kb = rospy.get_param("~knowledge_base", "rosplan_knowledge_base")
    path = rospy.get_param("~problem_path", os.path.join(os.environ.get("ROS_HOME", "/tmp"), "problem.pddl"))
    name = rospy.get_param("~problem_name", "task")
    client = KnowledgeBaseClient(kb, timeout=10.0, wait=True)
    ProblemInterfaceNode(client, path, name)
    rospy.loginfo("rosplan_problem_interface: reading %s, default problem_path %s", client.kb, path)
    rospy.spin()
