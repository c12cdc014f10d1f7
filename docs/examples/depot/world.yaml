# A small depot: two racks in the middle, bays at the top, a dock and a packing table at the
# bottom; no doors. Rows run from the top (highest y) down to y = 0; '#' wall, '.' free; cells
# of 0.5 m.
name: depot
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "############"   # y = 7
  - "#..........#"   # y = 6
  - "#..........#"   # y = 5
  - "#...##..##.#"   # y = 4
  - "#...##..##.#"   # y = 3
  - "#..........#"   # y = 2
  - "#..........#"   # y = 1
  - "############"   # y = 0
waypoints:          # name: [cell x, cell y]
  bay_a: [2, 6]
  bay_b: [9, 6]
  dock: [2, 1]
  pack: [9, 1]
  aisle: [6, 4]
