"""Run a planner as a subprocess (no shell) with a wall-clock limit."""
import os
import shutil
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from typing import Callable, List, Optional

# Programs that run the next word of the command line (ROSPlan's default form is
# "timeout 10 /path/popf DOMAIN PROBLEM"); the planner is the program they wrap.
_WRAPPERS = {"timeout": 1, "nice": 0, "env": 0, "nohup": 0, "stdbuf": 0}
STOP_POLL = 0.05       # wall s between looks at a stop event
STOPPED = "planner stopped: the plan taken cannot be improved on"
# exit codes with which a wrapper says it could not run its program
_CANNOT_RUN = {126: "planner not executable", 127: "planner not found"}


@dataclass
class PlannerRun:
    argv: List[str]
    returncode: Optional[int]     # None when the planner did not start or was killed on timeout
    stdout: str
    stderr: str
    elapsed: float                # seconds of wall time
    failure: str = ""             # why the run itself failed: missing, not executable, timeout


def wrapped_program(argv: List[str]) -> str:
    """The planner a command line runs: argv[0], or the program a wrapper such as ``timeout``
    runs ('' when the wrapper has none)."""
    index = 0
    while index < len(argv) and os.path.basename(argv[index]) in _WRAPPERS:
        positional = _WRAPPERS[os.path.basename(argv[index])]
        index += 1
        while index < len(argv) and (argv[index].startswith("-") or "=" in argv[index]
                                     and not argv[index].startswith("/")):
            if argv[index] in ("-s", "-k", "-n", "--signal", "--kill-after"):
                index += 1          # an option with a value
            index += 1
        index += positional         # timeout's duration
    return argv[index] if index < len(argv) else ""


def missing_program(argv: List[str]) -> str:
    """Why the planner of argv cannot run ('' when it can be found and executed)."""
    program = wrapped_program(argv)
    if not program:
        return "planner not found: %r runs no program" % " ".join(argv)
    if os.sep in program:
        if not os.path.isfile(program):
            return "planner not found: %s" % program
        if not os.access(program, os.X_OK):
            return "planner not executable: %s" % program
        return ""
    return "" if shutil.which(program) else "planner not found: %s" % program


def run_planner(argv: List[str], timeout: float, cwd: Optional[str] = None,
                clock: Callable[[], float] = time.monotonic,
                stop: Optional[threading.Event] = None) -> PlannerRun:
    """Run ``argv``; on timeout, or as soon as ``stop`` is set, the planner and any children it
    spawned are killed. A planner that cannot be found or executed (also behind a wrapper such
    as ``timeout``) is a failure, not a run."""
    missing = missing_program(argv)
    if missing:
        return PlannerRun(argv, None, "", "", 0.0, missing)
    began = clock()
    try:
        process = subprocess.Popen(argv, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True, errors="replace",
                                   start_new_session=True)  # own process group, killed as a whole
    except FileNotFoundError:
        return PlannerRun(argv, None, "", "", 0.0, f"planner not found: {argv[0]}")
    except PermissionError:
        return PlannerRun(argv, None, "", "", 0.0, f"planner not executable: {argv[0]}")
    except OSError as error:
        return PlannerRun(argv, None, "", "", 0.0, f"planner {argv[0]} could not start: {error}")
    ends = began + timeout
    while True:
        # without a stop event one wait; with one, short waits that look at it in between
        wait = timeout if stop is None else max(0.0, min(STOP_POLL, ends - clock()))
        try:
            stdout, stderr = process.communicate(timeout=wait)
            break
        except subprocess.TimeoutExpired:
            stopped = stop is not None and stop.is_set()
            if stopped or stop is None or clock() >= ends:
                _kill_group(process)
                stdout, stderr = process.communicate()
                return PlannerRun(argv, None, stdout, stderr, clock() - began,
                                  STOPPED if stopped else f"planner timed out after {timeout:g} s")
    if process.returncode in _CANNOT_RUN and wrapped_program(argv) != argv[0]:
        return PlannerRun(argv, None, stdout, stderr, clock() - began,
                          f"{_CANNOT_RUN[process.returncode]}: {wrapped_program(argv)}")
    return PlannerRun(argv, process.returncode, stdout, stderr, clock() - began)


def _kill_group(process: "subprocess.Popen[str]") -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
