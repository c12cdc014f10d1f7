# A warehouse for fleets of 12 to 32 robots: two blocks of shelf racks (eight one-cell aisles
# each, three cells long) between a north aisle, a cross aisle and a south aisle; a staging area
# on the east side; a door corridor from the south aisle down to the dock.
# Rows run from the top (highest y) down to y = 0; '#' wall or rack, '.' free, 'D' a door cell.
# Cell (x, y) has its centre at origin + ((x + 0.5) * resolution, (y + 0.5) * resolution).
name: warehouse
resolution: 0.5
origin: [0.0, 0.0]
grid:
  - "######################"   # y = 15
  - "#....................#"   # y = 14  north aisle
  - "#.#.#.#.#.#.#.#.#....#"   # y = 13  rack block A: aisles at x = 1, 3, .., 15
  - "#.#.#.#.#.#.#.#.#....#"   # y = 12
  - "#.#.#.#.#.#.#.#.#....#"   # y = 11
  - "#....................#"   # y = 10  cross aisle
  - "#.#.#.#.#.#.#.#.#....#"   # y = 9   rack block B
  - "#.#.#.#.#.#.#.#.#....#"   # y = 8
  - "#.#.#.#.#.#.#.#.#....#"   # y = 7
  - "#....................#"   # y = 6   south aisle
  - "#########.############"   # y = 5   door corridor
  - "#########D############"   # y = 4   dock door at (9, 4)
  - "#....................#"   # y = 3   dock
  - "#....................#"   # y = 2
  - "#....................#"   # y = 1
  - "######################"   # y = 0
waypoints:          # name: [cell x, cell y]
  a1: [1, 12]       # pick stations in the aisles of block A
  a2: [3, 12]
  a3: [5, 12]
  a4: [7, 12]
  a5: [9, 12]
  a6: [11, 12]
  a7: [13, 12]
  a8: [15, 12]
  b1: [1, 8]        # pick stations in the aisles of block B
  b2: [3, 8]
  b3: [5, 8]
  b4: [7, 8]
  b5: [9, 8]
  b6: [11, 8]
  b7: [13, 8]
  b8: [15, 8]
  n1: [2, 14]       # north aisle
  n2: [6, 14]
  n3: [10, 14]
  n4: [14, 14]
  n5: [18, 14]
  c1: [2, 10]       # cross aisle
  c2: [6, 10]
  c3: [10, 10]
  c4: [14, 10]
  c5: [18, 10]
  s1: [2, 6]        # south aisle
  s2: [5, 6]
  s3: [13, 6]
  s4: [17, 6]
  st1: [19, 12]     # staging area
  st2: [19, 8]
  door_n: [8, 6]    # the aisle side of the dock door (its switch), beside the corridor
  door_s: [10, 2]   # the dock side of the dock door (its second switch)
  d1: [2, 2]        # dock bays
  d2: [6, 2]
  dock: [14, 2]
  d3: [18, 2]
slots:              # where robots sent to a waypoint may stop (default: its cell and free
                    # neighbours); the door's switches keep both ends of the corridor free
  door_n: [[8, 6], [7, 6]]
  door_s: [[10, 2], [11, 2], [10, 1]]
doors:
  dock_door:
    cells: [[9, 4]]
    between: [door_n, door_s]
    operated_from: [door_n, door_s]
    initially: closed
