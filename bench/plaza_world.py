"""The plaza worlds of the live fleet benchmark (bench/fleet_live.py): a depot of bays in the
south, stations in the north, the open plaza between them with pillars between the lanes.

    python bench/plaza_world.py --columns 10 --rows 10 --out worlds/plaza100.yaml

Layout (cells of 0.5 m): bay column c at x = 3 + 3c, depot row r (row 0 the front row, nearest
the plaza) at y = 2 * rows - 2r; a pair of pillar rows two cells above the front row, between
lanes 2j+1 and 2j+2; station row r (row 0 the farthest) at y = 4 * rows + 3 - 2r; a free row
under the north wall. With 10 columns and 5 rows this is worlds/plaza50.yaml.
"""
from __future__ import annotations

import argparse
import sys
from typing import List, Optional, Tuple


def plaza_cells(columns: int, rows: int) -> Tuple[List[str], List[Tuple[str, int, int]]]:
    """(grid rows from the top, (waypoint, cell x, cell y) bays first then stations)."""
    if columns < 2 or rows < 1:
        raise ValueError("a plaza needs at least 2 columns and 1 row, asked for %d x %d"
                         % (columns, rows))
    width, height = 3 * columns + 4, 4 * rows + 6
    pillar_y = {2 * rows + 2, 2 * rows + 3}
    pillar_x = {x for j in range(columns // 2 - 1) for x in (7 + 6 * j, 8 + 6 * j)}
    grid = []
    for y in range(height - 1, -1, -1):
        if y in (0, height - 1):
            grid.append("#" * width)
            continue
        inner = "".join("#" if y in pillar_y and x in pillar_x else "."
                        for x in range(1, width - 1))
        grid.append("#" + inner + "#")
    places = []
    for prefix, top in (("d", 2 * rows), ("s", 4 * rows + 3)):
        for r in range(rows):
            for c in range(columns):
                places.append(("%s%d_%d" % (prefix, c, r), 3 + 3 * c, top - 2 * r))
    return grid, places


def plaza_yaml(columns: int, rows: int, name: str, command: str) -> str:
    """The world file's text: a header saying how it was made, the grid, waypoints, slots."""
    grid, places = plaza_cells(columns, rows)
    count = columns * rows
    lines = [
        "# A plaza for %d robots (the live fleet benchmark, bench/fleet_live.py): a depot of %d"
        " bays in" % (count, count),
        "# the south (%d columns, %d rows, two cells apart) and %d stations in the north, with"
        " the" % (columns, rows, count),
        "# open plaza between them (pillars between the lanes). Bays d<column>_<row> and stations",
        "# s<column>_<row>: row 0 is the front row of the depot (nearest the plaza) and the"
        " farthest row",
        "# of stations.",
        "# Made by `%s` (the layout rules are in that script)." % command,
        "# Rows run from the top (highest y) down to y = 0; '#' wall, '.' free.",
        "name: %s" % name,
        "resolution: 0.5",
        "origin: [0.0, 0.0]",
        "grid:",
    ]
    for k, row in enumerate(grid):
        lines.append('  - "%s"   # y = %d' % (row, len(grid) - 1 - k))
    lines.append("waypoints:          # name: [cell x, cell y]")
    lines += ["  %s: [%d, %d]" % place for place in places]
    lines.append("slots:              # a robot sent to a bay or station stops on its cell only")
    lines += ["  %s: [[%d, %d]]" % place for place in places]
    lines.append("doors: {}")
    return "\n".join(lines) + "\n"


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--columns", type=int, default=10)
    parser.add_argument("--rows", type=int, default=10)
    parser.add_argument("--name", help="the world's name (default plaza<columns * rows>)")
    parser.add_argument("--out", help="the file to write (default: standard output)")
    args = parser.parse_args(argv)
    name = args.name or "plaza%d" % (args.columns * args.rows)
    command = "python bench/plaza_world.py --columns %d --rows %d" % (args.columns, args.rows)
    if args.out:
        command += " --out %s" % args.out
    text = plaza_yaml(args.columns, args.rows, name, command)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
