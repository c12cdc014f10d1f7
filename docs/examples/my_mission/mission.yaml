# A user's own mission on a world outside the package: three carriers that only drive and one
# door opener. carrier1 goes to the packing room behind door d1 (the opener opens it and closes
# it again behind the carrier); carrier2 and carrier3 swap their docks through the aisles.
# The world path is relative to this file.
name: my_mission
world: warehouse.yaml
domain: domains/doors/domain.pddl       # a package path: looked up in the package
robots:
  carrier1: {start: dock1, yaw: north, capabilities: [goto_waypoint]}
  carrier2: {pose: [0.75, 3.75, -1.5708], capabilities: [goto_waypoint]}
  carrier3: {start: dock3, capabilities: [goto_waypoint]}
  opener: {start: aisle1}               # all of the domain's actions: goto, open_door, close_door
goals:
  robots: {carrier1: pack1, carrier2: dock3, carrier3: dock2}
  doors: {d1: closed}
launch: {real_time_factor: 4.0, record: true, path_timeout: 60.0, action_timeout_factor: 6.0}
