"""Top-down pictures of a world: walls, doors (open/closed), waypoints, robots with headings, and
optionally the trails of a run. Matplotlib with the Agg backend, so it works headless.

    python -m rosplan_multirobot.sim.render worlds/doors.yaml docs/images/doors.png \
        [--robots "[{name: robot1, waypoint: wp1}, {name: robot2, waypoint: wp0}]"] [--open a,b]
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import TABLEAU_COLORS, to_hex  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from ..world import World, load_world  # noqa: E402
from .geometry import merge_cells, rect_extent  # noqa: E402

Pose = Tuple[float, float, float]
# matplotlib's tab10 colours, in order, as hex text
COLOURS: List[str] = [to_hex(c) for c in TABLEAU_COLORS.values()]


def draw_world(ax: Any, world: World, open_doors: Optional[Iterable[str]] = None,
               waypoint_labels: bool = True) -> None:
    if open_doors is None:
        open_doors = [d.name for d in world.doors.values() if d.initially_open]
    opened = set(open_doors)
    res = world.resolution
    ox, oy = world.origin
    ax.add_patch(Rectangle((ox, oy), world.width * res, world.height * res, color="#f7f7f2"))
    for rect in merge_cells(world.walls) if world.walls else []:
        (cx, cy), (hx, hy) = rect_extent(rect, res, world.origin)
        ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color="#333333"))
    for door in world.doors.values():
        is_open = door.name in opened
        for rect in merge_cells(door.cells):
            (cx, cy), (hx, hy) = rect_extent(rect, res, world.origin)
            ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy,
                                   facecolor="#b6e3b6" if is_open else "#c0392b",
                                   edgecolor="#7a2218", hatch=None if is_open else "//"))
            ax.text(cx, cy, door.name, ha="center", va="center", fontsize=9,
                    color="black" if is_open else "white", weight="bold")
    for name, cell in sorted(world.waypoints.items()):
        x, y = world.cell_center(cell)
        ax.plot(x, y, marker="s", markersize=4, color="#2c7fb8")
        if waypoint_labels:
            ax.text(x, y - 0.12 * res, name, ha="center", va="top", fontsize=6, color="#2c7fb8")
    ax.set_xlim(ox, ox + world.width * res)
    ax.set_ylim(oy, oy + world.height * res)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_robots(ax: Any, robots: Dict[str, Pose], radius: float = 0.18,
                trails: Optional[Mapping[str, Sequence[Tuple[float, float]]]] = None) -> None:
    for k, (name, (x, y, yaw)) in enumerate(sorted(robots.items())):
        colour = COLOURS[k % len(COLOURS)]
        if trails and name in trails and len(trails[name]) > 1:
            xs, ys = zip(*trails[name], strict=True)
            ax.plot(xs, ys, color=colour, linewidth=1.2, alpha=0.7)
        ax.add_patch(Circle((x, y), radius, facecolor=colour, edgecolor="black", alpha=0.9))
        ax.plot([x, x + radius * math.cos(yaw)], [y, y + radius * math.sin(yaw)], color="white",
                linewidth=1.5)
        ax.text(x, y + radius * 1.15, name, ha="center", va="bottom", fontsize=7, color=colour,
                weight="bold")


def render(world: World, out_path: str, robots: Optional[Dict[str, Pose]] = None,
           open_doors: Optional[Iterable[str]] = None,
           trails: Optional[Mapping[str, Sequence[Tuple[float, float]]]] = None, title: Optional[str] = None,
           radius: float = 0.18, dpi: int = 120) -> str:
    scale = 0.7
    fig, ax = plt.subplots(figsize=(max(4.0, world.width * world.resolution * scale + 1.5),
                                    max(3.0, world.height * world.resolution * scale + 1.0)))
    draw_world(ax, world, open_doors)
    if robots:
        draw_robots(ax, robots, radius, trails)
    ax.set_title(title or "world '%s' (%d x %d cells of %g m)"
                 % (world.name, world.width, world.height, world.resolution), fontsize=9)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out_path)), exist_ok=True)
    fig.savefig(out_path, dpi=dpi)
    plt.close(fig)
    return out_path


def render_frames(world: World, names: Sequence[str], history: Sequence[Tuple[float, Any]], out_dir: str,
                  every: int = 1, open_doors: Optional[Iterable[str]] = None,
                  radius: float = 0.18) -> List[str]:
    """One PNG per recorded instant of Simulator.record() (every `every`-th), with trails."""
    paths: List[str] = []
    for k, (stamp, poses) in enumerate(history):
        if k % every:
            continue
        robots = {n: tuple(poses[i]) for i, n in enumerate(names)}
        trails = {n: [(p[i][0], p[i][1]) for _, p in history[:k + 1]] for i, n in enumerate(names)}
        path = os.path.join(out_dir, "frame_%04d.png" % len(paths))
        render(world, path, robots, open_doors, trails, "%s, t = %.1f s" % (world.name, stamp),
               radius)
        paths.append(path)
    return paths


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description="Draw a world file as a top-down PNG.")
    parser.add_argument("world")
    parser.add_argument("out")
    parser.add_argument("--robots", default="",
                        help="YAML list as for bullet_sim's ~robots (pose, waypoint or cell form)")
    parser.add_argument("--open", default=None, help="comma-separated doors to draw open")
    args = parser.parse_args(argv)
    from ..world import WorldError
    from .spawn import SpawnError, parse_robots
    try:
        world = load_world(args.world)
        specs = parse_robots(world, args.robots)
    except (WorldError, SpawnError) as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    open_doors = None if args.open is None else [d for d in args.open.split(",") if d]
    render(world, args.out, {s.name: (s.x, s.y, s.yaw) for s in specs}, open_doors)
    print("wrote %s" % args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
