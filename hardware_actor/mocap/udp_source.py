"""Receive mocap datagrams on a UDP socket in a thread; keep the newest valid frame and count the rest.

A frame is accepted when it is newer than the last accepted one and its clock offset (capture stamp less
arrival, both in rig seconds: arrivals are stamped on the source's clock) is within ``jump_s`` of that
frame's, so a single future-stamped (or far-late) datagram is dropped (``clock_jump``) instead of locking
out every later one. A stream whose clock really stepped (the Vicon's clock set, forward or back) is
re-synced once ``resync_frames`` consecutive frames agree among themselves (``resyncs``); until then the
newest accepted frame ages and the safety layer trips on stale mocap, so nothing unverified is flown on.
"""

from __future__ import annotations

import socket
import threading
import time
from collections import Counter
from dataclasses import dataclass

from hardware_actor.clock import REAL_TIME, Clock
from hardware_actor.mocap.wire import MAX_DATAGRAM_BYTES, MocapFrame, MocapFrameError, decode


@dataclass(frozen=True)
class Received:
    """A valid frame and the rig time (s, on the source's clock) at which it arrived."""

    frame: MocapFrame
    received_at: float


class UdpMocapSource:
    """The actor's mocap input: binds ``host:port`` (port 0 picks a free one, see ``address``).

    Datagrams that are too large, undecodable, off-schema, non-finite, not newer than the last accepted
    stamp or off its clock are dropped and counted in ``dropped`` by reason; the thread never dies on bad
    input. Arrivals are stamped on ``clock``, the rig clock the stamps run on (:mod:`hardware_actor.clock`).
    """

    def __init__(
        self, host: str = "127.0.0.1", port: int = 0, *, clock: Clock = REAL_TIME, jump_s: float = 0.1,
        resync_frames: int = 3,
    ) -> None:  # fmt: skip
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind((host, port))
        self._sock.settimeout(0.05)
        self.address: tuple[str, int] = self._sock.getsockname()
        self.clock, self.jump_s, self.resync_frames = clock, jump_s, resync_frames
        self.accepted = 0
        self.resyncs = 0
        self.dropped: Counter[str] = Counter()
        self._latest: Received | None = None
        self._offset = 0.0  # stamp - arrival (rig s) of the last accepted frame
        self._candidates: list[tuple[float, float]] = []  # (stamp, offset) of a stream that may have stepped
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
            self._accept(data, self.clock.now())

    def _accept(self, data: bytes, now: float) -> None:
        try:
            frame = decode(data)
        except MocapFrameError as exc:
            self.dropped[exc.reason] += 1
            return
        offset = frame.stamp - now
        with self._cond:
            latest = self._latest
            if latest is None or (
                frame.stamp > latest.frame.stamp and abs(offset - self._offset) <= self.jump_s
            ):
                self._take(frame, now, offset)
            elif self._consistent(frame.stamp, offset):
                self.resyncs += 1
                self._take(frame, now, offset)
            else:
                self.dropped["not_monotonic" if frame.stamp <= latest.frame.stamp else "clock_jump"] += 1

    def _consistent(self, stamp: float, offset: float) -> bool:
        """Add a rejected frame to the candidate stream; True once ``resync_frames`` agree (in order, on one
        clock offset)."""
        last = self._candidates[-1] if self._candidates else None
        if last is not None and stamp > last[0] and abs(offset - last[1]) <= self.jump_s:
            self._candidates.append((stamp, offset))
        else:
            self._candidates = [(stamp, offset)]
        return len(self._candidates) >= self.resync_frames

    def _take(self, frame: MocapFrame, now: float, offset: float) -> None:
        self._latest, self._offset = Received(frame, now), offset
        self._candidates.clear()
        self.accepted += 1
        self._cond.notify_all()
