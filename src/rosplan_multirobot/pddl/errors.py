"""The one error type for bad PDDL input: it names the file, line and column."""
import difflib
import re
from typing import Iterable


class PddlError(ValueError):
    def __init__(self, message: str, file: str = "<string>", line: int = 0, column: int = 0) -> None:
        self.file = file
        self.line = line
        self.column = column
        self.message = message
        super().__init__("%s:%d:%d: %s" % (file, line, column, message))


# How much of a name or text taken from input an error message repeats.
CLIP_LENGTH = 80


def clip(text: object, limit: int = CLIP_LENGTH) -> str:
    """text, or its first `limit` characters and how long it was: input copied into an error
    message or a log line stays short whatever its size."""
    text = str(text)
    if len(text) <= limit:
        return text
    return "%s... (%d characters)" % (text[:limit], len(text))


# C0 controls but tab and newline, DEL and the C1 controls (\x9b is a one-byte CSI to terminals),
# the line and paragraph separators (a line break to some viewers) and the bidirectional
# overrides and isolates (they reorder what a reader sees)
_CONTROLS = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u2028\u2029\u200e\u200f\u202a-\u202e\u2066-\u2069]")


def _escaped(match: "re.Match[str]") -> str:
    code = ord(match.group())
    return "\\x%02x" % code if code < 0x100 else "\\u%04x" % code


def escape_controls(text: str) -> str:
    r"""text safe for one log record: control characters written as \xNN or \uNNNN (an ANSI
    escape or a carriage return in a name cannot repaint the terminal), and every line after the
    first indented, so no text from input can pass for a record of its own in rosout.log."""
    return _CONTROLS.sub(_escaped, text).replace("\n", "\n    ")


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest known name, or '' when nothing is close."""
    if len(name) > CLIP_LENGTH:
        return ""   # no name that long is close to a known one; comparing would only cost time
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return " (did you mean '%s'?)" % close[0] if close else ""
