"""Planning time and makespan of every shipped problem (domains/), per planner command.

    python -m rosplan_multirobot.bench.planner_runs [--out build/bench/planning.json] [lpg_first lpg kairos]

Each run goes through plan_problem, so the figures are for validated plans only.
"""
import argparse
import json
import os
import sys
import tempfile
from typing import Any, Dict, List, Optional, Sequence

from rosplan_multirobot.pddl import load_domain, load_problem
from rosplan_multirobot.planning.planner import plan_problem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SHIPPED_PROBLEMS = [("travel", "problem_min.pddl"), ("travel", "problem_max.pddl"), ("doors", "sim1.pddl"),
                 ("doors", "sim2.pddl"), ("blocks2", "problem.pddl"), ("rover", "problem.pddl")]
POPF_ROVER_MAKESPAN = 98.916   # POPF's plan of the rover problem, the reference makespan


def measure(commands: Sequence[str], timeout: float = 60.0) -> List[Dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="planning_measure_") as data_path:
        for folder, name in SHIPPED_PROBLEMS:
            domain_path = os.path.join(ROOT, "domains", folder, "domain.pddl")
            problem_path = os.path.join(ROOT, "domains", folder, name)
            domain = load_domain(domain_path)
            problem = load_problem(problem_path, domain)
            for command in commands:
                result = plan_problem(domain, problem, domain_path, problem_path, command, timeout, data_path)
                rows.append({"problem": "%s/%s" % (folder, name), "planner": command, "ok": result.ok,
                             "planning_time_s": round(result.planning_time, 3),
                             "makespan_s": round(result.makespan, 3), "actions": len(result.steps),
                             "reason": result.reason})
    return rows


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("commands", nargs="*", default=["lpg_first", "lpg", "kairos"])
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "planning.json"))
    args = parser.parse_args(argv)
    rows = measure(args.commands)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as stream:
        json.dump({"popf_rover_makespan_s": POPF_ROVER_MAKESPAN, "runs": rows}, stream, indent=2)
    print("| problem | planner | valid plan | planning time (s) | makespan (s) | actions |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        status = "yes" if row["ok"] else "no: " + row["reason"]
        print("| %s | %s | %s | %.3f | %.3f | %d |" % (row["problem"], row["planner"], status,
                                                     row["planning_time_s"], row["makespan_s"], row["actions"]))
    print("rover: POPF (reference) makespan %.3f s" % POPF_ROVER_MAKESPAN)
    return 0


if __name__ == "__main__":
    sys.exit(main())
