# A small library: three shelf rows on the right, a reading room on the left, a desk by the
# entrance; no doors. Rows run from the top (highest y) down to y = 0; '#' wall, '.' free; cells
# of 0.5 m.
name: library
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "##############"   # y = 8
  - "#............#"   # y = 7
  - "#......#.#.#.#"   # y = 6
  - "#......#.#.#.#"   # y = 5
  - "#......#.#.#.#"   # y = 4
  - "#............#"   # y = 3
  - "#............#"   # y = 2
  - "#............#"   # y = 1
  - "##############"   # y = 0
waypoints:            # name: [cell x, cell y]
  desk: [2, 1]
  reading: [2, 6]
  lounge: [5, 2]
  shelf_a: [8, 5]
  shelf_b: [10, 5]
  shelf_c: [12, 5]
  returns: [11, 1]
