# Twelve robots in the warehouse (worlds/warehouse.yaml): eight swap places across the cross
# aisle, each with a robot of the other rack block; three are sent from the staging area and
# the north aisle to one dock waypoint behind the closed dock door; robots 9 to 12 can open it.
name: warehouse12
world: worlds/warehouse.yaml
domain: domains/doors/domain.pddl
robots:
  robot1: {start: a1, capabilities: [goto_waypoint]}
  robot2: {start: a2, capabilities: [goto_waypoint]}
  robot3: {start: a3, capabilities: [goto_waypoint]}
  robot4: {start: a4, capabilities: [goto_waypoint]}
  robot5: {start: b1, yaw: north, capabilities: [goto_waypoint]}
  robot6: {start: b2, yaw: north, capabilities: [goto_waypoint]}
  robot7: {start: b3, yaw: north, capabilities: [goto_waypoint]}
  robot8: {start: b4, yaw: north, capabilities: [goto_waypoint]}
  robot9: {start: st1, yaw: west}
  robot10: {start: st2, yaw: west}
  robot11: {start: n5, yaw: west}
  robot12: {start: c5, yaw: west}
goals:
  robots:
    robot1: b2
    robot6: a1
    robot2: b1
    robot5: a2
    robot3: b4
    robot8: a3
    robot4: b3
    robot7: a4
    robot9: dock
    robot10: dock
    robot11: dock
