# Three librarians (robot parameter ?agent, drive roll) shelve two returned books; librarian3
# only drives (no grab/shelve interface: the generated domain gives it no book to carry) and
# ends at the desk. Objects, initial facts, a function's values and goal facts of the domain's
# own (docs/scenario_tool.md, "Objects, facts and goals of your own").
#   python -m rosplan_multirobot.scenario run docs/examples/library/scenario.yaml --out /tmp/library
name: library
world: world.yaml
domain: domain.pddl
robots:
  librarian1: {start: reading, type: librarian}
  librarian2: {start: lounge, type: librarian}
  librarian3: {start: shelf_c, type: librarian, capabilities: [roll]}
objects:
  book: [atlas, novel]
init:
  - "(book_in atlas returns)"
  - "(book_in novel desk)"
  - "(= (weight atlas) 3)"
  - "(= (weight novel) 1)"
  - "(hands_empty librarian1)"
  - "(hands_empty librarian2)"
  - "(hands_empty librarian3)"
goals:
  robots: {librarian3: desk}
  facts:
    - "(book_in atlas shelf_a)"
    - "(book_in novel shelf_b)"
