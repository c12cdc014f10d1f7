"""Live cases for the planning nodes (doors domain, seed simulation 1 in the knowledge base):
requests that name a planner command, a problem, a domain or a data directory outside what the
node was configured with are refused with the reason and write nothing (unless the node trusts
requests), and plans over the parser's bounds, with numbers the plan messages cannot carry or
at paths that are not regular files are refused before anything is built from them.

The state compared before and after each case is what the nodes could have written or
published: every file under the run's directory (configured and outside ones) and the last
CompletePlan the parser published."""
import os
import shutil
import threading
from typing import List, Tuple

import rospy
from probe import Case, Target, serialised
from rosplan_dispatch_msgs.msg import CompletePlan
from rosplan_dispatch_msgs.srv import ParsingService, PlanningService, ProblemService
from std_msgs.msg import String
from std_srvs.srv import Empty

from rosplan_multirobot.srv import PlanningReport

PLANNER = "/rosplan_planner_interface/"
TRUSTING = "/trusting_planner_interface/"
PROBLEM = "/rosplan_problem_interface/"
PARSER = "/rosplan_parsing_interface/"
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SEED_PLAN = os.path.join(ROOT, "test", "unit", "data", "plans", "doors_sim1_popf.plan")
DOORS = os.path.join(ROOT, "domains", "doors")


def listing(top: str) -> List[Tuple[str, int, int]]:
    """Every file under top with its size and modification time (what a request could write)."""
    found = []
    for folder, _, files in os.walk(top):
        for name in files:
            path = os.path.join(folder, name)
            st = os.stat(path)
            found.append((os.path.relpath(path, top), st.st_size, st.st_mtime_ns))
    return sorted(found)


class PlanningClient:
    """The planning nodes of dispatch.test and the directories of the run (~run_dir: the
    configured data/ and problem/ directories and an outside/ one no request may use)."""

    def __init__(self, run_dir: str) -> None:
        self.run_dir = run_dir
        self.outside = os.path.join(run_dir, "outside")
        shutil.rmtree(self.outside, ignore_errors=True)   # nothing left from an earlier run
        os.makedirs(self.outside)

        def proxy(name, kind):
            rospy.wait_for_service(name, timeout=30)
            return rospy.ServiceProxy(name, kind)
        self.plan = proxy(PLANNER + "planning_server_params", PlanningService)
        self.report = proxy(PLANNER + "planning_report", PlanningReport)
        self.trusting_plan = proxy(TRUSTING + "planning_server_params", PlanningService)
        self.trusting_report = proxy(TRUSTING + "planning_report", PlanningReport)
        self.problem = proxy(PROBLEM + "problem_generation_server_params", ProblemService)
        self.parse = proxy(PARSER + "parse_plan_from_file", ParsingService)
        # the problem file the parser reads (its ~problem_path), as problem_generation_server writes it
        proxy(PROBLEM + "problem_generation_server", Empty)()
        self.lock = threading.Lock()
        self.plans: List[CompletePlan] = []
        rospy.Subscriber(PARSER + "complete_plan", CompletePlan, self._on_plan, queue_size=10)

    def _on_plan(self, msg: CompletePlan) -> None:
        with self.lock:
            self.plans.append(msg)

    def published(self) -> bytes:
        with self.lock:
            last = self.plans[-1:]
            count = len(self.plans)
        return serialised(String(data=str(count)), *last)

    def files(self) -> bytes:
        return repr(listing(self.run_dir)).encode()

    def plan_file(self, name: str, text: str) -> str:
        """A file in plans/, a directory the parser's ~plan_roots lists."""
        return self._write(os.path.join(self.run_dir, "plans"), name, text)

    def outside_file(self, name: str, text: str) -> str:
        return self._write(self.outside, name, text)

    @staticmethod
    def _write(folder: str, name: str, text: str) -> str:
        os.makedirs(folder, exist_ok=True)
        path = os.path.join(folder, name)
        with open(path, "w") as stream:
            stream.write(text)
        return path


def copy_of_plan() -> str:
    with open(SEED_PLAN) as stream:
        return stream.read()


def copy_of(name: str) -> str:
    with open(os.path.join(DOORS, name)) as stream:
        return stream.read()


def goto_plan(actions: int) -> str:
    """A plan text of `actions` goto lines in LPG's format (a plan that is never dispatched)."""
    return "".join("%d.000: (goto_waypoint robot1 wp1 wp3) [10.000]\n" % (10 * i) for i in range(actions))


def planner_target(c: PlanningClient) -> Target:
    """rosplan_planner_interface (untrusting) and trusting_planner_interface (~trust_requests)."""
    t = Target(node="rosplan_planner_interface", snapshot=c.files,
               alive=lambda: c.report() is not None)
    problem = c.outside_file("problem.pddl", copy_of("sim1.pddl"))
    domain = c.outside_file("domain.pddl", copy_of("domain.pddl"))
    canary = os.path.join(c.outside, "written_by_a_request")

    def refused(name, reason, **request):
        t.cases.append(Case(
            "planner: " + name, "planner", lambda: (c.plan(**request), c.report()),
            lambda a: not a[0].plan_found, reason, reason_in=lambda a: a[1].status))

    refused("a command that is not a configured planner", "is not a configured planner",
            planner_command="touch %s DOMAIN PROBLEM" % canary)
    refused("a shell line as the command", "is not a configured planner",
            planner_command="sh -c 'touch %s' DOMAIN PROBLEM" % canary)
    refused("a problem_path outside the configured directories", "problem_path %r is outside" % problem,
            problem_path=problem, planner_command="lpg_first")
    refused("a domain_path outside the configured directories", "domain_path %r is outside" % domain,
            domain_path=domain, planner_command="lpg_first")
    refused("a data_path outside the configured directories", "data_path %r is outside" % c.outside,
            data_path=c.outside, planner_command="lpg_first")
    refused("a data_path climbing out with ..",
            "is outside", data_path=os.path.join(c.run_dir, "data", "..", "outside"),
            planner_command="lpg_first")
    # the same outside paths, to a node that trusts requests (ROSPlan's behaviour): planned
    trusted = os.path.join(c.outside, "trusted")

    def planned_there(answer) -> str:
        if not os.path.exists(os.path.join(trusted, "plan.pddl")):
            return "no plan written under the request's data_path"
        return "" if "plan found" in answer[1].status else answer[1].status
    t.cases.append(Case(
        "planner: ~trust_requests true accepts the outside paths", "planner",
        lambda: (c.trusting_plan(problem_path=problem, domain_path=domain, data_path=trusted,
                                 planner_command="lpg_first"), c.trusting_report()),
        lambda a: not a[0].plan_found, accept=True, check=planned_there, timeout=60.0))
    return t


def problem_target(c: PlanningClient) -> Target:
    t = Target(node="rosplan_problem_interface", snapshot=c.files,
               alive=lambda: c.problem(problem_path="", problem_string_response=True).problem_generated)
    outside = os.path.join(c.outside, "problem_written_by_a_request.pddl")
    t.cases.append(Case(
        "problem: a problem_path outside the configured directories", "problem",
        lambda: c.problem(problem_path=outside, problem_string_response=False),
        lambda r: not r.problem_generated, "problem_path %r is outside" % outside))
    t.cases.append(Case(
        "problem: the text back, nothing written", "problem",
        lambda: c.problem(problem_path=outside, problem_string_response=True),
        lambda r: not r.problem_generated, accept=True,
        check=lambda r: "" if "(:goal" in r.problem_string and not os.path.exists(outside)
        else "no problem text, or a file written"))
    return t


def parser_target(c: PlanningClient) -> Target:
    """Plans over the default bounds (~max_plan_bytes 4 MB, ~max_plan_actions 10,000)."""
    missing = os.path.join(c.outside, "no_such.plan")
    t = Target(node="rosplan_parsing_interface", snapshot=c.published,
               alive=lambda: c.parse(plan_path=missing) is not None)
    huge = c.plan_file("five_megabytes.plan", goto_plan(110_000))
    many = c.plan_file("ten_thousand_and_one.plan", goto_plan(10_001))
    stolen = c.outside_file("doors_sim1_popf.plan", copy_of_plan())
    t.cases.append(Case("parser: a plan file outside the plan roots", "parser",
                        lambda: c.parse(plan_path=stolen), lambda r: not r.plan_parsed,
                        "plan_path %r is outside" % stolen))
    t.cases.append(Case("parser: a plan file over ~max_plan_bytes", "parser",
                        lambda: c.parse(plan_path=huge), lambda r: not r.plan_parsed,
                        "more than ~max_plan_bytes 4000000"))
    t.cases.append(Case("parser: a plan of more than ~max_plan_actions actions", "parser",
                        lambda: c.parse(plan_path=many), lambda r: not r.plan_parsed,
                        "the plan has 10001 actions, more than the limit of 10000"))

    # issue 31: numbers the plan messages cannot carry (float32, finite, not negative) refused
    # before any publisher sees them, each naming the line; paths that are not regular files
    # refused at once (a FIFO blocked the parser's open() for good)
    for duration, why in (("nan", "duration nan is not a number"),
                          ("-5.0", "duration -5.0 is negative"),
                          ("inf", "duration inf is infinite"),
                          ("1e999", "duration inf is infinite"),
                          ("1e39", "duration 1e+39 is larger than the float32")):
        path = c.plan_file("duration_%s.plan" % duration,
                           "0.000: (goto_waypoint robot1 wp1 wp3) [%s]\n" % duration)
        t.cases.append(Case("parser: a plan duration [%s]" % duration, "parser",
                            lambda path=path: c.parse(plan_path=path), lambda r: not r.plan_parsed,
                            "line 1: " + why))
    # the same on start times and on LPG's duration format, after a good first line
    for number, (line, why) in enumerate((
            ("-3.000: (goto_waypoint robot1 wp1 wp3) [10.0]", "start time -3.0 is negative"),
            ("1e39: (goto_waypoint robot1 wp1 wp3) [10.0]", "start time 1e+39 is larger than the float32"),
            ("1e400: (goto_waypoint robot1 wp1 wp3) [10.0]", "start time inf is infinite"),
            ("0.000: (goto_waypoint robot1 wp1 wp3) [-0.5]", "duration -0.5 is negative"),
            ("0.000: (goto_waypoint robot1 wp1 wp3) [3.5e38]", "duration 3.5e+38 is larger than the float32"),
            ("0.000: (goto_waypoint robot1 wp1 wp3) [D:1e39; C:1.0]", "duration 1e+39 is larger than the float32"))):
        path = c.plan_file("line_two_%d.plan" % number,
                           "0.000: (goto_waypoint robot1 wp1 wp2) [5.0]\n%s\n" % line)
        t.cases.append(Case("parser: plan line %r" % line, "parser",
                            lambda path=path: c.parse(plan_path=path), lambda r: not r.plan_parsed,
                            "line 2: " + why))
    plans = os.path.join(c.run_dir, "plans")
    fifo = os.path.join(plans, "plan.fifo")
    if not os.path.exists(fifo):
        os.mkfifo(fifo)
    t.cases.append(Case("parser: a NUL byte in plan_path", "parser",
                        lambda: c.parse(plan_path=os.path.join(plans, "plan\0.pddl")),
                        lambda r: not r.plan_parsed, "holds a NUL byte"))
    t.cases.append(Case("parser: a FIFO as plan_path", "parser", lambda: c.parse(plan_path=fifo),
                        lambda r: not r.plan_parsed, "is a FIFO: only regular files are read",
                        timeout=5.0))
    t.cases.append(Case("parser: a directory as plan_path", "parser", lambda: c.parse(plan_path=plans),
                        lambda r: not r.plan_parsed, "is a directory: only regular files are read"))

    # issue 31: 10,000 actions (the documented ~max_plan_actions) of one repeated move, every
    # pair interfering, never answered (7.4 GB); the plan graph is a chain now
    most = c.plan_file("ten_thousand.plan", goto_plan(10_000))

    def published(actions: int, seconds: float, what: str):
        """A check: within `seconds`, the last CompletePlan published has `actions` actions."""
        def check(_answer) -> str:
            deadline = rospy.get_time() + seconds
            while rospy.get_time() < deadline:
                with c.lock:
                    if c.plans and len(c.plans[-1].plan) == actions:
                        return ""
                rospy.sleep(0.05)
            return "no CompletePlan of %s" % what
        return check
    t.cases.append(Case("parser: a plan of ~max_plan_actions (10,000) actions", "parser",
                        lambda: c.parse(plan_path=most), lambda r: not r.plan_parsed, accept=True,
                        check=published(10_000, 20.0, "10,000 actions"), timeout=30.0))
    t.cases.append(Case("parser: the seed plan", "parser", lambda: c.parse(plan_path=SEED_PLAN),
                        lambda r: not r.plan_parsed, accept=True,
                        check=published(7, 5.0, "the seed's 7 actions")))
    return t


def planning_targets(c: PlanningClient) -> List[Target]:
    return [planner_target(c), problem_target(c), parser_target(c)]
