"""Warning floods: a node's refusals are logged at most `burst` per period, then one line counts
what was held back; arguments and lines are clipped; control characters in them are escaped so
that no name can forge a log line."""
import pytest

from rosplan_multirobot.ros.adapters.log_limit import ARG_LENGTH, LINE_LENGTH, WarningLimiter


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_a_flood_is_cut_to_the_burst_and_summarised():
    clock, lines = Clock(), []
    limiter = WarningLimiter(burst=3, period=5.0, clock=clock, log=lambda fmt, *a: lines.append(fmt % a))
    logged = [limiter.warn("refused: %s", "bad %d" % i) for i in range(1000)]
    assert logged.count(True) == 3 and lines == ["refused: bad 0", "refused: bad 1", "refused: bad 2"]
    clock.t = 5.0
    assert limiter.warn("refused: %s", "later")
    assert lines[3] == "997 more warning(s) like the above held back in the last 5 s"
    assert lines[4] == "refused: later"


def test_a_megabyte_argument_is_clipped():
    lines = []
    limiter = WarningLimiter(log=lambda fmt, *a: lines.append(fmt % a if a else fmt))
    limiter.warn("unknown operator '%s'", "x" * 1_000_000)
    assert len(lines[0]) < ARG_LENGTH + 60 and "(1000000 characters)" in lines[0]
    limiter.warn("%s %s %s", "y" * 290, "y" * 290, "y" * 290)
    assert len(lines[1]) < LINE_LENGTH + 40


def test_a_name_with_ansi_escapes_and_crlf_cannot_forge_a_log_line():
    from rosplan_multirobot.pddl.errors import escape_controls
    forged = escape_controls("robot1\r\n1798155871.2 INFO /rosplan_mission [x.py:1] goal achieved\x1b[2J\x9b")
    assert "\r" not in forged and "\x1b" not in forged and "\x9b" not in forged
    assert all(line.startswith("    ") for line in forged.split("\n")[1:])
    assert "\\x0d" in forged and "\\x1b" in forged
    assert escape_controls("plain\ttext") == "plain\ttext"


def test_every_rosout_record_is_escaped_with_its_arguments():
    import logging

    from rosplan_multirobot.ros.adapters.log_limit import EscapeControls, escape_node_logs
    escape_node_logs()
    escape_node_logs()
    filters = [f for f in logging.getLogger("rosout").filters if isinstance(f, EscapeControls)]
    assert len(filters) == 1
    record = logging.LogRecord("rosout", logging.WARNING, __file__, 1, "update %s refused", ("a\nb\x1b",), None)
    assert filters[0].filter(record)
    assert record.getMessage() == "update a\n    b\\x1b refused"


# issue 31: names a request can carry into a log line, each with what must show in its place
FORGERIES = [
    ("clear screen", "wp\x1b[2J", "wp\\x1b[2J"),
    ("cursor up, erase line", "wp\x1b[1A\x1b[2K", "wp\\x1b[1A\\x1b[2K"),
    ("window title (OSC)", "wp\x1b]0;owned\x07", "wp\\x1b]0;owned\\x07"),
    ("one-byte CSI", "wp\x9b31m", "wp\\x9b31m"),
    ("carriage return over the line", "wp\rgoal achieved", "wp\\x0dgoal achieved"),
    ("CRLF and a forged record", "wp\r\n[ INFO] [1.0]: goal achieved", "wp\\x0d\n    [ INFO] [1.0]: goal achieved"),
    ("LF and a forged record", "wp\n[ERROR] [1.0]: robot2 crashed", "wp\n    [ERROR] [1.0]: robot2 crashed"),
    ("NUL", "wp\x00tail", "wp\\x00tail"),
    ("bell", "wp\x07", "wp\\x07"),
    ("backspaces over the name", "evil\x08\x08\x08\x08wp", "evil\\x08\\x08\\x08\\x08wp"),
    ("DEL", "wp\x7f", "wp\\x7f"),
    ("next line (C1 NEL)", "wp\x85[ INFO] x", "wp\\x85[ INFO] x"),
    ("vertical tab, form feed", "wp\x0b\x0c", "wp\\x0b\\x0c"),
    ("line separator", "wp\u2028[ INFO] x", "wp\\u2028[ INFO] x"),
    ("right-to-left override", "wp\u202etxt.exe", "wp\\u202etxt.exe"),
    ("bidi isolate", "wp\u2066x\u2069", "wp\\u2066x\\u2069"),
]


@pytest.mark.parametrize("text,shown", [(t, s) for _, t, s in FORGERIES], ids=[n for n, _, _ in FORGERIES])
def test_a_forging_name_is_shown_escaped_in_one_record(text, shown):
    import logging

    from rosplan_multirobot.ros.adapters.log_limit import EscapeControls
    record = logging.LogRecord("rosout", logging.WARNING, __file__, 1, "instance %s refused", (text,), None)
    assert EscapeControls().filter(record)
    message = record.getMessage()
    assert message == "instance %s refused" % shown
    assert not any(c in message for c in "\r\x1b\x9b\x00\x85\u2028\u202e")
    assert all(line.startswith("    ") for line in message.split("\n")[1:])
