"""Writes prebuilt TCPROS frames (ros/convert/wire.py) to the subscribers of rospy publishers without
ever blocking the writer.

rospy's own publish() serialises the message and then either writes every connection with a
blocking sendall (a subscriber that stops reading stalls the publisher) or, with a queue_size,
hands the bytes to one thread per connection and yields the GIL once per message. A simulator
publishing thousands of messages a second pays more for that hand-over than for the physics.
Here the simulator's own loop writes every connection with non-blocking sends; a connection
whose socket is full keeps at most max_pending whole frames and drops the oldest beyond them, as
a rospy queue would, and a partly sent frame is always finished first, so a slow subscriber
loses messages but never sees a torn one, and never slows the others.

The publishers must be created with queue_size=None (their connections are then rospy's TCPROS
transports) and must not be published to by anything else: their sockets belong to this writer.
"""
from __future__ import annotations

import collections
import errno
import socket
from typing import Any, Deque, Dict, Optional, Sequence, Set, Union

Frame = Union[bytes, memoryview]
_WOULD_BLOCK = (errno.EAGAIN, errno.EWOULDBLOCK, errno.EINTR)
_DONTWAIT = socket.MSG_DONTWAIT


class _Outbox:
    __slots__ = ("transport", "queue", "partial")

    def __init__(self, transport: Any) -> None:
        self.transport = transport
        self.queue: Deque[Frame] = collections.deque()
        self.partial: Optional[memoryview] = None     # rest of a frame already started

    @property
    def pending(self) -> bool:
        return self.partial is not None or bool(self.queue)


class FrameWriter:
    """Not thread-safe: one thread (the simulator's stepping loop) owns it. A frame may hold
    several messages back to back (ros/adapters/sim_publisher.py gathers them): it is sent, queued and
    dropped whole."""

    def __init__(self, max_pending: int = 10) -> None:
        if max_pending < 1:
            raise ValueError("max_pending must be >= 1, got %r" % max_pending)
        self.max_pending = max_pending
        self._outboxes: Dict[int, _Outbox] = {}
        self.frames_sent = 0          # frames handed to the kernel whole
        self.frames_dropped = 0       # frames a subscriber lost because it did not read
        self.sends = 0                # send calls that handed over data
        self._waiting: Set[int] = set()   # outboxes with frames (or part of one) not yet sent
        self._outboxes_checked = 16       # table size at which closed connections are swept

    @staticmethod
    def subscribed(publisher: Any) -> bool:
        impl = publisher.impl
        return impl is not None and bool(impl.connections)

    def write(self, publisher: Any, frame: Frame) -> None:
        """Send frame to every current subscriber of publisher (queued where a socket is full)."""
        impl = publisher.impl
        if impl is None:
            return
        waiting = self._waiting
        for transport in impl.connections:     # rospy replaces the list, never mutates it
            key = id(transport)
            if key in waiting:
                box = self._outbox(key, transport)
                box.queue.append(frame)
                if len(box.queue) > self.max_pending:
                    box.queue.popleft()
                    self.frames_dropped += 1
                self._send(key, box)
                continue
            # the common case, nothing queued: one send, no queue (nor a look at the outbox)
            sock = transport.socket
            if sock is None or transport.done:
                continue
            try:
                sent = sock.send(frame, _DONTWAIT)
            except OSError as e:
                if e.errno not in _WOULD_BLOCK:
                    self._close(self._outbox(key, transport))
                    continue
                sent = 0
            self.sends += 1
            transport.stat_bytes += sent
            transport.stat_num_msg += 1
            self.frames_sent += 1
            if sent < len(frame):
                self._outbox(key, transport).partial = memoryview(frame)[sent:]
                waiting.add(key)
        impl.message_data_sent += len(frame)

    def write_each(self, publishers: Sequence[Any], frames: Sequence[Frame]) -> None:
        """frames[i] to the subscribers of publishers[i], for every publisher subscribed."""
        write = self.write
        for publisher, frame in zip(publishers, frames, strict=True):
            impl = publisher.impl
            if impl is not None and impl.connections:
                write(publisher, frame)

    def _outbox(self, key: int, transport: Any) -> _Outbox:
        """transport's outbox (a new one where a closed connection's id is reused)."""
        box = self._outboxes.get(key)
        if box is None or box.transport is not transport:
            box = self._outboxes[key] = _Outbox(transport)
        return box

    @property
    def pending(self) -> bool:
        return bool(self._waiting)

    def flush(self) -> None:
        """Retry every connection that has frames waiting; forget closed connections."""
        for key in list(self._waiting):
            self._send(key, self._outboxes[key])
        if len(self._outboxes) > self._outboxes_checked:
            # connections come and go rarely: sweep the closed ones once the table has grown
            for key, box in list(self._outboxes.items()):
                if box.transport.done:
                    del self._outboxes[key]
                    self._waiting.discard(key)
            self._outboxes_checked = 2 * max(len(self._outboxes), 16)

    def _send(self, key: int, box: _Outbox) -> None:
        transport = box.transport
        sock = getattr(transport, "socket", None)
        if transport.done or sock is None:
            box.queue.clear()
            box.partial = None
            self._waiting.discard(key)
            return
        while box.pending:
            if box.partial is None:
                if len(box.queue) > 1:
                    # one system call for every whole frame waiting
                    frames = list(box.queue)
                    box.queue.clear()
                    box.partial = memoryview(b"".join(frames))
                    whole = len(frames)
                else:
                    box.partial = memoryview(box.queue.popleft())
                    whole = 1
                transport.stat_num_msg += whole
                self.frames_sent += whole
            try:
                sent = sock.send(box.partial, _DONTWAIT)
            except OSError as e:
                if e.errno in _WOULD_BLOCK:
                    self._waiting.add(key)
                    return
                self._close(box)
                self._waiting.discard(key)
                return
            self.sends += 1
            transport.stat_bytes += sent
            box.partial = box.partial[sent:] if sent < len(box.partial) else None
        self._waiting.discard(key)

    def _close(self, box: _Outbox) -> None:
        """A broken connection: rospy's cleanup callback removes it from its publisher."""
        box.queue.clear()
        box.partial = None
        try:
            box.transport.close()
        except Exception:       # closing a dead socket must not stop the writer
            pass
