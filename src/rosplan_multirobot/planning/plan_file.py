"""Reading a plan file a parsing request names: refused with a PlanReadError before anything
could block or blow up (a NUL byte in the path, a FIFO, a device or a directory, a file over the
size limit), so that the parser's service answers every request in bounded time."""
import os
import stat

from rosplan_multirobot.textfile import TextFileError, read_text, shown_path

from .readers import PlanReadError


def read_plan_file(path: str, max_bytes: int, limit_name: str = "the limit of") -> str:
    """The UTF-8 text of the regular file at path, at most max_bytes long; PlanReadError naming
    the file and why otherwise (limit_name: how the size limit is named, e.g. a parameter)."""
    if "\0" in path:
        raise PlanReadError("plan path %s holds a NUL byte" % shown_path(path))
    try:
        # stat before open: opening a FIFO waits for a writer, opening a device may act on it
        info = os.stat(path)
    except OSError as e:
        raise PlanReadError("cannot read %s: %s" % (shown_path(path), e.strerror or e)) from e
    if not stat.S_ISREG(info.st_mode):
        kind = "a directory" if stat.S_ISDIR(info.st_mode) else (
            "a FIFO" if stat.S_ISFIFO(info.st_mode) else "not a regular file")
        raise PlanReadError("plan path %s is %s: only regular files are read" % (shown_path(path), kind))
    if info.st_size > max_bytes:
        raise PlanReadError("%s has %d bytes, more than %s %d"
                            % (shown_path(path), info.st_size, limit_name, max_bytes))
    try:
        # read_text opens with O_NONBLOCK and checks the open file again (it may have been
        # swapped for a FIFO since the stat)
        return read_text(path, max_bytes, "plan file")
    except TextFileError as e:
        raise PlanReadError(str(e)) from e
