#!/usr/bin/env python3
"""Runs the scenario tool's `run` on docs/examples/library (issue 27 items 2 and 8): robot key
?agent, drive roll, books as objects of the scenario's own with initial facts and function values
(their weights); a robot goal (librarian3 at the desk) beside the goal facts. librarian3 has no
grab/shelve interface, so the generated domain's can_grab keeps it from carrying a book. The
goal is reached with 0 contacts and every action attributed to its librarian
(example_mission.py)."""
import unittest

from example_mission import check_example, run_example

import rostest


class ScenarioLibraryRun(unittest.TestCase):
    def test_library_books_are_shelved(self):
        run = run_example("library")
        check_example(self, run, ["(book_in atlas shelf_a)", "(book_in novel shelf_b)"])
        self.assertIn("goal waypoints reached (on a slot of each, by pose): 1/1 (librarian3)",
                      run.output, run.tail)
        plan = run.read("rosplan_data", "plan.pddl").lower()
        self.assertRegex(plan, r"\(shelve librarian[12] atlas shelf_a\)")
        self.assertRegex(plan, r"\(shelve librarian[12] novel shelf_b\)")
        self.assertNotRegex(plan, r"\((grab|shelve) librarian3 ")
        self.assertIn("(can_grab librarian1)", run.read("problem.pddl"))


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_scenario_tool_library", ScenarioLibraryRun)
