"""The scenario tool: scenario files (scenarios/*.yaml) -> PDDL problem, waypoint file, world file
and launch file with one group per robot; `python -m rosplan_multirobot.scenario` runs them."""
from .generate import (
                       connected_pairs,
                       generate,
                       goal_atoms,
                       initial_state,
                       launch_text,
                       problem_text,
                       waypoint_file_data,
                       world_file_data,
)
from .load import load_scenario, scenario_from_dict
from .model import Goals, Robot, Scenario, ScenarioError, scenario_to_dict
from .validation import reachable_waypoints

__all__ = ["Scenario", "Robot", "Goals", "ScenarioError", "load_scenario", "scenario_from_dict",
           "scenario_to_dict", "generate", "problem_text", "launch_text", "initial_state",
           "goal_atoms", "connected_pairs", "waypoint_file_data", "world_file_data",
           "reachable_waypoints"]
