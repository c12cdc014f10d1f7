"""The dispatcher's parameters, including the names upstream ROSPlan users already have in their
launch files (pure: the ROS node passes the parameters it found as a dict).

- ``dispatch_mode`` (ours) wins. Without it, the old single-node dispatcher's pair
  ``dispatch_concurrent`` / ``dispatch_on_completion`` selects one of ROSPlan's four modes; a
  missing half takes the default of that pair that is safest to run (not concurrent, on
  completion). Neither given: ``multirobot``.
- ``action_timeout_factor`` (ours: timeout = planned duration x factor) wins. Without it,
  master's ``action_timeout_fraction`` f widens the planned duration by f, as upstream's Esterel
  dispatcher widens its edge bounds: factor = 1 + f. ``timeout_actions: false`` switches
  per-action timeouts off (factor None) — upstream's way to wait forever, kept because users ask
  for it; the dispatcher still fails a plan whose next action can never start.
"""
from dataclasses import dataclass, field
from typing import List, Mapping, Optional

DEFAULT_MODE = "multirobot"
DEFAULT_TIMEOUT_FACTOR = 2.0

_OLD_MODES = {
    (True, True): "concurrent_on_completion",
    (False, True): "sequential_on_completion",
    (False, False): "sequential_timed",
    (True, False): "concurrent_timed",
}


@dataclass
class DispatchParams:
    mode: str = DEFAULT_MODE
    action_timeout_factor: Optional[float] = DEFAULT_TIMEOUT_FACTOR   # None: no timeouts
    notes: List[str] = field(default_factory=list)   # how aliases were understood, for the log


def _flag(value: object, name: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.strip().lower() in ("true", "false"):
        return value.strip().lower() == "true"
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    raise ValueError("parameter %s must be true or false, got %r" % (name, value))


def _number(value: object, name: str) -> float:
    try:
        number = float(value)  # type: ignore[arg-type]  # anything float() takes; others refused
    except (TypeError, ValueError):
        raise ValueError("parameter %s must be a number, got %r" % (name, value)) from None
    if number != number or number < 0:
        raise ValueError("parameter %s must be >= 0, got %r" % (name, value))
    return number


def resolve_dispatch_params(given: Mapping[str, object]) -> DispatchParams:
    """DispatchParams from the parameters present in `given` (name -> value); ValueError with
    the parameter's name on a value of the wrong kind."""
    out = DispatchParams()
    concurrent, on_completion = given.get("dispatch_concurrent"), given.get("dispatch_on_completion")
    if "dispatch_mode" in given:
        out.mode = str(given["dispatch_mode"])
        if concurrent is not None or on_completion is not None:
            out.notes.append("dispatch_mode %s given: dispatch_concurrent / dispatch_on_completion "
                             "ignored" % out.mode)
    elif concurrent is not None or on_completion is not None:
        key = (_flag(concurrent, "dispatch_concurrent") if concurrent is not None else False,
               _flag(on_completion, "dispatch_on_completion") if on_completion is not None else True)
        out.mode = _OLD_MODES[key]
        out.notes.append("dispatch_concurrent %s, dispatch_on_completion %s: mode %s"
                         % (str(key[0]).lower(), str(key[1]).lower(), out.mode))

    timeouts = _flag(given["timeout_actions"], "timeout_actions") if "timeout_actions" in given else None
    if "action_timeout_factor" in given:
        out.action_timeout_factor = _number(given["action_timeout_factor"], "action_timeout_factor")
        if out.action_timeout_factor <= 0:
            raise ValueError("parameter action_timeout_factor must be > 0, got %r"
                             % given["action_timeout_factor"])
        if "action_timeout_fraction" in given:
            out.notes.append("action_timeout_factor given: action_timeout_fraction ignored")
    elif "action_timeout_fraction" in given:
        fraction = _number(given["action_timeout_fraction"], "action_timeout_fraction")
        out.action_timeout_factor = 1.0 + fraction
        out.notes.append("action_timeout_fraction %g: timeout = planned duration x %g"
                         % (fraction, out.action_timeout_factor))
    if timeouts is False:
        out.action_timeout_factor = None
        out.notes.append("timeout_actions false: no per-action timeout (an action whose robot "
                         "never answers is waited for until cancel_dispatch)")
    return out
