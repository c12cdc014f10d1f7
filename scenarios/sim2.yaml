# Seed simulation 2: eight robots cross the four corridors, one goto_waypoint each.
name: sim2
world: worlds/corridors.yaml
domain: domains/doors/domain.pddl
robots:
  robot1: {start: wp1_1, capabilities: [goto_waypoint]}
  robot2: {start: wp1_3, capabilities: [goto_waypoint]}
  robot3: {start: wp1_4, capabilities: [goto_waypoint]}
  robot4: {start: wp1_7, capabilities: [goto_waypoint]}
  robot5: {start: wp9_1, capabilities: [goto_waypoint]}
  robot6: {start: wp9_3, capabilities: [goto_waypoint]}
  robot7: {start: wp9_5, capabilities: [goto_waypoint]}
  robot8: {start: wp9_7, capabilities: [goto_waypoint]}
goals:
  robots:
    robot1: wp9_8
    robot2: wp9_6
    robot3: wp9_4
    robot4: wp9_2
    robot5: wp1_6
    robot6: wp1_8
    robot7: wp1_4
    robot8: wp1_2
