"""Receive mocap datagrams on a UDP socket in a thread; keep the newest valid frame and count the rest."""

from __future__ import annotations

import socket
import threading
import time
from collections import Counter
from dataclasses import dataclass

from hardware_actor.mocap.wire import MAX_DATAGRAM_BYTES, MocapFrame, MocapFrameError, decode


@dataclass(frozen=True)
class Received:
    """A valid frame and the local ``time.monotonic()`` at which it arrived."""

    frame: MocapFrame
    received_at: float

    def age(self, now: float | None = None) -> float:
        """Seconds since arrival (against ``now`` or the current monotonic clock)."""
        return (time.monotonic() if now is None else now) - self.received_at


class UdpMocapSource:
    """The actor's mocap input: binds ``host:port`` (port 0 picks a free one, see ``address``).

    Datagrams that are too large, undecodable, off-schema, non-finite or not newer than the last accepted
    stamp are dropped and counted in ``dropped`` by reason; the thread never dies on bad input.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind((host, port))
        self._sock.settimeout(0.05)
        self.address: tuple[str, int] = self._sock.getsockname()
        self.accepted = 0
        self.dropped: Counter[str] = Counter()
        self._latest: Received | None = None
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="mocap-udp", daemon=True)
        self._thread.start()

    def latest(self) -> Received | None:
        """The newest valid frame, or None before the first."""
        with self._cond:
            return self._latest

    def wait_for(self, min_seq: int, timeout: float) -> Received | None:
        """Block until a frame with ``seq >= min_seq`` arrived (then return it) or ``timeout`` passes."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._latest is None or self._latest.frame.seq < min_seq:
                left = deadline - time.monotonic()
                if left <= 0 or not self._cond.wait(left):
                    return None
            return self._latest

    def close(self) -> None:
        """Stop the receiver thread and close the socket."""
        self._stop.set()
        self._thread.join(timeout=1.0)
        self._sock.close()

    def __enter__(self) -> UdpMocapSource:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                data = self._sock.recv(MAX_DATAGRAM_BYTES + 1)
            except TimeoutError:
                continue
            except OSError:
                return
            self._accept(data, time.monotonic())

    def _accept(self, data: bytes, now: float) -> None:
        try:
            frame = decode(data)
        except MocapFrameError as exc:
            self.dropped[exc.reason] += 1
            return
        with self._cond:
            if self._latest is not None and frame.stamp <= self._latest.frame.stamp:
                self.dropped["not_monotonic"] += 1
                return
            self._latest = Received(frame, now)
            self.accepted += 1
            self._cond.notify_all()
