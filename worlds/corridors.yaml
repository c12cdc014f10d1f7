# Simulations 2 and 3 of the seed: four corridors joined at both ends.
# Rows run from the top (highest y) down to y = 0; '#' wall, '.' free.
name: corridors
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "###########"   # y = 9
  - "#.######..#"   # y = 8
  - "#.....##..#"   # y = 7
  - "#..#####..#"   # y = 6
  - "#.........#"   # y = 5
  - "#.........#"   # y = 4
  - "#..#####..#"   # y = 3
  - "#.........#"   # y = 2
  - "#.........#"   # y = 1
  - "###########"   # y = 0
waypoints:   # named after their cell: wp<x>_<y>
  wp1_1: [1, 1]
  wp1_2: [1, 2]
  wp1_3: [1, 3]
  wp1_4: [1, 4]
  wp1_5: [1, 5]
  wp1_6: [1, 6]
  wp1_7: [1, 7]
  wp1_8: [1, 8]
  wp2_1: [2, 1]
  wp2_2: [2, 2]
  wp3_5: [3, 5]
  wp5_7: [5, 7]
  wp8_1: [8, 1]
  wp8_3: [8, 3]
  wp8_4: [8, 4]
  wp9_1: [9, 1]
  wp9_2: [9, 2]
  wp9_3: [9, 3]
  wp9_4: [9, 4]
  wp9_5: [9, 5]
  wp9_6: [9, 6]
  wp9_7: [9, 7]
  wp9_8: [9, 8]
doors: {}
