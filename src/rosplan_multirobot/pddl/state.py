"""A ground world state: the true facts and the values of the defined numeric fluents."""


class State:
    __slots__ = ("facts", "fluents")

    def __init__(self, facts=(), fluents=None):
        self.facts = set(facts)
        self.fluents = dict(fluents or {})

    def copy(self):
        return State(self.facts, self.fluents)

    def __eq__(self, other):
        return (isinstance(other, State) and self.facts == other.facts
                and self.fluents == other.fluents)

    __hash__ = None

    def __repr__(self):
        return "State(%d facts, %d fluents)" % (len(self.facts), len(self.fluents))


def atom_text(atom):
    """'(robot_at robot1 wp3)' for ('robot_at', 'robot1', 'wp3')."""
    return "(%s)" % " ".join(atom)


def number_text(value):
    """Shortest faithful decimal text for a fluent value (repr round-trips floats)."""
    value = float(value)
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)
