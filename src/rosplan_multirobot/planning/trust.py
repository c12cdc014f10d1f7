"""What an untrusted planning request may choose: a configured planner, files under the
configured directories (ROSPlan runs whatever command a request names and writes wherever it
says; here that takes ~trust_requests)."""
import os
from typing import Dict, Iterable, List, Mapping, Set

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


class WrittenFiles:
    """Which files a node may (over)write: a path the operator configured, any file directly
    inside a configured directory, a file that does not exist yet (it is created), or one this
    object wrote since the node started. A file of someone else's (a bag, master.log, a user's
    plan) is never overwritten, whatever directory a request may name; nor is anything that is
    not a regular file, or a symbolic link (it could point out of the roots)."""

    def __init__(self, configured_files: Iterable[str] = (), configured_dirs: Iterable[str] = ()) -> None:
        self.configured_files = {os.path.abspath(p) for p in configured_files if p}
        self.configured_dirs = {os.path.abspath(d) for d in configured_dirs if d}
        self.written: Set[str] = set()

    def refusal(self, path: str) -> str:
        """Why path may not be written ('' when it may)."""
        path = os.path.abspath(path)
        if os.path.islink(path):
            return "%r is a symbolic link; it is never written through" % path[:200]
        if not os.path.lexists(path):
            return ""
        if not os.path.isfile(path):
            return "%r exists and is not a regular file" % path[:200]
        if (path in self.configured_files or path in self.written
                or os.path.dirname(path) in self.configured_dirs):
            return ""
        return ("%r exists and was not written by this node (only the configured paths, files in "
                "the configured data directory and files this node created may be overwritten)"
                % path[:200])

    def write(self, path: str, text: str, trusted: bool = False) -> None:
        """Write text to path (ValueError when refusal(path) says why not, unless trusted, as
        ~trust_requests makes a node; OSError as open)."""
        why = "" if trusted else self.refusal(path)
        if why:
            raise ValueError(why)
        path = os.path.abspath(path)
        with open(path, "w") as stream:
            stream.write(text)
        self.written.add(path)

    def claim(self, path: str) -> None:
        """Record a file written on this node's behalf (by a planner it ran)."""
        self.written.add(os.path.abspath(path))


def changed_settings(current: Mapping[str, object], configured: Mapping[str, object]) -> Dict[str, object]:
    """The settings whose value now differs from the one read at start-up: a parameter that names
    a command or a path and was changed at run time is checked as a request would be."""
    return {k: v for k, v in current.items() if v != configured.get(k)}
