# Your own domain through the scenario tool (docs/scenario_tool.md, "Your own domain"): three
# bots, robot parameter ?r, drive move, predicates of the domain's own. Everything the tool needs
# to know is read from domain.pddl; `vocabulary:` would name what it cannot infer, e.g.
#   vocabulary: {robot_key: r, drive: move, at: at_bot, connected: link, distance: dist}
#   python -m rosplan_multirobot.scenario run docs/examples/clinic/scenario.yaml --out /tmp/clinic
name: clinic
world: world.yaml
domain: domain.pddl
robots:
  porter: {start: desk, type: bot, capabilities: [move, push_open, pull_shut]}
  bot2: {start: entrance, type: bot, capabilities: [move]}
  bot3: {start: lift, type: bot, capabilities: [move]}
goals:
  robots: {bot2: bed1, bot3: desk}
