"""PNG plots of one run: Gantt chart per robot (plans and replans marked, failed and cancelled
actions told apart), trajectories over the map (planned vs executed), distance between robots
over time. A plot without data is not drawn (draw_all returns only the files it wrote)."""
from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Dict, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

from ..dispatch.plan import DEFAULT_ROBOT_KEY  # noqa: E402
from .metrics import NO_ROBOT, Outcome, action_table, first_dispatch, plan_spans, robot_distances  # noqa: E402
from .palette import ROBOT_COLOURS, natural_sorted, robot_colours  # noqa: E402

if TYPE_CHECKING:
    from ..world import World
    from .bag import Run

OUTCOME_STYLE = {  # edge colour, hatch
    Outcome.SUCCEEDED.value: ("black", None),
    Outcome.FAILED.value: ("red", "//"),
    Outcome.CANCELLED.value: ("0.45", "xx"),
    Outcome.UNFINISHED.value: ("orange", ".."),
}


def gantt(run: Run, path: str, robot_key: str = DEFAULT_ROBOT_KEY) -> None:
    rows = action_table(run, robot_key)
    robots = natural_sorted({r["robot"] for r in rows} - {NO_ROBOT})
    if any(r["robot"] == NO_ROBOT for r in rows):
        robots.append(NO_ROBOT)
    fig, ax = plt.subplots(figsize=(10, 0.45 * len(robots) + 2.0))
    names = sorted({r["name"] for r in rows})
    colour = {n: ROBOT_COLOURS[i % len(ROBOT_COLOURS)] for i, n in enumerate(names)}
    horizon = max([r["end"] or r["dispatch"] for r in rows] + [1.0])
    row_of = {robot: len(robots) - 1 - i for i, robot in enumerate(robots)}   # first on top
    for r in rows:
        y = row_of[r["robot"]]
        start = r["start"] if r["start"] is not None else r["dispatch"]
        end = r["end"] if r["end"] is not None else horizon
        edge, hatch = OUTCOME_STYLE[r["outcome"]]
        ax.barh(y, max(end - start, horizon * 0.002), left=start, height=0.6,
                color=colour[r["name"]], edgecolor=edge, hatch=hatch,
                alpha=0.55 if r["outcome"] == Outcome.CANCELLED.value else 1.0)
        label = " ".join(v for k, v in r["parameters"].items() if v != r["robot"])
        ax.text(start + horizon * 0.003, y, "%d %s" % (r["action_id"], label), va="center",
                fontsize=6)
    spans = plan_spans(run)
    for span in spans:
        if len(spans) > 1 or span.index > 1:
            ax.axvline(span.first_dispatch, color="0.3", ls="--", lw=1)
            ax.text(span.first_dispatch, len(robots) - 0.45,
                    " plan %d%s" % (span.index, " (replan)" if span.index > 1 else ""),
                    fontsize=7, va="bottom", color="0.2")
    handles = [Patch(facecolor=colour[n], label=n) for n in names]
    handles += [Patch(facecolor="white", edgecolor=OUTCOME_STYLE[o.value][0],
                      hatch=OUTCOME_STYLE[o.value][1], label=o.value)
                for o in (Outcome.FAILED, Outcome.CANCELLED, Outcome.UNFINISHED)
                if any(r["outcome"] == o.value for r in rows)]
    ax.set_yticks(range(len(robots)))
    ax.set_yticklabels(list(reversed(robots)))
    ax.set_ylim(-0.6, len(robots) - 0.1)
    ax.set_xlim(0, horizon * 1.02)
    ax.set_xlabel("time since first dispatch (s)")
    ax.set_title("Actions per robot (robot = parameter ?%s)%s"
                 % (robot_key, ", %d plans" % len(spans) if len(spans) > 1 else ""))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _draw_world(ax: Any, world: World) -> None:
    r = world.resolution
    for (x, y) in world.walls:
        ax.add_patch(Rectangle((world.origin[0] + x * r, world.origin[1] + y * r), r, r,
                               color="0.3"))
    for door in world.doors.values():
        for (x, y) in door.cells:
            ax.add_patch(Rectangle((world.origin[0] + x * r, world.origin[1] + y * r), r,
                                   r, color="peru", alpha=0.6))
    for name, cell in world.waypoints.items():
        cx, cy = world.cell_center(cell)
        ax.plot(cx, cy, "o", color="0.6", ms=3)
        ax.annotate(name, (cx, cy), fontsize=6, color="0.4")
    ax.set_xlim(world.origin[0], world.origin[0] + world.width * r)
    ax.set_ylim(world.origin[1], world.origin[1] + world.height * r)


def trajectories(run: Run, path: str, world: Optional[World] = None) -> None:
    fig, ax = plt.subplots(figsize=(8, 6))
    if world is not None:
        _draw_world(ax, world)
    tracks = run.ground_truth or run.odometry
    robots = natural_sorted(set(tracks) | {p.robot_name for _, p in run.paths})
    colours = robot_colours(robots)
    for robot in robots:
        c = colours[robot]
        first = True
        for _, p in run.paths:
            if p.robot_name == robot and p.steps:
                ax.plot([s.pose.x for s in p.steps], [s.pose.y for s in p.steps], "--", color=c,
                        lw=1, alpha=0.8, label="%s planned" % robot if first else None)
                first = False
        if tracks.get(robot):
            t = tracks[robot]
            ax.plot([p[1] for p in t], [p[2] for p in t], "-", color=c, lw=2,
                    label="%s executed" % robot)
            ax.plot(t[0][1], t[0][2], "s", color=c)
            ax.plot(t[-1][1], t[-1][2], "*", color=c, ms=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Trajectories: planned (dashed) and executed")
    if robots:
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0),
                  ncol=1 if len(robots) <= 12 else 2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def distances(run: Run, path: str, robot_radius: float = 0.18) -> None:
    tracks = run.ground_truth or run.odometry
    times, pairs = robot_distances(tracks)
    t0 = first_dispatch(run)
    fig, ax = plt.subplots(figsize=(9, 4))
    rel = [t - t0 for t in times]
    if len(pairs) <= 6:
        for (a, b), d in pairs.items():
            ax.plot(rel, d, lw=1, label="%s-%s" % (a, b))
    else:
        ax.plot(rel, [min(v[i] for v in pairs.values()) for i in range(len(times))],
                lw=1.5, label="closest pair of %d robots" % len(tracks))
    ax.axhline(2 * robot_radius, color="red", ls="--", label="contact (2 radii)")
    ax.set_xlabel("time since first dispatch (s)")
    ax.set_ylabel("distance (m)")
    ax.set_title("Distance between robots")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_all(run: Run, out_dir: str, world: Optional[World] = None, robot_key: Optional[str] = None) -> Dict[str, str]:
    """The plots that have data: the Gantt chart when an action was dispatched, trajectories when
    a pose or a planned path was recorded, distances when two robots' poses overlap in time."""
    os.makedirs(out_dir, exist_ok=True)
    key = robot_key or getattr(run, "robot_key", None) or DEFAULT_ROBOT_KEY
    files: Dict[str, str] = {}
    tracks = run.ground_truth or run.odometry
    if any(True for _ in action_table(run, key)):
        files["gantt"] = os.path.join(out_dir, "gantt.png")
        gantt(run, files["gantt"], key)
    if any(tracks.values()) or run.paths:
        files["trajectories"] = os.path.join(out_dir, "trajectories.png")
        trajectories(run, files["trajectories"], world)
    if robot_distances(tracks)[0]:
        files["distances"] = os.path.join(out_dir, "distances.png")
        distances(run, files["distances"])
    return files
