# Sixteen robots in the warehouse (worlds/warehouse.yaml): twelve swap places across the cross
# aisle, each with a robot of the other rack block (a one-cell aisle each way); three are sent
# from the staging area to one dock waypoint behind the closed dock door; robots 13 to 16 can
# open it.
name: warehouse16
world: worlds/warehouse.yaml
domain: domains/doors/domain.pddl
robots:
  robot1: {start: a1, capabilities: [goto_waypoint]}
  robot2: {start: a2, capabilities: [goto_waypoint]}
  robot3: {start: a3, capabilities: [goto_waypoint]}
  robot4: {start: a4, capabilities: [goto_waypoint]}
  robot5: {start: a5, capabilities: [goto_waypoint]}
  robot6: {start: a6, capabilities: [goto_waypoint]}
  robot7: {start: b1, yaw: north, capabilities: [goto_waypoint]}
  robot8: {start: b2, yaw: north, capabilities: [goto_waypoint]}
  robot9: {start: b3, yaw: north, capabilities: [goto_waypoint]}
  robot10: {start: b4, yaw: north, capabilities: [goto_waypoint]}
  robot11: {start: b5, yaw: north, capabilities: [goto_waypoint]}
  robot12: {start: b6, yaw: north, capabilities: [goto_waypoint]}
  robot13: {start: st1, yaw: west}
  robot14: {start: st2, yaw: west}
  robot15: {start: n5, yaw: west}
  robot16: {start: c5, yaw: west}
goals:
  robots:
    robot1: b2
    robot8: a1
    robot2: b1
    robot7: a2
    robot3: b4
    robot10: a3
    robot4: b3
    robot9: a4
    robot5: b6
    robot12: a5
    robot6: b5
    robot11: a6
    robot13: dock
    robot14: dock
    robot15: dock
