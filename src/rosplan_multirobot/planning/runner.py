"""Run a planner as a subprocess (no shell) with a wall-clock limit."""
import os
import signal
import subprocess
import time
from dataclasses import dataclass
from typing import Callable, List, Optional


@dataclass
class PlannerRun:
    argv: List[str]
    returncode: Optional[int]     # None when the planner did not start or was killed on timeout
    stdout: str
    stderr: str
    elapsed: float                # seconds of wall time
    failure: str = ""             # why the run itself failed: missing, not executable, timeout


def run_planner(argv: List[str], timeout: float, cwd: Optional[str] = None,
                clock: Callable[[], float] = time.monotonic) -> PlannerRun:
    """Run ``argv``; on timeout the planner and any children it spawned are killed."""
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
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill_group(process)
        stdout, stderr = process.communicate()
        return PlannerRun(argv, None, stdout, stderr, clock() - began,
                          f"planner timed out after {timeout:g} s")
    return PlannerRun(argv, process.returncode, stdout, stderr, clock() - began)


def _kill_group(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
