"""make bench-robustness: the live robustness campaign, the corpus of test/robustness/live run
against a running stack and tallied by outcome (clear error, accepted, traceback, unclear error,
wrong answer, corruption, hang, dead).

By default it starts its own stack on a private master (a free port): the knowledge base on seed
simulation 1, the problem, planner (and a trusting planner) and parsing interfaces, the world
server and nav_multirobot on the doors world (campaign.launch), and the scenario GUI's server
in-process. The dispatcher's trouble cases (nodes killed mid-plan) run only in dispatch.test. With --attach it runs against the master of ROS_MASTER_URI
(the same node names must be up). The core corpus (test/robustness/core, each case a pytest
test asserting its outcome without a ROS master) runs too and joins the tally: a passing case is
as expected, a failed assertion a wrong answer, any other exception a traceback. Besides the
outcomes the table counts two classes across both: silently accepted (a bad request accepted) and
security (a case on the planning nodes' commands and paths or the GUI's files not as expected).
Writes build/bench/robustness.json and prints the table.
"""
import argparse
import json
import os
import socket
import subprocess
import sys
import time
import xml.etree.ElementTree as ElementTree
from collections import Counter

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIVE = os.path.join(ROOT, "test", "robustness", "live")
sys.path.insert(0, LIVE)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_stack():
    port = free_port()
    uri = "http://127.0.0.1:%d/" % port
    os.environ["ROS_MASTER_URI"] = uri
    log = open(os.path.join(ROOT, "build", "bench", "robustness-stack.log"), "w")
    proc = subprocess.Popen(["roslaunch", "-p", str(port), os.path.join(LIVE, "campaign.launch")],
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    return proc, log


def stop_stack(proc) -> None:
    import signal
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)


def gui_results(Outcome, Result, Case):
    """The GUI findings against a GuiServer in this process (no roslaunch is ever started)."""
    import http.client

    from rosplan_multirobot.gui.server import GuiServer
    sys.path.insert(0, os.path.join(ROOT, "test", "robustness", "core"))
    import tempfile

    from test_gui_cases import CASES, SIM1, NoLaunch, files_under, send
    out = tempfile.mkdtemp(prefix="robustness-gui-")
    launcher = NoLaunch()
    server = GuiServer("127.0.0.1", 0, out, launcher=launcher, read_timeout=1.0)
    server.start_background()
    results = []
    try:
        for name, method, path, options, status, kind in CASES:
            case = Case("gui: " + name, "gui", None, None)
            start = time.monotonic()
            before, calls = files_under(out), len(launcher.calls)
            try:
                got, answer = send(server, method, path, **options)
            except (OSError, http.client.HTTPException) as e:
                results.append(Result(case, Outcome.HANG if isinstance(e, socket.timeout) else Outcome.DEAD, str(e)))
                continue
            alive = send(server, "POST", "/api/validate", {"scenario": SIM1})[0] == 200
            if not alive:
                outcome = Outcome.DEAD
            elif len(launcher.calls) != calls or files_under(out) != before:
                outcome = Outcome.CORRUPTION
            elif got >= 500:
                outcome = Outcome.TRACEBACK
            elif got == status and answer.get("ok") is False and (kind is None or answer.get("kind") == kind):
                outcome = Outcome.CLEAR_ERROR
            else:
                outcome = Outcome.UNCLEAR
            results.append(Result(case, outcome, "HTTP %d" % got, time.monotonic() - start))
    finally:
        server.shutdown()
    return results


# Groups whose cases are about commands run, files read or written and paths chosen.
SECURITY_GROUPS = ("planner", "problem", "parser", "gui")


def core_results():
    """(name, outcome, detail) of every case of test/robustness/core, from one pytest run."""
    xml = os.path.join(ROOT, "build", "bench", "robustness-core.xml")
    subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--junitxml", xml,
                    os.path.join(ROOT, "test", "robustness", "core")],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT, timeout=900)
    out = []
    for case in ElementTree.parse(xml).getroot().iter("testcase"):
        name = "%s::%s" % (case.get("classname", ""), case.get("name", ""))
        bad = case.find("failure")
        if bad is None:
            bad = case.find("error")
        if case.find("skipped") is not None:
            out.append((name, "skipped", ""))
        elif bad is None:
            out.append((name, "as asserted", ""))
        else:
            message = bad.get("message", "")
            # an assertion (or pytest.raises seeing nothing raised) is a wrong answer; any other
            # exception escaped the code under test
            asserted = bad.tag == "failure" and message.startswith(("assert", "AssertionError", "Failed:"))
            out.append((name, "wrong answer" if asserted else "traceback", message[:200]))
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "robustness.json"))
    ap.add_argument("--attach", action="store_true", help="use the running master of ROS_MASTER_URI")
    args = ap.parse_args()
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    proc = None
    if not args.attach:
        proc, _ = start_stack()
    try:
        import rospy
        from dispatch_cases import PlanningClient, planning_targets
        from kb_cases import KnowledgeBaseClient, query_cases, target
        from nav_cases import PENDING as NAV_PENDING
        from nav_cases import NavClient, nav_target
        from probe import Case, Outcome, Result, RosoutWatch, run_case
        from robust_world_live import world_target

        from rosplan_multirobot.srv import GetWaypoints
        rospy.init_node("robustness_campaign", anonymous=True, disable_signals=True)
        kb = KnowledgeBaseClient()
        rospy.wait_for_service("/world_server/get_waypoints", timeout=60)
        world = world_target(rospy.ServiceProxy("/world_server/get_waypoints", GetWaypoints))
        nav = NavClient()
        watch = RosoutWatch()
        time.sleep(1.0)
        kb_target = target(kb, watch)
        kb_target.cases += query_cases(kb)
        targets = [kb_target, world, nav_target(nav)]
        # the planning nodes' requests (commands and paths, plan bounds); --attach needs the
        # nodes of campaign.launch and its run_dir
        planning = PlanningClient(os.path.join(os.environ.get("ROS_HOME", "/tmp"), "robustness_campaign"))
        targets += planning_targets(planning)
        from param_cases import param_target, problem_file_target
        targets += [param_target(planning), problem_file_target(planning)]
        results = []
        for t in targets:
            results += [run_case(t, c, watch) for c in t.cases]
        results += gui_results(Outcome, Result, Case)
    finally:
        if proc is not None:
            stop_stack(proc)

    core = core_results()

    def expected(r):
        return Outcome.ACCEPTED if r.case.accept else Outcome.CLEAR_ERROR
    silent = [r.case.name for r in results if not r.case.accept and r.outcome is Outcome.ACCEPTED]
    security = [r.case.name for r in results
                if r.case.group in SECURITY_GROUPS and r.outcome is not expected(r)]
    tally = Counter(r.outcome.value for r in results)
    by_group = {}
    for r in results:
        by_group.setdefault(r.case.group, Counter())[r.outcome.value] += 1
    pending = sorted(r.case.name for r in results if r.case.name in NAV_PENDING)
    unexpected = ["%s [%s]: %s (%s)" % (r.case.name, r.case.group, r.outcome.value, r.detail)
                  for r in results if r.outcome is not expected(r)]
    core_tally = Counter(outcome for _, outcome, _ in core)
    unexpected += ["%s [core]: %s (%s)" % (name, outcome, detail) for name, outcome, detail in core
                   if outcome not in ("as asserted", "skipped")]
    totals = Counter(tally)
    totals["traceback"] += core_tally["traceback"]
    totals["wrong answer"] += core_tally["wrong answer"]
    report = {"cases": len(results) + len(core), "live_cases": len(results), "core_cases": len(core),
              "outcomes": dict(tally), "core_outcomes": dict(core_tally), "totals": dict(totals),
              "silently_accepted": silent, "security": security,
              "by_group": {g: dict(c) for g, c in by_group.items()},
              "not_as_expected": unexpected, "pending_fixes": pending,
              "seconds": sum(r.seconds for r in results)}
    with open(args.out, "w") as f:
        json.dump(report, f, indent=2)
    print("%-18s %6s %6s" % ("outcome", "live", "core"))
    for outcome in Outcome:
        print("%-18s %6d %6d" % (outcome.value, tally.get(outcome.value, 0), core_tally.get(outcome.value, 0)))
    print("%-18s %6s %6d" % ("as asserted", "", core_tally.get("as asserted", 0)))
    print("%-18s %6s %6d" % ("skipped", "", core_tally.get("skipped", 0)))
    print("%-18s %6d %6d   (corpus %d)" % ("total", len(results), len(core), len(results) + len(core)))
    print("%-18s %6d" % ("silently accepted", len(silent)))
    print("%-18s %6d" % ("security", len(security)))
    for g, c in sorted(by_group.items()):
        print("  %-10s %s" % (g, ", ".join("%s %d" % kv for kv in sorted(c.items()))))
    for line in unexpected:
        print("not as expected: " + line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
