"""What running a generated scenario needs without ROS: a free port for its own master, stopping
roslaunch, the result and summary files of a run (ros/nodes/scenario_run.py runs it)."""
import json
import os
import signal
import socket
import subprocess
from typing import Any, Dict, Optional, Sequence


def free_port() -> int:
    """A TCP port free on the loopback now (for a private master)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def stop_launch(proc: "subprocess.Popen[Any]", grace: float = 15.0) -> None:
    """Stop a roslaunch started in its own session: SIGINT (it shuts its nodes down cleanly),
    SIGKILL after `grace` seconds."""
    if proc.poll() is not None:
        return
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def read_result(path: str) -> Optional[Dict[str, Any]]:
    """The mission runner's result.json, or None when it is missing or not JSON."""
    try:
        with open(path) as f:
            data: Dict[str, Any] = json.load(f)
            return data
    except (OSError, ValueError):
        return None


def write_summary(path: str, snap: Dict[str, Any], result: Optional[Dict[str, Any]],
                  contacts: Dict[str, Any], seconds: float, timed_out: Optional[str] = None,
                  explanation: Sequence[str] = ()) -> Dict[str, Any]:
    """summary.json: the outcome, the replans and the contacts of a run (what tests read); a
    timed-out run says why (timed_out) and every run what went wrong (explanation: failed
    actions with their reasons, actions still running). Without the mission runner's result
    (a timeout) the replans are the plans the monitor saw, less one."""
    replans = (result or {}).get("replans")
    if replans is None:
        replans = max(0, len(snap.get("plans") or []) - 1)
    summary = {"finished": bool(snap.get("finished")),
               "goal_achieved": bool(snap.get("goal_achieved") or (result or {}).get("goal_achieved")),
               "replans": replans, "detail": snap.get("detail", ""),
               "timed_out": timed_out, "explanation": list(explanation),
               "contacts": contacts, "wall_seconds": round(seconds, 1)}
    if (result or {}).get("orders") is not None:     # an order stream's figures (order_feeder)
        summary["orders"] = (result or {})["orders"]
    with open(path, "w") as f:
        json.dump(summary, f, indent=2)
    return summary
