"""Planner command templates, in the style of ROSPlan's ``planner_command`` parameter.

A template is one command line; ``DOMAIN``, ``PROBLEM`` and (optionally) ``PLAN`` are replaced,
as whole words, by the domain file, the problem file and a plan file the planner should write.
The line is split with shlex and run without a shell, so paths with spaces are safe and nothing
in a template is ever interpreted by a shell.

Names in templates that are not paths: ``LPG`` stands for the LPG-td binary shipped in the
``up-lpg`` wheel (found through the installed package, wherever the environment is) and
``KAIROS`` for the ``kairos`` executable on PATH or next to the running interpreter.
"""
import importlib.util
import os
import shlex
import shutil
import sys
from typing import List

from .decompose import DECOMPOSE
from .portfolio import PORTFOLIOS

# -seed fixes LPG's random restarts: the same problem gives the same plan on every run.
LPG_QUALITY = "LPG -o DOMAIN -f PROBLEM -quality -cputime 5 -seed 1 -out PLAN"
LPG_FIRST = "LPG -o DOMAIN -f PROBLEM -n 1 -seed 1 -out PLAN"
KAIROS = "KAIROS solve DOMAIN PROBLEM --timeout 10 --no-improvement 1 --format popf --threads 1"
# Kairos's first plan on its makespan engine (snap actions): no anytime phase, one thread, so
# the same problem gives the same plan however loaded the machine is.
KAIROS_FIRST = ("KAIROS solve DOMAIN PROBLEM --engine m3 --no-anytime --timeout 30 --format popf "
                "--threads 1")
POPF = "popf DOMAIN PROBLEM"
# LPG's quality search with a budget of search steps instead of CPU seconds: LPG_SEARCH_STEPS
# steps for the first restart of local search (LPG's default is 500), at most two restarts per
# repeat, one repeat and no best-first search afterwards, so it ends on its own, with or without
# a plan, and the same problem gets the same answer however loaded the machine is. 150 steps
# are the fewest with which it still finds the rover's 80.2 s plan. On the generated warehouses
# the steps hardly bound it (15 CPU s at 16 robots with 200 steps, 13 with 500): there the
# default portfolio stops it once Kairos's plan reaches the makespan lower bound.
LPG_SEARCH_STEPS = 200
LPG_BOUNDED = ("LPG -o DOMAIN -f PROBLEM -quality -search_steps %d -restarts 2 -repeats 1 "
               "-nobestfirst -seed 1 -out PLAN" % LPG_SEARCH_STEPS)

TEMPLATES = {"lpg": LPG_QUALITY, "lpg_first": LPG_FIRST, "lpg_bounded": LPG_BOUNDED,
             "kairos": KAIROS, "kairos_first": KAIROS_FIRST, "popf": POPF}
# The planner interface's default: a portfolio name (planning/portfolio.py), not a template.
DEFAULT_COMMAND = "portfolio"


def planner_names() -> List[str]:
    """Every name ~planner_command accepts besides a command line: templates, portfolios and
    `decompose` (planning/decompose.py)."""
    return list(TEMPLATES) + [name for name in PORTFOLIOS if name not in TEMPLATES] + [DECOMPOSE]


class PlannerCommandError(ValueError):
    """A command template that cannot be turned into a command line."""


def lpg_binary() -> str:
    """Path of the LPG-td binary inside the installed up_lpg package ('' when not installed)."""
    spec = importlib.util.find_spec("up_lpg")
    if spec is None or not spec.submodule_search_locations:
        return ""
    return os.path.join(list(spec.submodule_search_locations)[0], "lpg")


def kairos_binary() -> str:
    """The kairos executable beside the running interpreter, else on PATH."""
    beside_python = os.path.join(os.path.dirname(sys.executable), "kairos")
    if os.access(beside_python, os.X_OK):
        return beside_python
    return shutil.which("kairos") or "kairos"


_PROGRAM_NAMES = {"LPG": lpg_binary, "KAIROS": kairos_binary}


def resolve_template(template: str) -> str:
    """A template as given, or the named template for a name of TEMPLATES."""
    template = (template or "").strip()
    return TEMPLATES.get(template, template)


def uses_plan_file(template: str) -> bool:
    """Whether the template writes its plan to a PLAN file."""
    return "PLAN" in _split(resolve_template(template))


def build_argv(template: str, domain_path: str, problem_path: str, plan_path: str = "") -> List[str]:
    """The argument vector for one planner run; raises PlannerCommandError on a bad template."""
    words = _split(resolve_template(template))
    if not words:
        raise PlannerCommandError("the planner command is empty")
    for needed in ("DOMAIN", "PROBLEM"):
        if needed not in words:
            raise PlannerCommandError(f"the planner command {template!r} has no {needed} placeholder")
    if "PLAN" in words and not plan_path:
        raise PlannerCommandError(f"the planner command {template!r} writes PLAN but no plan path was given")
    values = {"DOMAIN": domain_path, "PROBLEM": problem_path, "PLAN": plan_path}
    argv = [values.get(word, word) for word in words]
    if argv[0] in _PROGRAM_NAMES:
        program = _PROGRAM_NAMES[argv[0]]()
        if not program:
            raise PlannerCommandError(f"{argv[0]} is not installed (the up-lpg package is missing)")
        if argv[0] == "LPG" and "-out" not in argv and "-noout" not in argv:
            # without -out LPG writes plan_<problem>_1.SOL beside the problem file (into domains/)
            argv.append("-noout")
        argv[0] = program
    return argv


def _split(template: str) -> List[str]:
    try:
        return shlex.split(template)
    except ValueError as error:
        raise PlannerCommandError(f"the planner command {template!r} cannot be split: {error}") from None
