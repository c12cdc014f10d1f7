"""The one error type for bad PDDL input: it names the file, line and column."""


class PddlError(ValueError):
    def __init__(self, message, file="<string>", line=0, column=0):
        self.file = file
        self.line = line
        self.column = column
        self.message = message
        super().__init__("%s:%d:%d: %s" % (file, line, column, message))


def did_you_mean(name, candidates):
    """' (did you mean 'x'?)' for the closest known name, or '' when nothing is close."""
    import difflib
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return " (did you mean '%s'?)" % close[0] if close else ""
