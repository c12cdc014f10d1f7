"""PDDL 2.1: parsing into a typed model, the ground State, evaluation, plan validation, writing.

The single implementation used by the knowledge base, the dispatcher and plan validation.
"""
from .errors import PddlError
from .grounding import GroundAction, GroundActionError, ground_action
from .model import (
                    Action,
                    And,
                    Atom,
                    Compare,
                    Condition,
                    Domain,
                    Equals,
                    Imply,
                    Not,
                    Or,
                    Problem,
                    UndefinedFluent,
)
from .parser import Fact, load_domain, load_problem, parse_domain, parse_expression, parse_fact, parse_problem
from .state import State, atom_text, number_text
from .validate import PlanStep, ValidationResult, validate_plan
from .writer import goal_condition, write_problem, write_problem_as_rosplan

__all__ = [
    "PddlError", "Fact", "parse_fact", "load_domain", "parse_domain", "load_problem", "parse_problem", "State",
    "ground_action", "GroundAction", "GroundActionError", "PlanStep", "validate_plan",
    "ValidationResult", "write_problem", "write_problem_as_rosplan", "parse_expression", "goal_condition", "Domain", "Problem", "Action",
    "Condition", "Atom", "Not", "And", "Or", "Imply", "Equals", "Compare", "UndefinedFluent",
    "atom_text", "number_text",
]
