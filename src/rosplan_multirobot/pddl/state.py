"""A ground world state: the true facts and the values of the defined numeric fluents."""
from typing import Dict, Iterable, Mapping, Optional, Set, Tuple

# A ground atom or fluent key: ('robot_at', 'robot1', 'wp3'), ('distance', 'wp0', 'wp1').
AtomKey = Tuple[str, ...]


class State:
    __slots__ = ("facts", "fluents")

    def __init__(self, facts: Iterable[AtomKey] = (),
                 fluents: Optional[Mapping[AtomKey, float]] = None) -> None:
        self.facts: Set[AtomKey] = set(facts)
        self.fluents: Dict[AtomKey, float] = dict(fluents or {})

    def copy(self) -> "State":
        return State(self.facts, self.fluents)

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, State) and self.facts == other.facts
                and self.fluents == other.fluents)

    __hash__ = None  # type: ignore[assignment]  # mutable: never a dict key

    def __repr__(self) -> str:
        return "State(%d facts, %d fluents)" % (len(self.facts), len(self.fluents))


def atom_text(atom: Iterable[str]) -> str:
    """'(robot_at robot1 wp3)' for ('robot_at', 'robot1', 'wp3')."""
    return "(%s)" % " ".join(atom)


def number_text(value: float) -> str:
    """Shortest faithful decimal text for a fluent value (repr round-trips floats)."""
    value = float(value)
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)
