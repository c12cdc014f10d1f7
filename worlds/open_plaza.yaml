# An open world for the roadmap backend: a 12 m x 9 m plaza with square pillars and two short
# walls at odd places, where straight any-angle motion pays off against one-cell grid moves.
# Rows run from the top (highest y) down to y = 0; '#' wall, '.' free.
name: open_plaza
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "########################"   # y = 17
  - "#......................#"   # y = 16
  - "#......................#"   # y = 15
  - "#...##.........##......#"   # y = 14
  - "#...##.........##......#"   # y = 13
  - "#..........#...........#"   # y = 12
  - "#..........#......##...#"   # y = 11
  - "#.....##...#......##...#"   # y = 10
  - "#.....##...............#"   # y = 9
  - "#...............##.....#"   # y = 8
  - "#.........##....##.....#"   # y = 7
  - "#...##....##...........#"   # y = 6
  - "#...##...........####..#"   # y = 5
  - "#......................#"   # y = 4
  - "#.......##.............#"   # y = 3
  - "#.......##.......##....#"   # y = 2
  - "#................##....#"   # y = 1
  - "########################"   # y = 0
waypoints:   # eight robots cross the plaza: west side <-> east side, south <-> north
  west_a: [1, 15]
  west_b: [1, 11]
  west_c: [1, 7]
  west_d: [1, 2]
  east_a: [22, 15]
  east_b: [22, 11]
  east_c: [22, 7]
  east_d: [22, 2]
  south_a: [6, 1]
  south_b: [14, 1]
  north_a: [8, 16]
  north_b: [19, 16]
  centre: [12, 9]
doors: {}
