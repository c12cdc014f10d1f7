"""ros/adapters/latched_replay.py: a late subscriber to a latched action_dispatch ignores the replayed last
dispatch once, and nothing else (messages of unlatched connections, later messages, connections
made after the first second)."""
from rosplan_multirobot.ros.adapters.latched_replay import MAX_CONNECTIONS, LatchedReplayFilter


class Message:
    def __init__(self, header):
        self._connection_header = header


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_the_first_message_of_a_latched_connection_right_after_subscribing_is_the_replay():
    clock = Clock()
    replays = LatchedReplayFilter(window=1.0, clock=clock)
    connection = {"latching": "1", "callerid": "/rosplan_plan_dispatcher"}
    clock.now += 0.2
    assert replays.is_replay(Message(connection))
    # the next dispatches on the same connection are new ones
    assert not replays.is_replay(Message(connection))
    assert not replays.is_replay(Message(connection))


def test_an_unlatched_connection_is_never_filtered():
    clock = Clock()
    replays = LatchedReplayFilter(clock=clock)
    assert not replays.is_replay(Message({"latching": "0"}))
    assert not replays.is_replay(Message({}))
    assert not replays.is_replay(object())        # no header at all (a test's own message)


def test_a_latched_connection_made_later_delivers_its_first_message():
    # a dispatcher started after the interface has nothing latched yet: its first message is new
    clock = Clock()
    replays = LatchedReplayFilter(window=1.0, clock=clock)
    clock.now += 5.0
    assert not replays.is_replay(Message({"latching": "1"}))


def test_each_connection_has_its_own_first_message():
    clock = Clock()
    replays = LatchedReplayFilter(window=1.0, clock=clock)
    first, second = {"latching": "1"}, {"latching": "1"}    # equal contents, two connections
    assert replays.is_replay(Message(first))
    assert replays.is_replay(Message(second))
    assert not replays.is_replay(Message(first))


def test_the_connections_remembered_are_bounded():
    clock = Clock()
    replays = LatchedReplayFilter(window=1.0, clock=clock)
    headers = [{"latching": "1"} for _ in range(MAX_CONNECTIONS + 10)]
    for h in headers:
        replays.is_replay(Message(h))
    assert len(replays._seen) == MAX_CONNECTIONS
