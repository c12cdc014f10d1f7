# A small clinic: a hall (left) and a ward (right) behind gate w. Rows run from the top (highest
# y) down to y = 0; '#' wall, '.' free, 'D' a door cell; cells of 0.5 m.
name: clinic
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "##############"   # y = 9
  - "#.......#....#"   # y = 8
  - "#.......#....#"   # y = 7
  - "#.......#....#"   # y = 6
  - "#.......D....#"   # y = 5   gate w at (8, 5)
  - "#.......#....#"   # y = 4
  - "#.......#....#"   # y = 3
  - "#.......#....#"   # y = 2
  - "#.......#....#"   # y = 1
  - "##############"   # y = 0
waypoints:            # name: [cell x, cell y]
  entrance: [2, 2]
  desk: [2, 7]
  lift: [5, 2]
  switch: [6, 7]      # where the gate is worked from
  hall_gate: [7, 5]   # hall side of gate w
  ward_gate: [9, 5]   # ward side of gate w
  bed1: [11, 7]
  bed2: [11, 2]
doors:
  w:
    cells: [[8, 5]]
    between: [hall_gate, ward_gate]
    operated_from: [switch]
    initially: closed
