"""Readers for the plan text that temporal planners print.

Three dialects share one line shape, ``time: (name arg ...) [duration]``, and differ in the
details a reader must not trip over:

* LPG-td plan files (``-out FILE``): UPPER-CASE names, lines not sorted by start time and,
  with ``-n 1``, an extra ``)`` after the duration.  LPG's stdout repeats every improved plan
  after a ``Plan computed:`` header, with durations as ``[D:10.00; C:1.00]``.
* POPF / OPTIC: every improved plan is printed; the last one is the best.
* Kairos ``--format popf``: one plan after ``;;;; Solution Found``.

Readers return :class:`PlanLine` records (lower-cased, in file order); matching names to the
domain and sorting happen later, once a domain is at hand.
"""
import math
import re
from dataclasses import dataclass
from typing import List, Optional, Tuple

FORMATS = ("auto", "lpg", "popf", "kairos")
# ActionDispatch carries duration and dispatch_time as float32: a larger number cannot be packed
# (rospy's publisher fails half way and stays broken), so a plan holding one is refused here
WIRE_FLOAT_MAX = 3.4028234663852886e38

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_PLAN_LINE = re.compile(
    r"^\s*(?P<start>" + _NUMBER + r")\s*:\s*"
    r"\(\s*(?P<body>[^()]*?)\s*\)"
    r"\s*(?:\[(?P<duration>[^\]]*)\])?"
    r"\s*\)?\s*(?:;.*)?$"
)
_LPG_DURATION = re.compile(r"D\s*:\s*(" + _NUMBER + r")")


class PlanReadError(ValueError):
    """The planner output holds no readable plan, or a malformed plan line."""


@dataclass(frozen=True)
class PlanLine:
    start: float
    name: str
    args: Tuple[str, ...]
    duration: Optional[float]   # None: the planner printed no duration (instantaneous action)
    line_number: int


def parse_plan_line(line: str, line_number: int) -> Optional[PlanLine]:
    """One ``t: (name args) [d]`` line, or None when the line is not a plan line."""
    match = _PLAN_LINE.match(line)
    if match is None:
        return None
    words = match.group("body").lower().split()
    if not words:
        raise PlanReadError(f"line {line_number}: empty action in {line.strip()!r}")
    start = _wire_number(float(match.group("start")), "start time", line, line_number)
    return PlanLine(start, words[0], tuple(words[1:]),
                    _duration(match.group("duration"), line, line_number), line_number)


def _duration(text: Optional[str], line: str, line_number: int) -> Optional[float]:
    if text is None:
        return None
    lpg = _LPG_DURATION.search(text)
    try:
        value = float(lpg.group(1) if lpg else text.strip())
    except ValueError:
        raise PlanReadError(f"line {line_number}: unreadable duration [{text}]") from None
    return _wire_number(value, "duration", line, line_number)


def _wire_number(value: float, what: str, line: str, line_number: int) -> float:
    """value when it is a time the plan messages can carry: finite, not negative, within float32."""
    if math.isnan(value) or math.isinf(value):
        why = "is not a number" if math.isnan(value) else "is infinite"
    elif value < 0:
        why = "is negative"
    elif value > WIRE_FLOAT_MAX:
        why = "is larger than the float32 the plan messages carry (%.7g)" % WIRE_FLOAT_MAX
    else:
        return value
    raise PlanReadError(f"line {line_number}: {what} {value!r} {why} in {line.strip()[:200]!r}")


def _plan_blocks(lines: List[str], first_line_number: int = 1) -> List[List[PlanLine]]:
    """Runs of consecutive plan lines; blank lines do not break a run, any other text does."""
    blocks, current = [], []
    for offset, line in enumerate(lines):
        if not line.strip():
            continue
        step = parse_plan_line(line, first_line_number + offset)
        if step is not None:
            current.append(step)
        elif current:
            blocks.append(current)
            current = []
    if current:
        blocks.append(current)
    return blocks


def _last_block(text: str, what: str) -> List[PlanLine]:
    blocks = _plan_blocks(text.splitlines())
    if not blocks:
        raise PlanReadError(f"no plan found in the {what} output")
    return blocks[-1]


def read_lpg_output(text: str) -> List[PlanLine]:
    """An LPG-td plan file, or LPG's stdout (the last ``Plan computed:`` section)."""
    lines = text.splitlines()
    headers = [i for i, line in enumerate(lines) if line.strip().startswith("Plan computed:")]
    if headers:
        start = headers[-1] + 1
        blocks = _plan_blocks(lines[start:], first_line_number=start + 1)
        if not blocks:
            raise PlanReadError(f"line {start}: 'Plan computed:' is followed by no plan line")
        return blocks[0]
    return _last_block(text, "LPG")


def read_popf_output(text: str) -> List[PlanLine]:
    """POPF / OPTIC output: the last plan printed is the best one."""
    return _last_block(text, "POPF")


def read_kairos_output(text: str) -> List[PlanLine]:
    """Kairos ``--format popf`` output (one plan)."""
    return _last_block(text, "Kairos")


def detect_format(text: str) -> str:
    """'lpg' or 'popf' (Kairos writes the POPF dialect, so the two read alike)."""
    if "LPG" in text[:2000] or "Plan computed:" in text:
        return "lpg"
    return "popf"


_READERS = {"lpg": read_lpg_output, "popf": read_popf_output, "kairos": read_kairos_output}


def read_plan_output(text: str, plan_format: str = "auto") -> List[PlanLine]:
    """Read a planner's output in ``plan_format`` (one of FORMATS; 'auto' detects it)."""
    if plan_format not in FORMATS:
        raise PlanReadError(f"unknown plan format {plan_format!r} (expected one of {', '.join(FORMATS)})")
    if plan_format == "auto":
        plan_format = detect_format(text)
    return _READERS[plan_format](text)
