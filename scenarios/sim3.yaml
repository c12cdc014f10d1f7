# Seed simulation 3: five robots on the corridors map. In the seed the path requests were
# staggered by a script (t=0: robot1, robot2; t=5: robot3; t=7: robot4, robot5); as a mission,
# each robot gets one goto_waypoint to its end point and the planner decides when.
name: sim3
world: worlds/corridors.yaml
domain: domains/doors/domain.pddl
robots:
  robot1: {start: wp1_1, capabilities: [goto_waypoint]}
  robot2: {start: wp8_1, capabilities: [goto_waypoint]}
  robot3: {start: wp1_5, capabilities: [goto_waypoint]}
  robot4: {start: wp5_7, capabilities: [goto_waypoint]}
  robot5: {start: wp9_2, capabilities: [goto_waypoint]}
goals:
  robots:
    robot1: wp8_3
    robot2: wp3_5
    robot3: wp8_4
    robot4: wp2_1
    robot5: wp2_2
