"""Reading the project's text input files (worlds, scenarios, PDDL): UTF-8, regular files only,
bounded in size, every failure a TextFileError naming the file and, for bad bytes, the line and
column -- never a UnicodeDecodeError from deep inside a reader, and never an open() that blocks
on a FIFO or a device.
"""
from __future__ import annotations

import os
import re
import stat
from enum import Enum
from typing import Optional

# How much of the input an error message repeats (texts of any size stay short in a log line).
MESSAGE_LIMIT = 300


class TextProblem(Enum):
    """Why a file was refused (what a caller maps to its own status or kind)."""
    UNREADABLE = "unreadable"        # missing, no permission, a bad path
    NOT_REGULAR = "not_regular"      # a directory, FIFO, socket or device
    TOO_LARGE = "too_large"
    NOT_UTF8 = "not_utf8"
    NOT_PRINTABLE = "not_printable"  # control characters a YAML file may not hold
    SYNTAX = "syntax"                # the text is not valid for its format
    ALIAS = "alias"                  # a YAML alias (a reference to an anchor)
    TOO_DEEP = "too_deep"            # nesting deeper than the reader allows


class TextFileError(ValueError):
    """A file (or text) the reader refuses: str() is 'file:line:column: why' (line and column
    from 1; 'file: why' when the problem is the whole file)."""

    def __init__(self, problem: TextProblem, reason: str, file: str, line: int = 0,
                 column: int = 0) -> None:
        self.problem, self.reason, self.file = problem, clip_message(reason), file
        self.line, self.column = line, column
        shown = shown_path(file)
        where = "%s:%d:%d" % (shown, line, column) if line else shown
        super().__init__("%s: %s" % (where, self.reason))


_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def shown_path(path: str) -> str:
    """path as a message shows it: control characters escaped (a file name cannot forge a log
    line), clipped."""
    shown = _CONTROL.sub(lambda m: "\\x%02x" % ord(m.group()), path)
    return clip_message(shown, 200)


def clip_message(text: str, limit: int = MESSAGE_LIMIT) -> str:
    """text, cut to `limit` characters with a note of its length when longer."""
    if len(text) <= limit:
        return text
    return "%s... (%d characters in all)" % (text[:limit], len(text))


def position(text: str, offset: int) -> tuple[int, int]:
    """(line, column), both from 1, of character `offset` of text."""
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def decode_utf8(data: bytes, file: str) -> str:
    """data as text; TextFileError with the line and column of the first byte that is not UTF-8."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        head = data[:e.start].decode("utf-8")     # all valid: e.start is the first bad byte
        line, column = position(head, len(head))  # columns in characters, as editors count
        raise TextFileError(TextProblem.NOT_UTF8, "not valid UTF-8 (byte 0x%02x); save the file "
                            "as UTF-8" % data[e.start], file, line, column) from e


def read_bytes(path: str, max_bytes: Optional[int] = None, what: str = "file") -> bytes:
    """The bytes of the regular file at path, at most max_bytes of them."""
    try:
        # O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except (OSError, ValueError) as e:      # ValueError: a NUL byte in the path
        why = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
        raise TextFileError(TextProblem.UNREADABLE, "cannot read %s: %s" % (what, why),
                            path) from e
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise TextFileError(TextProblem.NOT_REGULAR, "%s is not a regular file" % what, path)
        if max_bytes is not None and info.st_size > max_bytes:
            raise TextFileError(TextProblem.TOO_LARGE, "%d bytes: a %s may have at most %d"
                                % (info.st_size, what, max_bytes), path)
        limit = max_bytes + 1 if max_bytes is not None else -1
        with os.fdopen(fd, "rb", closefd=False) as stream:
            data = stream.read(limit)
    except OSError as e:
        raise TextFileError(TextProblem.UNREADABLE, "cannot read %s: %s" % (what, e.strerror or e),
                            path) from e
    finally:
        os.close(fd)
    if max_bytes is not None and len(data) > max_bytes:   # it grew while we read it
        raise TextFileError(TextProblem.TOO_LARGE, "more than the %d bytes a %s may have"
                            % (max_bytes, what), path)
    return data


def read_text(path: str, max_bytes: Optional[int] = None, what: str = "file") -> str:
    """The UTF-8 text of the regular file at path (see read_bytes and decode_utf8)."""
    return decode_utf8(read_bytes(path, max_bytes, what), path)
