# issue 31: sim1 with bytes that are not UTF-8 (line 7). Seed simulation 1: two robots, two doors (dispatch and collision avoidance).
# robot1 starts at wp1, robot2 at wp0; robot2 must reach wp10 (room B) and door b end closed.
name: sim1
world: worlds/doors.yaml
domain: domains/doors/domain.pddl
robots:
  robot1: {start: wp1}   # ÿþ
  robot2: {start: wp0}
goals:
  robots: {robot2: wp10}
  doors: {b: closed}
launch:
  dispatch_mode: multirobot
