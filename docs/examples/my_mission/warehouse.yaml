# A user's own world (not shipped in worlds/): two shelf rows on the left, a packing room on the
# right behind door d1. Rows run from the top (highest y) down to y = 0; '#' wall, '.' free,
# 'D' a door cell. Cell (x, y) has its centre at origin + ((x + 0.5) * resolution, (y + 0.5) * resolution).
name: my_warehouse
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "##############"   # y = 8
  - "#.......#....#"   # y = 7
  - "#.##.##.#....#"   # y = 6
  - "#.##.##.#....#"   # y = 5
  - "#.......D....#"   # y = 4   door d1 at (8, 4)
  - "#.##.##.#....#"   # y = 3
  - "#.##.##.#....#"   # y = 2
  - "#.......#....#"   # y = 1
  - "##############"   # y = 0
waypoints:          # name: [cell x, cell y]
  dock1: [1, 1]
  dock2: [1, 7]
  dock3: [4, 1]
  aisle1: [4, 4]
  gate_w: [7, 4]    # the shelf side of door d1
  gate_e: [9, 4]    # the packing side
  switch: [7, 5]    # where d1 is opened and closed from
  pack1: [11, 6]
  pack2: [11, 2]
  pack3: [12, 4]
doors:
  d1: {cells: [[8, 4]], between: [gate_w, gate_e], operated_from: [switch], initially: closed}
