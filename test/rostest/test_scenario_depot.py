#!/usr/bin/env python3
"""Runs the scenario tool's `run` on docs/examples/depot (issue 27 items 2 and 8): robot key ?bot,
drive travel, crates as objects of the scenario's own with their initial facts; the carriers
lift and lower them until the goal facts (crate_on crate1 pack) and (crate_on crate2 dock) hold,
with 0 contacts and every action attributed to its carrier (example_mission.py)."""
import re
import unittest

from example_mission import check_example, run_example

import rostest


class ScenarioDepotRun(unittest.TestCase):
    def test_depot_crates_reach_their_spots(self):
        run = run_example("depot")
        check_example(self, run, ["(crate_on crate1 pack)", "(crate_on crate2 dock)"])
        plan = run.read("rosplan_data", "plan.pddl").lower()
        # the crates are carried: each is lifted where it starts and lowered at its goal
        for crate, start, end in (("crate1", "bay_a", "pack"), ("crate2", "bay_b", "dock")):
            self.assertRegex(plan, r"\(lift carrier\d %s %s\)" % (crate, start))
            self.assertRegex(plan, r"\(lower carrier\d %s %s\)" % (crate, end))
        self.assertTrue(re.search(r"\(travel carrier\d ", plan), plan)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_scenario_tool_depot", ScenarioDepotRun)
