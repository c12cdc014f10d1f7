"""The table of upstream's gtest results: build/bench/upstream-gtests.md and .json.

Reads each suite's rostest --text log (tools/upstream-gtests.sh) for gtest's own lines
([ RUN ], [ OK ], [ FAILED ] and the failure text between them), and the suite's source for the
list of its tests, so a test the binary never reached (a crash or the .test's time-limit) is
listed too. EXPLAINED says why a failing test fails against this stack: a rule of this project
(docs/security.md) or what it needs that is not here (POPF's exact plan).
Standard library only.
"""

import argparse
import json
import re
import sys
from pathlib import Path

ANSI = re.compile(r"\x1b\[[0-9;]*m")
RUN = re.compile(r"^\[ RUN      \] (\w+)\.(\w+)")
OK = re.compile(r"^\[       OK \] (\w+)\.(\w+) \(")
FAILED = re.compile(r"^\[  FAILED  \] (\w+)\.(\w+) \(")
DECLARED = re.compile(r"GTEST_TEST\((\w+),\s*(\w+)\)")

# why a test fails (or passes) here, when that is a rule of this project or needs what is not
# here; docs/rosplan-compatibility.md#upstreams-gtest-suites has the longer story
EXPLAINED = {
    "PlannerInterfaceTests.Test1_plan_found":
        "rule: the request names the planner command (master's common/bin/popf), not a configured "
        "planner: refused unless ~trust_requests (docs/security.md); and POPF is not shipped here",
    "PlannerInterfaceTests.Test2_format_published_on_planner_output":
        "rule: as Test1, so no planner output comes and the test waits for it until the time-limit; "
        "with ~trust_requests and a POPF binary it would compare POPF's exact output",
    "PlannerInterfaceTests.Test3_problem_without_solution":
        "passes because the request is refused (plan_found false), not because a planner found no plan",
    "PlannerInterfaceTests.Test4_invalid_pddl_syntax":
        "passes because the request is refused (plan_found false), not because the problem was rejected",
    "ParsingInterfaceTests.Test2_parse_plan_from_file":
        "deliberate: the test's plan_path has a typo (amaron) and master answers plan_parsed true for any "
        "file, publishing an empty plan; here a file that cannot be read (or lies outside the plan roots, "
        "unless ~trust_requests) is not parsed",
    "PlanDispatchTests.Test2_published_action_dispatch":
        "needs POPF's exact plan: the latched last dispatch is checked against POPF's (action 11, "
        "duration 3); this stack's planner finds another plan",
}


def declared_tests(source: Path) -> list[str]:
    return [name for _, name in DECLARED.findall(source.read_text())]


def parse_log(text: str) -> tuple[dict[str, str], dict[str, str], str]:
    """Each test's result (pass / fail) and failure text, and what ended an unfinished run."""
    results: dict[str, str] = {}
    details: dict[str, str] = {}
    running: str | None = None
    lines: list[str] = []
    for line in text.splitlines():
        if m := RUN.match(line):
            running, lines = m.group(2), []
        elif (m := OK.match(line)) and m.group(2) == running:
            results[running] = "pass"
            running = None
        elif (m := FAILED.match(line)) and m.group(2) == running:
            results[running] = "fail"
            details[running] = summarize(lines)
            running = None
        elif running is not None:
            lines.append(line)
    ended = ""
    hung = unfinished(text)
    if hung and running is None:    # finished once the time-limit took the nodes down
        details[hung] = "hung: the .test's time-limit stopped it" + ("; " + details[hung] if hung in details else "")
    if running is not None:
        if re.search(r"max time \[[0-9.]+s\] allotted", text) or "time-limit" in text:
            ended = "hung: killed at the .test's time-limit"
        elif re.search(r"exit code -11|Segmentation fault|SIGSEGV", text):
            ended = "crashed (segmentation fault)"
        else:
            ended = "did not finish"
        results[running] = "fail"
        details[running] = ended + ("; " + summarize(lines) if summarize(lines) else "")
    return results, details, ended


def summarize(lines: list[str]) -> str:
    """gtest's failure text, one line: the assertion and its values, not the file positions."""
    kept = []
    for line in lines:
        line = ANSI.sub("", line).strip()
        if line.startswith(("[ROSTEST]", "...", "====", "shutting down")) or re.match(r"^\[\w+-\d+\]", line):
            break       # rostest's teardown after the time-limit, not the test's own text
        if not line or line.startswith(("[INFO]", "[WARN]", "[ WARN]", "[ INFO]", "[ERROR]", "[DEBUG]")):
            continue
        if re.match(r"^\S+:\d+: Failure$", line):
            kept.append("|")
            continue
        if kept:
            kept.append(line)
    text = " ".join(kept).replace("| ", "; ").strip("; |")
    return text if len(text) <= 300 else text[:297] + "..."


TIMED_OUT = re.compile(r"max time \[[0-9.]+s\] allotted")
DURATION = re.compile(r"^\[  FAILED  \] \w+\.(\w+) \((\d+) ms\)")


def unfinished(text: str) -> str:
    """The test that hung: the one running when the log ended, or, when rostest stopped the
    launch at the .test's time-limit (the nodes gone, the test's wait loop ends and it fails),
    the longest failed test. '' when none did."""
    running = ""
    for line in text.splitlines():
        if m := RUN.match(line):
            running = m.group(2)
        elif (m := OK.match(line) or FAILED.match(line)) and m.group(2) == running:
            running = ""
    if running or not TIMED_OUT.search(text):
        return running
    durations = [(int(m.group(2)), m.group(1)) for m in map(DURATION.match, text.splitlines()) if m]
    return max(durations)[1] if durations else ""


def main() -> None:
    if len(sys.argv) == 3 and sys.argv[1] == "--unfinished":   # tools/upstream-gtests.sh's reruns
        print(unfinished(Path(sys.argv[2]).read_text(errors="replace")))
        return
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--source", required=True, help="where the test sources came from")
    parser.add_argument("--sources", required=True, type=Path, help="the overlay packages (their test/src)")
    parser.add_argument("--md", required=True, type=Path)
    parser.add_argument("--json", required=True, type=Path)
    parser.add_argument("runs", nargs="+", help="suite:mode:log[,log of a rerun without the tests that hung]")
    args = parser.parse_args()
    rows = []
    modes: list[str] = []
    by_test: dict[tuple[str, str], dict[str, object]] = {}
    for run in args.runs:
        suite, mode, logs = run.split(":", 2)
        if mode not in modes:
            modes.append(mode)
        source = next(args.sources.glob(f"*/test/src/{suite}.cpp"))
        results: dict[str, str] = {}
        details: dict[str, str] = {}
        for log in logs.split(","):
            # a rerun's results replace those of the pass that hung (tests after the hang failed
            # because the nodes were gone); the test that hung keeps its own
            got, why, _ = parse_log(Path(log).read_text(errors="replace"))
            for test, result in got.items():
                results[test] = result
                details.pop(test, None)
                if test in why:
                    details[test] = why[test]
        for test in declared_tests(source):
            row = by_test.setdefault((suite, test), {"suite": suite, "test": test, "results": {}, "details": {}})
            row["results"][mode] = results.get(test, "not run")  # type: ignore[index]
            if test in details:
                row["details"][mode] = details[test]  # type: ignore[index]
    for (suite, test), row in by_test.items():
        reason = EXPLAINED.get(f"{suite}.{test}", "")
        results = row["results"]
        assert isinstance(results, dict)
        if results.get("cold") != "pass" and results.get("warm") == "pass" and not reason:
            reason = ("start-up: passes once the services are up; cold, a service was not up within the "
                      "1 s the suite waits (docs/rosplan-compatibility.md#services-within-1-s-of-a-nodes-start)")
        row["reason"] = reason
        rows.append(row)
    args.json.write_text(json.dumps({"source": args.source, "modes": modes, "tests": rows}, indent=1) + "\n")
    out = [
        "# ROSPlan master's gtest suites against this stack",
        "",
        f"`make upstream-gtests` (tools/upstream-gtests.sh), test sources from {args.source}.",
        "cold: master's .test unchanged (its test waits 1 s for each service); warm: the test starts once",
        "the services its suite names are up. A suite in which a test hung until the .test's time-limit ran",
        "again without it (the nodes are gone after the time-limit): each result is from the last pass that ran",
        "the test.",
        "",
        "| suite | test | " + " | ".join(modes) + " | reason |",
        "| --- | --- | " + " | ".join("---" for _ in modes) + " | --- |",
    ]
    for row in rows:
        results = row["results"]
        details = row["details"]
        assert isinstance(results, dict) and isinstance(details, dict)
        reason = str(row["reason"])
        seen = {str(d) for d in details.values()}
        failure = " / ".join(f"{m}: {details[m]}" for m in modes if m in details) if len(seen) > 1 else "".join(seen)
        text = "; ".join(t for t in (reason, failure) if t).replace("|", "\\|")
        out.append(f"| {row['suite']} | {row['test']} | " + " | ".join(str(results.get(m, "")) for m in modes)
                   + f" | {text} |")
    for mode in modes:
        passed = sum(1 for r in rows if r["results"].get(mode) == "pass")  # type: ignore[attr-defined]
        out.append("")
        out.append(f"{mode}: {passed}/{len(rows)} passed")
    args.md.write_text("\n".join(out) + "\n")
    print(f"upstream-gtests: {args.md} and {args.json}")
    for mode in modes:
        passed = sum(1 for r in rows if r["results"].get(mode) == "pass")  # type: ignore[attr-defined]
        print(f"upstream-gtests: {mode}: {passed}/{len(rows)} passed")


if __name__ == "__main__":
    main()
