"""Warning floods: a node's refusals are logged at most `burst` per period, then one line counts
what was held back; arguments and lines are clipped."""
from rosplan_multirobot.ros.log_limit import ARG_LENGTH, LINE_LENGTH, WarningLimiter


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
