"""A fixed transport delay for datagrams: each one is sent ``delay_s`` after it was queued."""

from __future__ import annotations

import socket
import threading
import time
from collections import deque


class DelayedSender:
    """Sends ``(payload, target)`` pairs on ``sock`` from a thread, each ``delay_s`` after :meth:`put`."""

    def __init__(self, sock: socket.socket, delay_s: float) -> None:
        self.sock, self.delay_s = sock, delay_s
        self._queue: deque[tuple[float, bytes, tuple[str, int]]] = deque()
        self._cond = threading.Condition()
        self._stop = False
        self._thread = threading.Thread(target=self._run, name="mocap-delay", daemon=True)
        self._thread.start()

    def put(self, payload: bytes, target: tuple[str, int]) -> None:
        """Queue one datagram (never blocks)."""
        with self._cond:
            self._queue.append((time.monotonic() + self.delay_s, payload, target))
            self._cond.notify()

    def close(self) -> None:
        """Stop the thread; datagrams still queued are dropped."""
        with self._cond:
            self._stop = True
            self._cond.notify()
        self._thread.join(timeout=1.0)

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._stop or bool(self._queue))
                if self._stop:
                    return
                due, payload, target = self._queue[0]
                if due > time.monotonic():
                    self._cond.wait(due - time.monotonic())
                    continue
                self._queue.popleft()
            try:
                self.sock.sendto(payload, target)
            except OSError:  # nobody listening (ICMP) or socket closed: a lost datagram
                continue
