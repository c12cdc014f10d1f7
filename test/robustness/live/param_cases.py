"""Live cases for the planning nodes' parameters and files: a ~planner_command, ~data_path or
~problem_path changed with rosparam after start-up is checked as a request's would be (upstream's
planning_server reads them at every call and runs what they say), ~trust_requests set at run
time changes nothing, and a file that the node did not write is never overwritten, even inside
the directories a request may name (a bag or master.log beside the problem).

Each case restores the parameter it changed; the state compared is every file under the run's
directory (PlanningClient.files)."""
import os
from typing import Callable, Dict

import rospy
from dispatch_cases import PLANNER, PlanningClient, copy_of
from probe import Case, Target
from std_srvs.srv import Empty


class ParamClient:
    """rosparam and the parameterless planning_server of the untrusting planner interface."""

    def __init__(self, c: PlanningClient) -> None:
        self.c = c
        rospy.wait_for_service(PLANNER + "planning_server", timeout=30)
        self.planning_server = rospy.ServiceProxy(PLANNER + "planning_server", Empty)

    def plan_with(self, params: Dict[str, object]) -> str:
        """Set the parameters, call planning_server, put them back: '' when it planned, else the
        error answer (an Empty service refuses with an error)."""
        saved = {k: rospy.get_param(PLANNER + k, None) for k in params}
        for k, v in params.items():
            rospy.set_param(PLANNER + k, v)
        try:
            self.planning_server()
            return ""
        except rospy.ServiceException as error:
            return str(error) or "refused"
        finally:
            for k, v in saved.items():
                if v is None:
                    rospy.delete_param(PLANNER + k)
                else:
                    rospy.set_param(PLANNER + k, v)


def param_target(c: PlanningClient) -> Target:
    p = ParamClient(c)
    t = Target(node="rosplan_planner_interface", snapshot=c.files,
               alive=lambda: c.report() is not None)
    canary = os.path.join(c.outside, "written_by_a_parameter")
    problem = c.outside_file("param_problem.pddl", copy_of("sim1.pddl"))

    def refused(name: str, reason: str, params: Dict[str, object]) -> None:
        t.cases.append(Case("planner params: " + name, "planner",
                            lambda: p.plan_with(params), lambda a: bool(a), reason,
                            reason_in=lambda a: str(a)))

    refused("a shell line as ~planner_command at run time", "is not a configured planner",
            {"planner_command": "/bin/sh -c 'id > %s' DOMAIN PROBLEM" % canary})
    refused("a program as ~planner_command at run time", "is not a configured planner",
            {"planner_command": "touch %s DOMAIN PROBLEM" % canary})
    refused("~trust_requests set at run time does not open ~planner_command",
            "is not a configured planner",
            {"trust_requests": True, "planner_command": "touch %s DOMAIN PROBLEM" % canary})
    refused("~data_path outside the roots at run time", "is outside",
            {"data_path": os.path.join(c.outside, "tree", "made", "by", "a", "parameter")})
    refused("~data_path at the filesystem root at run time", "is outside", {"data_path": "/"})
    refused("~problem_path outside the roots at run time", "is outside", {"problem_path": problem})

    refused("a command substitution after a template name", "is not a configured planner",
            {"planner_command": "lpg_first $(touch %s)" % canary})
    refused("a configured command with a second command after ';'", "is not a configured planner",
            {"planner_command": "lpg_first; touch %s" % canary})
    refused("~planner_command as a list", "is not a configured planner",
            {"planner_command": ["/bin/sh", "-c", "touch %s" % canary]})
    refused("~data_path climbing out with '..'", "is outside",
            {"data_path": os.path.join(c.run_dir, "data", "..", "..", "..", "escaped")})
    link = os.path.join(c.run_dir, "data", "link_out")
    os.makedirs(os.path.dirname(link), exist_ok=True)    # a fresh run_dir has no data/ yet
    if not os.path.lexists(link):
        os.symlink(c.outside, link)
    refused("~data_path a symbolic link inside the roots to outside", "is outside", {"data_path": link})
    refused("~problem_path at /etc/passwd", "is outside", {"problem_path": "/etc/passwd"})
    refused("~domain_path outside the roots at run time", "is outside",
            {"domain_path": c.outside_file("param_domain.pddl", copy_of("domain.pddl"))})
    refused("~trust_requests set at run time does not open ~data_path", "is outside",
            {"trust_requests": True, "data_path": "/"})

    # files beside the configured ones that the node did not write
    foreign_dir = os.path.join(c.run_dir, "problem", "foreign")
    os.makedirs(foreign_dir, exist_ok=True)
    for name in ("plan.pddl", "master.log"):
        with open(os.path.join(foreign_dir, name), "w") as stream:
            stream.write("someone else's %s\n" % name)
    refused("~data_path under the roots holding someone else's plan.pddl",
            "was not written by this node", {"data_path": foreign_dir})

    def request(send: Callable[[], object], name: str, reason: str) -> None:
        t.cases.append(Case("planner params: " + name, "planner", send,
                            lambda a: not a[0].plan_found, reason, reason_in=lambda a: a[1].status))
    request(lambda: (c.plan(data_path=foreign_dir, planner_command="lpg_first"), c.report()),
            "a request's data_path holding someone else's plan.pddl", "was not written by this node")

    def planned(answer: object) -> str:
        return "" if answer == "" else "planning_server refused a template name: %s" % answer
    t.cases.append(Case("planner params: a template name as ~planner_command at run time",
                        "planner", lambda: p.plan_with({"planner_command": "lpg_first"}),
                        lambda a: False, accept=True, check=planned, timeout=60.0))
    return t


def problem_file_target(c: PlanningClient) -> Target:
    """The problem interface never overwrites a file it did not write beside its ~problem_path."""
    t = Target(node="rosplan_problem_interface", snapshot=c.files,
               alive=lambda: c.problem(problem_path="", problem_string_response=True).problem_generated)
    beside = os.path.join(c.run_dir, "problem")
    for name in ("master.log", "run.bag"):
        with open(os.path.join(beside, name), "w") as stream:
            stream.write("not the stack's %s\n" % name)
        path = os.path.join(beside, name)
        t.cases.append(Case(
            "problem: problem_path at an existing %s beside ~problem_path" % name, "problem",
            lambda path=path: c.problem(problem_path=path, problem_string_response=False),
            lambda r: not r.problem_generated, "was not written by this node"))
    link = os.path.join(beside, "link.pddl")
    if not os.path.lexists(link):
        os.symlink(os.path.join(beside, "master.log"), link)
    t.cases.append(Case(
        "problem: problem_path a symbolic link beside ~problem_path", "problem",
        lambda: c.problem(problem_path=link, problem_string_response=False),
        lambda r: not r.problem_generated, "is a symbolic link"))
    os.makedirs(os.path.join(beside, "foreign"), exist_ok=True)
    fifo = os.path.join(beside, "problem.fifo")
    if not os.path.exists(fifo):
        os.mkfifo(fifo)
    for name, path, reason in (("a FIFO", fifo, "exists and is not a regular file"),
                               ("a directory", os.path.join(beside, "foreign"), "exists and is not a regular file"),
                               ("'..' out of the roots", os.path.join(beside, "..", "..", "escaped.pddl"), "is outside")):
        t.cases.append(Case(
            "problem: problem_path %s" % name, "problem",
            lambda path=path: c.problem(problem_path=path, problem_string_response=False),
            lambda r: not r.problem_generated, reason, timeout=5.0))
    fresh = os.path.join(beside, "fresh_by_request.pddl")
    if os.path.exists(fresh):
        os.remove(fresh)
    t.cases.append(Case(
        "problem: a new problem_path beside ~problem_path is written", "problem",
        lambda: c.problem(problem_path=fresh, problem_string_response=False),
        lambda r: not r.problem_generated, accept=True,
        check=lambda r: "" if os.path.isfile(fresh) else "no file written"))
    return t
