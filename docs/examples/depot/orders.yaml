# The depot of docs/examples/depot with orders instead of one goal (docs/goal-orders.md): crates
# appear at the bays while the carriers work, each to be brought to the dock or the packing table.
#   python -m rosplan_multirobot.scenario run docs/examples/depot/orders.yaml --out /tmp/depot_orders
name: depot_orders
world: world.yaml
domain: domain.pddl
robots:
  carrier1: {start: dock, type: carrier}
  carrier2: {start: pack, type: carrier}
init:
  - "(free carrier1)"
  - "(free carrier2)"
orders:
  rate_per_hour: 240
  duration: 90
  seed: 3
  pickups: [bay_a, bay_b]
  drops: [dock, pack]
  item: {type: crate, at: crate_on, prefix: crate}
launch:
  real_time_factor: 3.0
