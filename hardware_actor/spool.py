"""Append-only on-disk spool of real transition batches, and the thread that sends and re-sends them.

Layout of a spool folder: ``transitions.spool`` holds records ``magic "TSP1" | len u32 | crc32 u32 |
msgpack payload``; ``acks.log`` holds one acknowledged sequence number per line. A record is written and
fsynced before it is offered to the sink, and acknowledged only after ``send`` returned, so delivery is
at-least-once; the record ``key`` (``actor_id:seq``) lets the sink drop the rare duplicate (a crash
between the sink storing a batch and the ack reaching disk).
"""

from __future__ import annotations

import logging
import os
import struct
import threading
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, fields
from pathlib import Path

import msgpack
import numpy as np

from learner.batch import TransitionBatch

log = logging.getLogger(__name__)
MAGIC = b"TSP1"
RECORD = struct.Struct("<4sII")


@dataclass(frozen=True)
class SpoolRecord:
    """One spooled batch and its idempotency key."""

    seq: int
    key: str
    batch: TransitionBatch


def _pack(seq: int, batch: TransitionBatch) -> bytes:
    arrays = {
        f.name: {"dtype": v.dtype.str, "shape": list(v.shape), "data": np.ascontiguousarray(v).tobytes()}
        for f in fields(batch)
        if isinstance(v := getattr(batch, f.name), np.ndarray)
    }
    meta = {"seq": seq, "source": batch.source, "actor_id": batch.actor_id}
    return msgpack.packb({**meta, "arrays": arrays}, use_bin_type=True)


def _unpack(payload: bytes) -> tuple[int, TransitionBatch]:
    msg = msgpack.unpackb(payload, raw=False)
    arrays = {
        k: np.frombuffer(a["data"], np.dtype(a["dtype"])).reshape(a["shape"]).copy()
        for k, a in msg["arrays"].items()
    }
    return msg["seq"], TransitionBatch(source=msg["source"], actor_id=msg["actor_id"], **arrays)


class TransitionSpool:
    """The spool in ``folder``; reopening it after a crash recovers every complete record and the acks.

    A torn last record (power cut mid-write) is cut off on open and reported in ``recovered_torn_bytes``.
    Thread-safe: the control loop appends while the sender reads and acknowledges.
    """

    def __init__(self, folder: Path, actor_id: str) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.actor_id = actor_id
        self._path, self._ack_path = folder / "transitions.spool", folder / "acks.log"
        self._lock = threading.Lock()
        self._offsets: dict[int, int] = {}
        self.recovered_torn_bytes = self._scan()
        self._acked = self._read_acks()
        self._file = open(self._path, "ab")
        self._acks = open(self._ack_path, "a")
        self._next = max(self._offsets, default=-1) + 1

    def append(self, batch: TransitionBatch) -> int:
        """Write ``batch`` durably (fsync) and return its sequence number."""
        with self._lock:
            seq = self._next
            payload = _pack(seq, batch)
            offset = self._file.tell()
            self._file.write(RECORD.pack(MAGIC, len(payload), zlib.crc32(payload)) + payload)
            self._file.flush()
            os.fsync(self._file.fileno())
            self._offsets[seq] = offset
            self._next += 1
            return seq

    def pending(self) -> list[int]:
        """Sequence numbers written but not yet acknowledged, oldest first."""
        with self._lock:
            return sorted(set(self._offsets) - self._acked)

    def read(self, seq: int) -> SpoolRecord:
        """The record ``seq`` as stored on disk."""
        with self._lock, open(self._path, "rb") as f:
            f.seek(self._offsets[seq])
            _, size, _ = RECORD.unpack(f.read(RECORD.size))
            stored_seq, batch = _unpack(f.read(size))
        return SpoolRecord(stored_seq, f"{batch.actor_id}:{stored_seq}", batch)

    def records(self) -> Iterator[SpoolRecord]:
        """Every record on disk, acknowledged or not, oldest first."""
        with self._lock:
            seqs = sorted(self._offsets)
        for seq in seqs:
            yield self.read(seq)

    def ack(self, seq: int) -> None:
        """Mark ``seq`` delivered (durably)."""
        with self._lock:
            self._acks.write(f"{seq}\n")
            self._acks.flush()
            os.fsync(self._acks.fileno())
            self._acked.add(seq)

    def close(self) -> None:
        """Close the files (everything is already on disk)."""
        with self._lock:
            self._file.close()
            self._acks.close()

    def _scan(self) -> int:
        if not self._path.exists():
            return 0
        data = self._path.read_bytes()
        pos = 0
        while pos + RECORD.size <= len(data):
            magic, size, crc = RECORD.unpack_from(data, pos)
            payload = data[pos + RECORD.size : pos + RECORD.size + size]
            if magic != MAGIC or len(payload) != size or zlib.crc32(payload) != crc:
                break
            self._offsets[_unpack(payload)[0]] = pos
            pos += RECORD.size + size
        if pos < len(data):
            log.warning("spool %s: cutting %d torn bytes at offset %d", self._path, len(data) - pos, pos)
            with open(self._path, "r+b") as f:
                f.truncate(pos)
        return len(data) - pos

    def _read_acks(self) -> set[int]:
        if not self._ack_path.exists():
            return set()
        lines = self._ack_path.read_text().split("\n")
        return {int(x) for x in lines if x.strip().isdigit()}  # a torn last line is ignored


Send = Callable[[SpoolRecord], None]


class SpoolSender:
    """Background thread that sends pending records in order with ``send`` and acknowledges them.

    ``send`` may raise or time out (it must bound its own wait); a failure is counted and retried after
    ``retry_s``, so an outage only delays delivery. The control loop only calls :meth:`notify`.
    """

    def __init__(self, spool: TransitionSpool, send: Send, retry_s: float = 0.5) -> None:
        self.spool, self.send, self.retry_s = spool, send, retry_s
        self.sent = 0
        self.failures = 0
        self._wake = threading.Condition()
        self._stop = False
        self._thread = threading.Thread(target=self._run, name="spool-sender", daemon=True)
        self._thread.start()

    def notify(self) -> None:
        """Tell the sender new records are on disk (never blocks)."""
        with self._wake:
            self._wake.notify()

    def drain(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for every record to be acknowledged; True if none is pending."""
        with self._wake:
            self._wake.notify()
            return self._wake.wait_for(lambda: not self.spool.pending(), timeout)

    def close(self, timeout: float = 2.0) -> None:
        """Stop the thread (pending records stay on disk for the next run)."""
        with self._wake:
            self._stop = True
            self._wake.notify_all()
        self._thread.join(timeout)

    def _run(self) -> None:
        while True:
            with self._wake:
                self._wake.wait_for(lambda: self._stop or bool(self.spool.pending()), timeout=self.retry_s)
                if self._stop:
                    return
            for seq in self.spool.pending():
                if not self._deliver(seq):
                    with self._wake:
                        self._wake.wait_for(lambda: self._stop, timeout=self.retry_s)
                    break

    def _deliver(self, seq: int) -> bool:
        try:
            self.send(self.spool.read(seq))
        except Exception as exc:  # any sink failure is an outage: keep the record, retry later
            self.failures += 1
            log.warning("spool send of %d failed (%s: %s); will retry", seq, type(exc).__name__, exc)
            return False
        self.spool.ack(seq)
        self.sent += 1
        with self._wake:
            self._wake.notify_all()
        return True
