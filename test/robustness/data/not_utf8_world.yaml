# Simulation 1 of the seed (Latin-1: café): an open area (left) and two rooms (right) behind doors a and b.
# Rows run from the top (highest y) down to y = 0; '#' wall, '.' free, 'D' a door cell.
# Cell (x, y) has its centre at origin + ((x + 0.5) * resolution, (y + 0.5) * resolution).
name: doors
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "################"   # y = 10
  - "#........#.....#"   # y = 9
  - "#........D.....#"   # y = 8   door a at (9, 8)
  - "#........#.....#"   # y = 7
  - "#........#.....#"   # y = 6
  - "#........#######"   # y = 5
  - "#........#.....#"   # y = 4
  - "#........#.....#"   # y = 3
  - "#........D.....#"   # y = 2   door b at (9, 2)
  - "#........#.....#"   # y = 1
  - "################"   # y = 0
waypoints:          # name: [cell x, cell y]
  wp0: [1, 2]       # robot2's start
  wp1: [4, 5]       # robot1's start
  wp2: [5, 8]       # switch of door a
  wp3: [4, 1]       # switch of door b
  wp4: [8, 8]       # open-area side of door a
  wp5: [8, 2]       # open-area side of door b
  wp6: [7, 4]       # second switch of door b
  wp7: [10, 8]      # room A side of door a
  wp8: [10, 2]      # room B side of door b
  wp9: [13, 7]      # room A
  wp10: [13, 3]     # room B
doors:
  a:
    cells: [[9, 8]]
    between: [wp4, wp7]
    operated_from: [wp2]
    initially: closed
  b:
    cells: [[9, 2]]
    between: [wp5, wp8]
    operated_from: [wp3, wp6]
    initially: closed
