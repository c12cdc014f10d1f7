"""PNG plots of one run: Gantt chart per robot, trajectories over the map (planned vs executed),
distance between robots over time."""
from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .metrics import action_table, first_dispatch, robot_distances  # noqa: E402

COLOURS = plt.rcParams["axes.prop_cycle"].by_key()["color"]


def gantt(run, path):
    rows = action_table(run)
    robots = sorted({r["robot"] for r in rows})
    fig, ax = plt.subplots(figsize=(9, 0.6 * len(robots) + 1.6))
    names = sorted({r["name"] for r in rows})
    colour = {n: COLOURS[i % len(COLOURS)] for i, n in enumerate(names)}
    horizon = max([r["end"] or 0.0 for r in rows] + [1.0])
    for y, robot in enumerate(robots):
        for r in (r for r in rows if r["robot"] == robot):
            start = r["start"] if r["start"] is not None else r["dispatch"]
            end = r["end"] if r["end"] is not None else horizon
            ax.barh(y, end - start, left=start, height=0.6, color=colour[r["name"]],
                    edgecolor="red" if r["outcome"] == "failed" else "black",
                    hatch="//" if r["outcome"] == "failed" else None)
            label = " ".join(v for k, v in r["parameters"].items() if v != robot)
            ax.text(start + 0.1, y, "%d %s" % (r["action_id"], label), va="center", fontsize=7)
    for n in names:
        ax.barh(0, 0, color=colour[n], label=n)
    ax.set_yticks(range(len(robots)))
    ax.set_yticklabels(robots)
    ax.set_xlabel("time since first dispatch (s)")
    ax.set_title("Actions per robot")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def trajectories(run, path, world=None):
    fig, ax = plt.subplots(figsize=(7, 6))
    if world is not None:
        r = world.resolution
        for (x, y) in world.walls:
            ax.add_patch(plt.Rectangle((world.origin[0] + x * r, world.origin[1] + y * r), r, r,
                                       color="0.3"))
        for door in world.doors.values():
            for (x, y) in door.cells:
                ax.add_patch(plt.Rectangle((world.origin[0] + x * r, world.origin[1] + y * r), r,
                                           r, color="peru", alpha=0.6))
        for name, cell in world.waypoints.items():
            cx, cy = world.cell_center(cell)
            ax.plot(cx, cy, "o", color="0.6", ms=3)
            ax.annotate(name, (cx, cy), fontsize=6, color="0.4")
        ax.set_xlim(world.origin[0], world.origin[0] + world.width * r)
        ax.set_ylim(world.origin[1], world.origin[1] + world.height * r)
    tracks = run.ground_truth or run.odometry
    robots = sorted(set(tracks) | {p.robot_name for _, p in run.paths})
    for i, robot in enumerate(robots):
        c = COLOURS[i % len(COLOURS)]
        first = True
        for _, p in run.paths:
            if p.robot_name == robot and p.steps:
                ax.plot([s.pose.x for s in p.steps], [s.pose.y for s in p.steps], "--", color=c,
                        lw=1, alpha=0.8, label="%s planned" % robot if first else None)
                first = False
        if robot in tracks:
            t = tracks[robot]
            ax.plot([p[1] for p in t], [p[2] for p in t], "-", color=c, lw=2,
                    label="%s executed" % robot)
            ax.plot(t[0][1], t[0][2], "s", color=c)
            ax.plot(t[-1][1], t[-1][2], "*", color=c, ms=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Trajectories: planned (dashed) and executed")
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def distances(run, path, robot_radius=0.18):
    tracks = run.ground_truth or run.odometry
    times, pairs = robot_distances(tracks)
    t0 = first_dispatch(run)
    fig, ax = plt.subplots(figsize=(9, 4))
    if times:
        rel = [t - t0 for t in times]
        if len(pairs) <= 6:
            for (a, b), d in pairs.items():
                ax.plot(rel, d, lw=1, label="%s-%s" % (a, b))
        else:
            ax.plot(rel, [min(v[i] for v in pairs.values()) for i in range(len(times))],
                    lw=1.5, label="closest pair")
    ax.axhline(2 * robot_radius, color="red", ls="--", label="contact (2 radii)")
    ax.set_xlabel("time since first dispatch (s)")
    ax.set_ylabel("distance (m)")
    ax.set_title("Distance between robots")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_all(run, out_dir, world=None):
    os.makedirs(out_dir, exist_ok=True)
    files = {"gantt": os.path.join(out_dir, "gantt.png"),
             "trajectories": os.path.join(out_dir, "trajectories.png"),
             "distances": os.path.join(out_dir, "distances.png")}
    gantt(run, files["gantt"])
    trajectories(run, files["trajectories"], world)
    distances(run, files["distances"])
    return files
