"""Loading a scenario: parse it (model.py), check its map and domain (validation.py), then check
that the problem it generates (generate.py) loads. Every message names the file and the key.

This module sits above the three: the generator reads a validated scenario and the validator a
parsed one, so composing them here keeps each of them importing only what is below it.
"""
from __future__ import annotations

import os
from typing import Any, Optional

from ..pddl import PddlError
from ..safe_yaml import load_yaml_file
from ..textfile import TextFileError
from .generate import problem_text
from .model import MAX_SCENARIO_BYTES, Scenario, ScenarioError, parse_scenario
from .validation import validate


def load_scenario(path: str) -> Scenario:
    """Read, parse and validate a scenario file; raises ScenarioError naming the file and key."""
    try:
        data = load_yaml_file(path, MAX_SCENARIO_BYTES, "scenario file")
    except TextFileError as e:    # the cause tells callers which problem it was
        raise ScenarioError(str(e)) from e
    return scenario_from_dict(data, path, os.path.dirname(os.path.abspath(path)))


def scenario_from_dict(data: Any, path: str = "<memory>", base_dir: Optional[str] = None) -> Scenario:
    """Parse and validate a scenario given as plain data (the GUI posts JSON of this shape)."""
    scenario = parse_scenario(data, path, base_dir or os.getcwd())
    validate(scenario)
    check_problem(scenario)
    return scenario


def check_problem(scenario: Scenario) -> None:
    """The problem this validated scenario generates must load against its domain: a last check
    of what validate accepts against what generate writes."""
    try:
        problem_text(scenario)
    except PddlError as e:
        raise ScenarioError("%s: the problem this scenario generates does not load: %s"
                            % (scenario.path, e)) from e
