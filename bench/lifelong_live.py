"""Lifelong missions live (issue 30 item 3): an order stream on a warehouse run through the whole
stack by the scenario tool (knowledge base, planner, dispatcher, nav_multirobot, the Bullet
simulator, the robots' interfaces; scenario/order_spec.py, ros/nodes/order_feeder.py), once with
goal orders spliced into the running plan and once with rosplan_mission's wait-for-the-plan
baseline (`splice_goals:=false`), on the same orders in the same run.

    python bench/lifelong_live.py --out build/bench/lifelong_live.json [--worlds warehouse,generated:0]
        [--sizes 16] [--duration 300] [--rate 480] [--real-time-factor 2] [--seed 1]

The robots are carriers of docs/examples/depot's domain (travel, lift, lower; robot key ?bot):
each order is a new crate at a pickup (a rack face) to be brought to a drop (the staging area,
the docks or the rooms behind the door corridor; the worlds are run without their doors: this
domain has no door operators). Orders arrive over --duration sim seconds; the run stops when they stop arriving,
so tasks per hour count the orders finished while orders still came (the lifelong measure).
Per row: orders, finished in the window, tasks per hour, mean and p95 time from order to
completion, robot utilisation, robot-robot and robot-wall contacts, wall time; per world and
size the ratio splice / wait_for_plan. Writes --out and a Markdown table beside it.
"""
import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from typing import Any, Dict, List, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

import yaml  # noqa: E402

from rosplan_multirobot.scenario.orders import warehouse_orders  # noqa: E402
from rosplan_multirobot.scenario.warehouses import generate_warehouse, warehouse_scenario  # noqa: E402
from rosplan_multirobot.world import load_world, save_world  # noqa: E402

DOMAIN = os.path.join(ROOT, "docs", "examples", "depot", "domain.pddl")
SHIPPED = os.path.join(ROOT, "scenarios", "warehouse16.yaml")
POLICIES = (("splice", "true"), ("wait_for_plan", "false"))


def starts_of(world_name: str, size: int, work: str) -> Tuple[str, Dict[str, str]]:
    """(world file, robot -> start waypoint) of a world of the bench. The world is written
    without its doors, their cells free: the depot's carriers have no door operators."""
    if world_name == "warehouse":
        with open(SHIPPED) as f:
            robots = yaml.safe_load(f)["robots"]
        if size > len(robots):
            raise SystemExit("the shipped warehouse has starts for %d robots, not %d" % (len(robots), size))
        world = load_world(os.path.join(ROOT, "worlds", "warehouse.yaml"))
        starts = {r: spec["start"] for r, spec in list(robots.items())[:size]}
    else:
        house = generate_warehouse(int(world_name.split(":")[1]), size)
        world = house.world
        starts = {r: spec["start"] for r, spec in warehouse_scenario(house)["robots"].items()}
    path = os.path.join(work, "world.yaml")
    save_world(dataclasses.replace(world, doors={}), path)
    return path, starts


def scenario_file(world_name: str, size: int, args: Any, work: str) -> str:
    os.makedirs(work, exist_ok=True)
    world, starts = starts_of(world_name, size, work)
    pickups, drops = warehouse_orders(load_world(world))
    data = {
        "name": "lifelong_%s_%d" % (world_name.replace(":", "_"), size),
        "world": world, "domain": DOMAIN,
        "robots": {r.replace("robot", "carrier"): {"start": s, "type": "carrier"} for r, s in starts.items()},
        "init": ["(free %s)" % r.replace("robot", "carrier") for r in starts],
        "orders": {"rate_per_hour": args.rate, "duration": args.duration, "seed": args.seed,
                   "pickups": list(pickups), "drops": list(drops),
                   "item": {"type": "crate", "at": "crate_on", "prefix": "crate"}},
    }
    path = os.path.join(work, "scenario.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(data, f, sort_keys=False, default_flow_style=None)
    return path


def run_policy(path: str, out: str, splice: str, args: Any) -> Dict[str, Any]:
    env = dict(os.environ)
    env.pop("ROS_MASTER_URI", None)
    began = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-m", "rosplan_multirobot.scenario", "run", path, "--out", out,
         "--timeout", str(args.timeout), "splice_goals:=%s" % splice, "order_drain:=0",
         "real_time_factor:=%g" % args.real_time_factor, "record:=false", "planner:=%s" % args.planner],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        timeout=args.timeout + 120)
    wall = time.monotonic() - began
    try:
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        summary = {}
    orders = summary.get("orders") or {}
    contacts = summary.get("contacts") or {}
    return {"orders": orders.get("orders"), "achieved": orders.get("achieved"),
            "tasks_per_hour": orders.get("tasks_per_hour_window"),
            "completion_mean_s": orders.get("completion_mean_s"), "completion_p95_s": orders.get("completion_p95_s"),
            "utilisation": orders.get("utilisation"), "failed": orders.get("failed"),
            "robot_robot": contacts.get("robot_robot"), "robot_wall": contacts.get("robot_wall"),
            "wall_s": round(wall, 1), "returncode": proc.returncode,
            "tail": "" if orders else proc.stdout[-1500:]}


def table(rows: List[Dict[str, Any]]) -> str:
    head = ("| world | robots | policy | orders | finished in window | tasks/h | order to completion mean / p95 s "
            "| utilisation | r-r / r-wall contacts | wall s | splice / wait |")
    lines = [head, "|" + "---|" * 11]
    for r in rows:
        lines.append("| %s | %d | %s | %s | %s | %s | %s / %s | %s | %s / %s | %s | %s |" % (
            r["world"], r["robots"], r["policy"], r["orders"], r["achieved_in_window"], r["tasks_per_hour"],
            r["completion_mean_s"], r["completion_p95_s"], r["utilisation"], r["robot_robot"], r["robot_wall"],
            r["wall_s"], r.get("ratio", "")))
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "lifelong_live.json"))
    p.add_argument("--worlds", default="warehouse")
    p.add_argument("--sizes", default="16")
    p.add_argument("--duration", type=float, default=300.0, help="sim s during which orders arrive")
    p.add_argument("--rate", type=float, default=480.0, help="orders per hour of sim time")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--real-time-factor", type=float, default=2.0)
    p.add_argument("--timeout", type=float, default=900.0, help="wall s per run")
    p.add_argument("--planner", default="decompose", help="the task planner (launch argument planner)")
    args = p.parse_args()
    load_start = os.getloadavg()[0]
    rows: List[Dict[str, Any]] = []
    for world_name in args.worlds.split(","):
        for size in (int(s) for s in args.sizes.split(",")):
            work = os.path.join(os.path.dirname(args.out), "lifelong_live", "%s_%d" % (world_name.replace(":", "_"), size))
            path = scenario_file(world_name, size, args, work)
            pair = []
            for policy, splice in POLICIES:
                print("lifelong_live: %s, %d robots, %s ..." % (world_name, size, policy), flush=True)
                r = run_policy(path, os.path.join(work, policy), splice, args)
                r.update(world=world_name, robots=size, policy=policy, achieved_in_window=(
                    round(r["tasks_per_hour"] * args.duration / 3600.0) if r["tasks_per_hour"] is not None else None))
                rows.append(r)
                pair.append(r)
            if all(x["tasks_per_hour"] for x in pair):
                pair[0]["ratio"] = round(pair[0]["tasks_per_hour"] / pair[1]["tasks_per_hour"], 2)
            with open(args.out, "w") as f:
                json.dump({"duration_s": args.duration, "rate_per_hour": args.rate, "seed": args.seed,
                           "planner": args.planner,
                           "real_time_factor": args.real_time_factor, "rows": rows}, f, indent=1)
    head = ("Orders for %g s of sim time at %g per hour, seed %d, real-time factor %g requested, planner %s; "
            "load average %.1f when it started, %.1f at its end (%d cores)." % (
                args.duration, args.rate, args.seed, args.real_time_factor, args.planner, load_start,
                os.getloadavg()[0], os.cpu_count() or 0))
    text = table(rows)
    with open(os.path.splitext(args.out)[0] + ".md", "w") as f:
        f.write(head + "\n\n" + text + "\n")
    print(head)
    print(text)


if __name__ == "__main__":
    main()
