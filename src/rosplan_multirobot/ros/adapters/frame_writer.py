"""Writes prebuilt TCPROS frames (ros/convert/wire.py) to the subscribers of rospy publishers without
ever blocking the writer.

rospy's own publish() serialises the message and then either writes every connection with a
blocking sendall (a subscriber that stops reading stalls the publisher) or, with a queue_size,
hands the bytes to one thread per connection and yields the GIL once per message. A simulator
publishing thousands of messages a second pays more for that hand-over than for the physics.
Here one thread writes every connection with non-blocking sends; a connection whose socket is
full keeps at most max_pending whole frames and drops the oldest beyond them, as a rospy queue
would, and a partly sent frame is always finished first, so a slow subscriber loses messages
but never sees a torn one, and never slows the others.

The publishers must be created with queue_size=None (their connections are then rospy's TCPROS
transports) and must not be published to by anything else: their sockets belong to this writer.
"""
from __future__ import annotations

import collections
import errno
import socket
from typing import Deque, Dict, Optional, Union

Frame = Union[bytes, memoryview]
_WOULD_BLOCK = (errno.EAGAIN, errno.EWOULDBLOCK, errno.EINTR)


class _Outbox:
    __slots__ = ("transport", "queue", "partial")

    def __init__(self, transport) -> None:
        self.transport = transport
        self.queue: Deque[Frame] = collections.deque()
        self.partial: Optional[memoryview] = None     # rest of a frame already started

    @property
    def pending(self) -> bool:
        return self.partial is not None or bool(self.queue)


class FrameWriter:
    """Not thread-safe: one thread (the simulator's publishing thread) owns it."""

    def __init__(self, max_pending: int = 10) -> None:
        if max_pending < 1:
            raise ValueError("max_pending must be >= 1, got %r" % max_pending)
        self.max_pending = max_pending
        self._outboxes: Dict[int, _Outbox] = {}
        self.frames_sent = 0          # frames handed to the kernel whole
        self.frames_dropped = 0       # frames a subscriber lost because it did not read

    @staticmethod
    def subscribed(publisher) -> bool:
        impl = publisher.impl
        return impl is not None and bool(impl.connections)

    def write(self, publisher, frame: Frame) -> None:
        """Send frame to every current subscriber of publisher (queued where a socket is full)."""
        impl = publisher.impl
        if impl is None:
            return
        for transport in impl.connections:     # rospy replaces the list, never mutates it
            box = self._outboxes.get(id(transport))
            if box is None or box.transport is not transport:
                box = self._outboxes[id(transport)] = _Outbox(transport)
            box.queue.append(frame)
            if len(box.queue) > self.max_pending:
                box.queue.popleft()
                self.frames_dropped += 1
            self._send(box)
        impl.message_data_sent += len(frame)

    @property
    def pending(self) -> bool:
        return any(box.pending for box in self._outboxes.values())

    def flush(self) -> None:
        """Retry every connection that has frames waiting; forget closed connections."""
        for key, box in list(self._outboxes.items()):
            if box.transport.done:
                del self._outboxes[key]
            elif box.pending:
                self._send(box)

    def _send(self, box: _Outbox) -> None:
        transport = box.transport
        sock = getattr(transport, "socket", None)
        if transport.done or sock is None:
            box.queue.clear()
            box.partial = None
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
                sent = sock.send(box.partial, socket.MSG_DONTWAIT)
            except OSError as e:
                if e.errno in _WOULD_BLOCK:
                    return
                self._close(box)
                return
            transport.stat_bytes += sent
            box.partial = box.partial[sent:] if sent < len(box.partial) else None

    def _close(self, box: _Outbox) -> None:
        """A broken connection: rospy's cleanup callback removes it from its publisher."""
        box.queue.clear()
        box.partial = None
        try:
            box.transport.close()
        except Exception:       # closing a dead socket must not stop the writer
            pass
