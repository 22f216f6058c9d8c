"""Append-only on-disk spool of real transition batches, and the thread that sends and re-sends them.

A spool folder holds ``transitions.spool`` (:mod:`learner.records` records with meta ``seq`` and
``epoch``), ``spool.json`` (``{"epoch", "next_seq"}``, replaced atomically and fsynced before a seq is
used, so a seq is never reused even if the records file is cut or deleted) and ``acks.log`` (one
acknowledged record key per line). A record's key is ``actor_id:epoch:seq``; the epoch (8 random hex
chars) is drawn when ``spool.json`` is created, so the records of a wiped folder cannot collide with keys a
replay already holds. Records and plain-number ack lines of earlier versions (no epoch) keep their key
``actor_id:seq``.

A record is written and fsynced before it is offered to the sink, and acknowledged only after ``send``
returned, so delivery is at-least-once; the key lets the sink drop the rare duplicate (a crash between
the sink storing a batch and the ack reaching disk).
"""

from __future__ import annotations

import json
import logging
import os
import secrets
import threading
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from learner import records
from learner.batch import TransitionBatch

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SpoolRecord:
    """One spooled batch and its idempotency key."""

    seq: int
    key: str
    batch: TransitionBatch


@dataclass(frozen=True)
class _Entry:
    offset: int
    size: int
    key: str
    legacy: bool  # written before epochs: acknowledged by a plain-number line too


def _is_epoch(epoch: object) -> bool:
    return isinstance(epoch, str) and bool(epoch) and ":" not in epoch


def _key(batch: TransitionBatch, meta: Mapping[str, Any]) -> tuple[int, str, bool]:
    """``(seq, key, legacy)`` of a spool record; ``ValueError`` if ``meta`` is not a spool record's."""
    seq, epoch = meta.get("seq"), meta.get("epoch")
    if type(seq) is not int or seq < 0:
        raise ValueError(f"not a spool record: seq {seq!r}")
    if epoch is None:
        return seq, f"{batch.actor_id}:{seq}", True
    if not _is_epoch(epoch):
        raise ValueError(f"not a spool record: epoch {epoch!r}")
    return seq, f"{batch.actor_id}:{epoch}:{seq}", False


class TransitionSpool:
    """The spool in ``folder``; reopening it after a crash recovers every intact record and the acks.

    A damaged record amid intact ones is skipped, left in place and counted (``corrupt_records``,
    ``corrupt_bytes``); damage that runs to the end of the file (a power cut mid-write) is cut off and
    reported in ``recovered_torn_bytes``; a torn last ack line is cut off too. ``spool.json`` is first
    written by the first append, so opening a spool only to read it draws no epoch. Thread-safe: the
    control loop appends while the sender reads and acknowledges.
    """

    def __init__(self, folder: Path, actor_id: str) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.actor_id = actor_id
        self._path, self._ack_path = folder / "transitions.spool", folder / "acks.log"
        self._state_path = folder / "spool.json"
        self._lock = threading.Lock()
        self._entries: dict[int, _Entry] = {}  # every intact record by seq, in file (= append) order
        self.corrupt_records = self.corrupt_bytes = self.recovered_torn_bytes = 0
        self._scan()
        acked_keys, acked_plain = self._read_acks()
        self._pending = {
            seq: None
            for seq, e in self._entries.items()
            if e.key not in acked_keys and not (e.legacy and seq in acked_plain)
        }
        self._epoch, next_seq = self._read_state()
        self._next = max(next_seq, max(self._entries, default=-1) + 1)
        self._file = open(self._path, "ab")
        self._acks = open(self._ack_path, "a")

    def damage(self) -> str | None:
        """What opening the spool found damaged (skipped records, a cut torn tail), or None."""
        found = []
        if self.corrupt_records:
            found.append(f"{self.corrupt_records} damaged records skipped ({self.corrupt_bytes} bytes)")
        if self.recovered_torn_bytes:
            found.append(f"a torn tail of {self.recovered_torn_bytes} bytes cut")
        return f"spool {self._path.parent}: {', '.join(found)}; every intact record kept" if found else None

    def append(self, batch: TransitionBatch) -> int:
        """Write ``batch`` durably (fsync) and return its sequence number."""
        with self._lock:
            seq = self._next
            if self._epoch is None:
                self._epoch = secrets.token_hex(4)
            self._write_state(seq + 1)
            meta = {"seq": seq, "epoch": self._epoch}
            data, (_, key, _) = records.encode(batch, meta), _key(batch, meta)
            offset = self._file.tell()
            self._file.write(data)
            self._file.flush()
            os.fsync(self._file.fileno())
            self._entries[seq] = _Entry(offset, len(data), key, legacy=False)
            self._pending[seq] = None
            self._next += 1
            return seq

    def pending(self) -> list[int]:
        """Sequence numbers written but not yet acknowledged, oldest first."""
        with self._lock:
            return list(self._pending)

    def read(self, seq: int) -> SpoolRecord:
        """The record ``seq`` as stored on disk (``ValueError`` if it was damaged since the spool opened)."""
        with self._lock:
            entry = self._entries[seq]
        with open(self._path, "rb") as f:
            f.seek(entry.offset)
            record = records.read_record(f.read(entry.size))
        return SpoolRecord(seq, entry.key, record.batch)

    def records(self) -> Iterator[SpoolRecord]:
        """Every intact record on disk, acknowledged or not, oldest first."""
        with self._lock:
            seqs = list(self._entries)
        for seq in seqs:
            yield self.read(seq)

    def ack(self, seq: int) -> None:
        """Mark ``seq`` delivered (durably)."""
        with self._lock:
            self._acks.write(f"{self._entries[seq].key}\n")
            self._acks.flush()
            os.fsync(self._acks.fileno())
            self._pending.pop(seq, None)

    def close(self) -> None:
        """Close the files (everything is already on disk)."""
        with self._lock:
            self._file.close()
            self._acks.close()

    def _scan(self) -> None:
        if not self._path.exists():
            return
        for item in records.scan(self._path.read_bytes()):
            if isinstance(item, records.Damage):
                self._damaged(item.offset, item.size, item.reason, tail=item.tail)
                continue
            try:
                seq, key, legacy = _key(item.batch, item.meta)
            except ValueError as e:
                self._damaged(item.offset, item.size, str(e), tail=False)
                continue
            self._entries[seq] = _Entry(item.offset, item.size, key, legacy)

    def _damaged(self, offset: int, size: int, why: str, *, tail: bool) -> None:
        if tail:
            log.warning("spool %s: cutting %d torn bytes at offset %d (%s)", self._path, size, offset, why)
            os.truncate(self._path, offset)
            self.recovered_torn_bytes = size
        else:
            log.warning("spool %s: skipping %d bad bytes at offset %d (%s)", self._path, size, offset, why)
            self.corrupt_records += 1
            self.corrupt_bytes += size

    def _read_acks(self) -> tuple[set[str], set[int]]:
        """Acknowledged keys, and the plain seqs of the ack lines of earlier versions."""
        if not self._ack_path.exists():
            return set(), set()
        data = self._ack_path.read_bytes()
        complete, _, torn = data.rpartition(b"\n")
        if torn:  # a crash mid-write: that record counts as unacknowledged (resent, dropped by the replay)
            log.warning("spool %s: cutting a torn last ack line (%d bytes)", self._ack_path, len(torn))
            os.truncate(self._ack_path, len(data) - len(torn))
        lines = [x.strip() for x in complete.decode(errors="replace").split("\n") if x.strip()]
        return {x for x in lines if not x.isdigit()}, {int(x) for x in lines if x.isdigit()}

    def _read_state(self) -> tuple[str | None, int]:
        """``(epoch, next_seq)`` from ``spool.json``; none there (or unreadable): no epoch yet, a new one
        is drawn at the first append."""
        try:
            state = json.loads(self._state_path.read_text())
            epoch, next_seq = state["epoch"], state["next_seq"]
            if not _is_epoch(epoch) or type(next_seq) is not int:
                raise ValueError(f"bad contents {state!r}")
        except FileNotFoundError:
            return None, 0
        except (OSError, ValueError, KeyError, TypeError) as e:
            log.warning("spool %s unreadable (%s): a new epoch will be drawn", self._state_path, e)
            return None, 0
        return epoch, next_seq

    def _write_state(self, next_seq: int) -> None:
        tmp = self._state_path.with_suffix(".json.tmp")
        with open(tmp, "w") as f:
            json.dump({"epoch": self._epoch, "next_seq": next_seq}, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self._state_path)
        folder = os.open(self._state_path.parent, os.O_RDONLY)
        try:
            os.fsync(folder)
        finally:
            os.close(folder)


Send = Callable[[SpoolRecord], object]
"""Delivers one record (raises or times out on failure); what it returns is ignored."""


class SpoolSender:
    """Background thread that sends pending records in order with ``send`` and acknowledges them.

    ``send`` may raise or time out (it must bound its own wait); a failure is counted and retried after
    ``retry_s``, so an outage only delays delivery. The control loop only calls :meth:`notify`.
    """

    def __init__(self, spool: TransitionSpool, send: Send, retry_s: float = 0.5) -> None:
        self.spool, self.send, self.retry_s = spool, send, retry_s
        self.sent = 0
        self.failures = 0
        self.failing = False  # inside an outage (logged once)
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
            if not self.failing:
                log.warning("spool send of %d failed (%s: %s); retrying", seq, type(exc).__name__, exc)
            self.failures, self.failing = self.failures + 1, True
            return False
        if self.failing:
            log.warning("spool delivery resumed after %d failed sends", self.failures)
        self.spool.ack(seq)
        self.sent, self.failing = self.sent + 1, False
        with self._wake:
            self._wake.notify_all()
        return True
