# Two carriers (robot parameter ?bot, drive travel) move two crates: objects, initial facts and
# goal facts of the domain's own (docs/scenario_tool.md, "Objects, facts and goals of your own").
#   python -m rosplan_multirobot.scenario run docs/examples/depot/scenario.yaml --out /tmp/depot
name: depot
world: world.yaml
domain: domain.pddl
robots:
  carrier1: {start: dock, type: carrier}
  carrier2: {start: pack, type: carrier}
objects:
  crate: [crate1, crate2]
init:
  - "(crate_on crate1 bay_a)"
  - "(crate_on crate2 bay_b)"
  - "(free carrier1)"
  - "(free carrier2)"
goals:
  facts:
    - "(crate_on crate1 pack)"
    - "(crate_on crate2 dock)"
