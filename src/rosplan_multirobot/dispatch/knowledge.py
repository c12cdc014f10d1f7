"""What the dispatcher knows about the world: a view it can ask whether conditions hold.

The same dispatcher core runs against the ROS knowledge base (ros/dispatcher.py fetches the state
through the KB services) and against an offline State (the simulator), so both implement this.
"""


class KnowledgeUnavailable(RuntimeError):
    """The knowledge cannot be read now (the knowledge base does not answer)."""


class KnowledgeView:
    """Interface: `state()` returns the current State (or raises KnowledgeUnavailable);
    `holds(action, when)` evaluates conditions."""

    def state(self):
        raise NotImplementedError

    def holds(self, action, when):
        return action.holds(when, self.state())

    def unsatisfied(self, action, when):
        return action.unsatisfied(when, self.state())


class StateKnowledge(KnowledgeView):
    """A knowledge view over a State object that someone else (the simulator's executor) updates."""

    def __init__(self, state):
        self._state = state

    def state(self):
        return self._state


def start_conditions_hold(action, state):
    """At-start and over-all conditions, as ROSPlan checks them before starting an action.

    Over-all conditions must hold from the instant after the start, so an action whose over-all
    condition is still false (sim1's goto through a door that is still opening) may not start.
    """
    return action.holds("at_start", state) and action.holds("over_all", state)


def start_conditions_unsatisfied(action, state):
    """The false at-start and over-all conditions, each once (a domain may state one in both)."""
    missing = action.unsatisfied("at_start", state) + action.unsatisfied("over_all", state)
    return list(dict.fromkeys(missing))
