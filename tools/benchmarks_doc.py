#!/usr/bin/env python3
"""make bench-doc: writes docs/benchmarks.md from the results in build/bench/.

For each benchmark the page has what it measures and how to run it (the prose below, kept here
and not in the README) and its latest results: build/bench/<name>.md when the benchmark wrote
one, else a table made from build/bench/<name>.json. A benchmark with neither keeps the results
block the page already had (with the date and machine written into that block when it was
made), so regenerating after running one benchmark does not drop the others.

Stdlib only: runs on Debian's /usr/bin/python3 or the venv's python, no workspace needed.

    python3 tools/benchmarks_doc.py [--bench-dir build/bench] [--out docs/benchmarks.md]
"""
import argparse
import datetime
import json
import os
import re
import socket
import sys
from typing import Any, Callable, Dict, List, Optional, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN = "<!-- results:%s -->"
END = "<!-- /results:%s -->"

# (result file stem, title, command, what it measures). The title becomes the section's anchor
# that other documents link to (fleets.md, planning.md, simulator.md): keep titles stable.
BENCHMARKS: List[Tuple[str, str, str, str]] = [
    ("kb", "Knowledge base", "make bench-kb", """\
The knowledge base with 10,000 facts loaded: the core's condition evaluation (a goto's at-start
and over-all conditions) and query, `query_state` and `update_array` through ROS on a private
master, and removing 10,000 instances (each with a fact) in one `update_array`, in the core and
through ROS, beside the baseline of one pass over the facts per removed instance."""),
    ("planning", "Task planners", "make bench-planning", """\
Every shipped problem, then generated warehouse problems (`domains/warehouse/generate.py`: a dock
per robot, two pick stations per robot, goal: every station visited, metric: makespan) for 8, 16
and 32 robots, with every planner template and the default `portfolio` in one run, every plan
validated; 60 s limit per planner run (`python bench/planning.py --fleets 8 16 32 --timeout 45`
sets another). The templates are described in [planning.md](planning.md#the-planner). Planning
times are wall times; for the warehouses "CPU s" is the planners' own CPU time (both members
together for the portfolio) and "vs -quality" the makespan over `lpg`'s. The rover problem's
reference is POPF's plan of it, makespan 98.9 s (`POPF_ROVER_MAKESPAN` in
`src/rosplan_multirobot/bench/planner_runs.py`)."""),
    ("plan_graph", "Plan graph", "make bench-plan_graph", """\
Building the plan graph (the parser's EsterelPlan, the dispatcher's dependencies) against plan
size, beside the pairwise baseline (every pair of happenings checked, every interference an
edge), on plans of 8 robots of three shapes (`ring`: every move increases one shared counter;
`repeat`; `pingpong`). With a built workspace each parse includes building and serialising the
CompletePlan and EsterelPlan messages, as the parsing interface does. Plans of 10,000 actions
must parse within 10 s and 500 MB."""),
    ("dispatch", "Dispatch modes", "make bench-dispatch", """\
The dispatcher core in an offline discrete-event simulation running the same action lifecycle
as the live interfaces (`actions/lifecycle.py`): 200 runs per row with realised duration =
planned x uniform[0.5, 1.5] (fixed seeds), and one exact run. The lower bound (LB) is the longest
path through the plan's partial order with the realised durations. Replanning here is plan
repair: the remaining actions are re-dispatched from the current state (no planner call, zero
replan time). For your own domain: `python -m rosplan_multirobot.dispatch.compare DOMAIN PROBLEM
[--plan FILE] [--robot-key KEY] [--noise 0.5] [--runs 200]` (plans with LPG when no plan is
given). `rover_<mode>.test` replays each live ROSPlan mode's bag on the PDDL semantics: no action
starts with a false condition."""),
    ("mapf", "Multi-agent path finding", "make bench-mapf", """\
nav_multirobot's grid planner (prioritized space-time A*, four-connected, vertex and swap
conflicts, parked robots) against `pymapf` 0.9.0 on the same MovingAI instances (`bench/mapf/`)
in the same run, 30 s budget; every solution checked by an independent conflict checker. Then
the complete search (`nav/complete`: LaCAM over PIBT, pure Python) at each map's largest agent
count, each solver stopped at its first solution, every solution (the other solvers' too)
checked by the same checker plus start and goal endpoints; SoC/LB = sum of costs over the sum
of start-goal distances. `lacam3` is LaCAM3 (C++, github.com/Kei18/lacam3, built outside the
project and given as `LACAM=path/to/build/main make bench-mapf`) with its defaults minus the
anytime part (`--no-star`); `lacam3-vanilla` is its `--no-all` mode (plain LaCAM, no swap);
`pymapf-*` are pymapf 0.9.0's pure-Python PIBT and LaCAM; the last column is the solver's time
over LaCAM3's at equal N. room-32-32-4's scenario holds 341 agents. Times on a shared 2-core
machine vary by about 2x between runs, and ours on room-32-32-4 with the random seed (0.2-5.7 s for
seeds 0-2; on the other maps seeds 0-2 stay within 0.1-0.2 s, 0.1-0.2 s, 1.7-2.0 s and
2.3-2.7 s). The heading model's line is simulation 2's eight requests."""),
    ("roadmap", "Roadmap backend", "make bench-roadmap", """\
The 8 robots of simulation 2 on the corridors and on an open plaza, grid against OMPL roadmap.
The first columns are the plans and the plans driven exactly on time in the simulator; the
"executed" columns are the robots' own executor (`execution/`) driving the same plans in the
simulator with the speeds of `sim2.launch speed_perturbation:=0.3` (±30 %), a 20 Hz control loop
and progress reports 0.1 s late. The second table: sim2's eight requests arriving at once in 20
seeded random orders, planned one by one in arrival order or as one batch. Driven on time, the
grid plans touch (the grid lets a robot enter a cell another is leaving at 90°: the executor's
synchronisation keeps grid runs contact-free); the roadmap keeps 0.46 m between robot centres
by construction. The roadmap robots stop at every roadmap vertex to turn, which costs time in
the corridors and is made up in the open plaza (shorter paths)."""),
    ("sim", "Simulator", "make bench-sim", """\
Real-time factor reached headless (physics step 0.01 s). The core is the pybullet simulator alone
(best of 3 runs of 20 sim s); the node is `bullet_sim` at `real_time_factor:=0` on a private
master, odom + tf at 50 Hz sim time, every odom topic and `/tf` subscribed by one other process,
5 wall s, in the same run. "node RTF (cpu)" is sim seconds per CPU second of the node (what it
reaches on a free core); the CPU columns are % of one core. Robots in this benchmark drive into
walls on purpose (contacts). `python bench/sim.py --profile` adds a cProfile of the core and a
py-spy profile of the node."""),
    ("fleet", "Fleets in the simulator core", "make bench-fleet", """\
20 seeded random warehouse missions (`worlds/warehouse.yaml`) each with 8, 16 and 32 robots on
both nav backends through the same executor in the simulator core (`execution/simulated`, no
ROS; sim time, so only planning and wall times depend on the machine's load): success rate,
makespan against the sum-of-single-robot lower bound (LB), local repairs, replans, yield moves,
contacts and planning time per request. `python bench/fleet.py --backends grid --sizes 8,16
--missions 20 [--first N]` runs a part; `--merge` joins parts."""),
    ("fleet_generated", "Fleets on generated warehouses", "make bench-fleet-generated", """\
The same executor on 20 generated warehouses (`scenario/warehouses.py`, seeds 0 to 19: rack
blocks, one-cell aisles, dead ends, a one-cell door corridor to rooms, at least five robots
crossing it each way) at 16 and 32 robots on both backends, with no drive stopped and with two
stopped half-way (`bench/fleet_generated.py`; `BENCH_ARGS="--backends grid"` runs one backend)."""),
    ("lifelong", "Missions that never end", "make bench-lifelong", """\
Transport orders (a pickup waypoint, then a drop waypoint; `scenario/orders.py`: Poisson
arrivals, seeded, about a quarter of them through the door corridor) arriving for 600 s of sim
time while 16 and 32 robots work, in the shipped warehouse and two generated ones, on the grid
backend (`--backends grid,roadmap` adds the roadmap's rows), through the same executor in the
simulator core (`execution/lifelong.OrderFeed` feeding `execution/simulated.run_fleet`). Each
fleet runs the same orders, starts and speeds under two policies: `splice` (an order goes at
once to the nearest idle robot, else to the first robot to become idle: what `rosplan_mission`
does) and `wait_for_plan` (orders arriving while a batch runs wait until every robot of it has
finished, then go out together, one per robot, nearest first: `~splice_goals false`). Tasks per
hour, time from an order's arrival to its completion (over the completed orders), utilisation
(robot time with an order or driving), local repairs, replans, contacts, and splice's tasks per
hour over wait_for_plan's. `--quick` is a smoke run (16 robots, shipped warehouse, 300 s)."""),
    ("lifelong_live", "Missions that never end, live", "make bench-lifelong-live", """\
An order stream on the shipped warehouse through the whole stack, run by the scenario tool
(`bench/lifelong_live.py`): 16 carriers of `docs/examples/depot`'s domain (travel, lift,
lower), each order a new crate at a rack face to be brought to the staging area or a dock, fed by
`order_feeder` through `rosplan_mission ~add_goals` and planned by `decompose`. The same orders
run twice, spliced into the running plan and with `splice_goals:=false` (each round waits for the
running plan to end). Tasks per hour count the orders finished while orders still arrive; the
time from order to completion is over those; utilisation is robot time with an action running.
Planning rounds run in wall time while sim time goes on, so the figures depend on the machine's
load, given with them."""),
    ("fleet_live", "The whole stack live", "make bench-fleet-live", """\
The whole stack — knowledge base, planner, dispatcher, nav_multirobot, the Bullet simulator, the
robots in one `fleet_host`, the bag recorder — on `worlds/plaza50.yaml`, a 17 m x 13 m plaza
with a depot of 50 bays (ten lanes, five rows) and 50 stations across it: robot k drives from its
bay to the station of the neighbouring lane (neighbouring lanes cross) and back (goal: every
station `visited`, every robot on its bay; the problem connects each bay with its station only,
so the plan is forced and task planning stays small). More than 50 robots run on
`worlds/plaza100.yaml`, 17 m x 23 m, the same lanes with ten rows of bays and of stations
(`bench/plaza_world.py` makes both worlds). For 8, 16, 32, 50 and 100 robots: the achieved
real-time factor (sim seconds per wall second while dispatching, the clock sampled live), wall
time, task planning time (the mission pauses sim time meanwhile), nav_multirobot's planning
time per request, the dispatcher's latency from a robot's success feedback to the dispatch of
its next action (the dispatcher's own figure from its log, on its clock, negative when the
knowledge base showed the success first; and the probe's, from the two messages' arrival there,
which a loaded robot host skews by its late delivery), the robot host's delay from a dispatch to
the action's ACTION_ENABLED (the probe's), robot-robot contacts and the closest gap (from the
bag), and CPU and peak
memory per node. `--sizes 8,16` runs some sizes (rows merge into the same file, one row per
robots, host, requested real-time factor and hog count), `--real-time-factor 4` asks for 4x
real time, `--hog 4` is the overload mode (four busy processes beside the stack),
`--robot-host per_robot` the same with one group of nodes per robot, `--profile` adds a py-spy
profile of the main processes at the largest size."""),
    ("robustness", "Robustness corpus", "make bench-robustness", """\
Replays the live cases of `test/robustness/` against a stack of its own (`campaign.launch`),
runs the core corpus, and tallies the outcomes. A live case is judged by `live/probe.py`: a
clear error is a refusal whose reason is in the answer or the node's log, with the state
byte-identical and the node still answering. What the corpus covers:
[security.md](security.md#the-robustness-corpus)."""),
]

# Phrases the benchmarks print that name things outside this repository.
REWORDS = [(re.compile(r"\bseed simulation\b"), "simulation"),
           (re.compile(r"\bthe seed's "), "the "),
           (re.compile(r" \(seed\)"), " (reference)")]


def machine() -> str:
    """'host (CPU model, N cores)' of the machine this runs on."""
    model = ""
    try:
        with open("/proc/cpuinfo") as stream:
            for line in stream:
                if line.lower().startswith(("model name", "hardware", "cpu model")):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    cores = os.cpu_count() or 0
    return "%s (%s, %d cores)" % (socket.gethostname(), model or "unknown CPU", cores)


def reword(text: str) -> str:
    for pattern, replacement in REWORDS:
        text = pattern.sub(replacement, text)
    return text


def from_markdown(text: str) -> str:
    """A benchmark's own Markdown, its headings nested below the section's."""
    lines = [("##" + line) if line.startswith("#") else line for line in text.strip().splitlines()]
    return reword("\n".join(lines))


def cell(value: Any, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return "%.*f" % (digits, value)
    return str(value)


def kb_table(data: Dict[str, Any]) -> str:
    labels = {"facts": "facts loaded",
              "core_condition_eval_us": "core condition evaluation (goto at start + over all), µs",
              "core_query_us": "core query, µs",
              "core_remove_10000_instances_s": "core: remove 10,000 instances in one update, s",
              "baseline_pass_per_removal_10000_s":
                  "baseline: one pass over the facts per removed instance, s"}
    rows = ["| measure | value |", "|---|---|"]
    rows += ["| %s | %s |" % (labels.get(key, "`%s`" % key), cell(value)) for key, value in data.items()]
    return "\n".join(rows)


def plan_graph_table(data: Dict[str, Any]) -> str:
    rows = ["| plan | actions | edges | parse s | peak RSS MB | pairwise edges | pairwise s |",
            "|---|---|---|---|---|---|---|"]
    for r in data.get("rows", []):
        rows.append("| %s | %d | %d | %.3f | %s | %s | %s |" % (
            r["shape"], r["actions"], r["edges"], r["parse_s"], cell(r.get("peak_rss_mb"), 0),
            cell(r.get("pairwise_edges")), cell(r.get("pairwise_s"))))
    if data.get("rows") and not data["rows"][0].get("messages"):
        rows.append("\n(no built workspace: parse s leaves out building and serialising the messages)")
    for failure in data.get("over_limit", []):
        rows.append("\nOver the limit: " + failure)
    return "\n".join(rows)


def robustness_table(data: Dict[str, Any]) -> str:
    live = data.get("outcomes", {})
    core = data.get("core_outcomes", {})
    names = sorted(set(live) | set(core))
    rows = ["| outcome | live | core |", "|---|---:|---:|"]
    rows += ["| %s | %s | %s |" % (name, live.get(name, "-"), core.get(name, "-")) for name in names]
    rows.append("| **cases** | **%s** | **%s** |" % (data.get("live_cases", "-"), data.get("core_cases", "-")))
    lines = ["\n".join(rows), "",
             "Silently accepted: %d; security findings: %d; not as expected: %d." % (
                 len(data.get("silently_accepted", [])), len(data.get("security", [])),
                 len(data.get("not_as_expected", [])))]
    groups = data.get("by_group", {})
    if groups:
        lines.append("Live cases by group: " + "; ".join(
            "%s %s" % (group, ", ".join("%s %d" % kv for kv in sorted(tally.items())))
            for group, tally in sorted(groups.items())) + ".")
    lines += ["- not as expected: " + line for line in data.get("not_as_expected", [])]
    return "\n".join(lines)


JSON_TABLES: Dict[str, Callable[[Dict[str, Any]], str]] = {
    "kb": kb_table, "plan_graph": plan_graph_table, "robustness": robustness_table}


def written(path: str) -> str:
    stamp = datetime.datetime.fromtimestamp(os.path.getmtime(path), datetime.timezone.utc)
    return stamp.strftime("%Y-%m-%d")


def fresh_results(name: str, bench_dir: str, where: str) -> Optional[str]:
    """The results block made from build/bench/<name>.md or .json; None when neither is there."""
    md = os.path.join(bench_dir, name + ".md")
    js = os.path.join(bench_dir, name + ".json")
    if os.path.isfile(md):
        with open(md) as stream:
            body, source = from_markdown(stream.read()), md
    elif os.path.isfile(js) and name in JSON_TABLES:
        with open(js) as stream:
            body, source = JSON_TABLES[name](json.load(stream)), js
    else:
        return None
    return "Measured on %s; `%s` written %s.\n\n%s" % (
        where, os.path.relpath(source, ROOT), written(source), body)


def kept_results(old_page: str) -> Dict[str, str]:
    """The results blocks of the page as it is, by benchmark name."""
    found = {}
    for match in re.finditer(r"<!-- results:(\w+) -->\n(.*?)\n<!-- /results:\1 -->", old_page, re.S):
        found[match.group(1)] = match.group(2).strip()
    return found


def page(bench_dir: str, old_page: str, today: str, where: str) -> Tuple[str, List[str], List[str]]:
    """The page's text, the benchmarks regenerated and those kept from the old page."""
    kept = kept_results(old_page)
    made, carried = [], []
    parts = ["# Benchmarks", "",
             "<!-- Written by tools/benchmarks_doc.py (make bench-doc) from build/bench/: edit the "
             "script, not this page. -->",
             "Each benchmark's results as its `make bench-<name>` last wrote them to `build/bench/`. "
             "This page was generated %s on %s; each results block names the machine it was "
             "measured on and when: wall times depend on the machine and its load." % (today, where), ""]
    parts += ["- [%s](#%s)" % (title, anchor("%s (`%s`)" % (title, command)))
              for _, title, command, _ in BENCHMARKS]
    for name, title, command, prose in BENCHMARKS:
        results = fresh_results(name, bench_dir, where)
        if results is not None:
            made.append(name)
        elif name in kept:
            results = kept[name]
            carried.append(name)
        else:
            results = "Not measured yet: run `%s`, then `make bench-doc`." % command
        parts += ["", "## %s (`%s`)" % (title, command), prose, "", BEGIN % name, results, END % name]
    return "\n".join(parts) + "\n", made, carried


def anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation but '-' and '_' dropped, spaces '-'."""
    return re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--bench-dir", default=os.path.join(ROOT, "build", "bench"))
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "benchmarks.md"))
    args = parser.parse_args(argv)
    old = ""
    if os.path.isfile(args.out):
        with open(args.out) as stream:
            old = stream.read()
    today = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
    text, made, carried = page(args.bench_dir, old, today, machine())
    with open(args.out, "w") as stream:
        stream.write(text)
    print("wrote %s: from %s: %s; kept: %s" % (
        os.path.relpath(args.out), os.path.relpath(args.bench_dir),
        ", ".join(made) or "nothing", ", ".join(carried) or "nothing"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
