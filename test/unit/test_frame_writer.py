"""FrameWriter: a subscriber that stops reading loses its oldest whole frames and never blocks the
writer or the other subscribers; a broken connection is closed."""
import socket
import struct

import pytest

from rosplan_multirobot.ros.adapters.frame_writer import FrameWriter


class FakeTransport:
    """The parts of rospy's TCPROSTransport the writer uses."""

    def __init__(self, sock):
        self.socket = sock
        self.done = False
        self.stat_bytes = 0
        self.stat_num_msg = 0
        self.closed = False

    def close(self):
        self.closed = self.done = True
        self.socket.close()


class FakeImpl:
    def __init__(self, connections):
        self.connections = connections
        self.message_data_sent = 0


class FakePublisher:
    def __init__(self, connections):
        self.impl = FakeImpl(connections)


def frame(k, size=1000):
    body = struct.pack("<I", k) + bytes(size - 4)
    return struct.pack("<I", len(body)) + body


def read_frames(sock):
    sock.setblocking(False)
    data = b""
    while True:
        try:
            chunk = sock.recv(1 << 20)
        except BlockingIOError:
            break
        if not chunk:
            break
        data += chunk
    ks, i = [], 0
    while i < len(data):
        (length,) = struct.unpack("<I", data[i:i + 4])
        assert i + 4 + length <= len(data), "torn frame"
        ks.append(struct.unpack("<I", data[i + 4:i + 8])[0])
        i += 4 + length
    return ks


@pytest.fixture
def pair():
    a, b = socket.socketpair()
    a.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)
    b.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    yield a, b
    a.close()
    b.close()


def test_a_reader_that_keeps_up_gets_every_frame(pair):
    a, b = pair
    pub, writer = FakePublisher([FakeTransport(a)]), FrameWriter(max_pending=10)
    got = []
    for k in range(200):
        writer.write(pub, frame(k, 100))
        got += read_frames(b)
    writer.flush()
    got += read_frames(b)
    assert got == list(range(200))
    assert writer.frames_dropped == 0
    assert pub.impl.connections[0].stat_num_msg == 200


def test_a_reader_that_stops_loses_the_oldest_whole_frames_and_never_blocks(pair):
    a, b = pair
    quiet_a, quiet_b = socket.socketpair()
    stalled, reading = FakeTransport(a), FakeTransport(quiet_a)
    pub, writer = FakePublisher([stalled, reading]), FrameWriter(max_pending=5)
    got_reading = []
    for k in range(300):               # about 300 kB: far more than the socket buffers hold
        writer.write(pub, frame(k))
        got_reading += read_frames(quiet_b)
    assert writer.pending
    assert writer.frames_dropped > 0
    got_reading += read_frames(quiet_b)
    assert got_reading == list(range(300))      # the other subscriber lost nothing
    for _ in range(50):                # the stalled reader catches up
        got = read_frames(b)
        writer.flush()
        if not writer.pending:
            break
    got += read_frames(b)
    stalled_got = got
    # whatever arrived is whole frames in order, and it ends with the newest ones
    assert stalled_got == sorted(stalled_got)
    assert stalled_got[-5:] == list(range(295, 300))
    assert len(stalled_got) + writer.frames_dropped == 300
    quiet_a.close()
    quiet_b.close()


def test_a_broken_connection_is_closed(pair):
    a, b = pair
    transport = FakeTransport(a)
    pub, writer = FakePublisher([transport]), FrameWriter()
    b.close()
    for k in range(5):
        writer.write(pub, frame(k))
    assert transport.closed
    writer.flush()
    assert not writer.pending


def test_max_pending_must_be_positive():
    with pytest.raises(ValueError):
        FrameWriter(max_pending=0)

