"""What an untrusted planning request may choose: a configured planner, files under the
configured directories (ROSPlan runs whatever command a request names and writes wherever it
says; here that takes ~trust_requests)."""
import os
from typing import Iterable, List, Mapping

from .commands import planner_names


def under(path: str, roots: Iterable[str]) -> bool:
    """Whether path, resolved (symbolic links and '..' followed), is one of the roots or inside
    one; empty roots are ignored."""
    real = os.path.realpath(path)
    for root in roots:
        if not root:
            continue
        top = os.path.realpath(root)
        if real == top or real.startswith(top.rstrip(os.sep) + os.sep):
            return True
    return False


def split_roots(value: object) -> List[str]:
    """Directories from a command line or ROS parameter: a list, or one string of directories
    separated by os.pathsep (':'), as PATH is."""
    if value is None or value == "":
        return []
    if isinstance(value, (list, tuple)):
        return [str(v) for v in value if str(v)]
    return [p for p in str(value).split(os.pathsep) if p]


def plan_roots(extra: object, data_path: str, problem_path: str) -> List[str]:
    """The directories a parsing request's plan_path may lie in (the domain's directory is added
    per request, since the domain may come from the knowledge base): the extra ones, data_path
    and the directory of problem_path."""
    roots = split_roots(extra) + [data_path]
    if problem_path:
        roots.append(os.path.dirname(os.path.abspath(problem_path)))
    return [r for r in roots if r]


def request_refusal(planner_command: str, paths: Mapping[str, str], configured_commands: Iterable[str],
                    roots: Mapping[str, Iterable[str]]) -> str:
    """Why a request may not run ('' when it may): planner_command must be empty, a template
    name or one of configured_commands; each non-empty paths[field] must lie under roots[field]."""
    if planner_command:
        allowed = set(planner_names()) | {c for c in configured_commands if c}
        if planner_command.strip() not in allowed:
            return ("planner_command %r is not a configured planner (%s or the node's "
                    "~planner_command); ~trust_requests true accepts any command (unsafe)"
                    % (planner_command[:200], ", ".join(sorted(planner_names()))))
    for field, value in paths.items():
        if value and not under(value, roots.get(field, ())):
            return ("%s %r is outside %s; ~trust_requests true accepts any path (unsafe)"
                    % (field, value[:200], " and ".join(r for r in roots.get(field, ()) if r)))
    return ""
