"""Append-only segment files that make a replay shard survive its own death.

Each inserted batch is one :mod:`learner.records` record with meta ``task`` (and ``key``, its idempotency
key, if any). Records are written unbuffered (so a process crash loses nothing already inserted) and
fsynced at most every ``interval_s`` (so a machine crash loses at most that interval). On restore a
damaged record (bad magic, length, CRC or payload) is counted in ``corrupt_records``, logged with its file
and offset and skipped; every intact record after it in the segment is still restored. ``pruned.json``
keeps the rows of the segments deleted because the rings had overwritten them, so a restored shard still
knows how many rows it was ever given.
"""

from __future__ import annotations

import json
import logging
import os
import re
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

from learner import records
from learner.batch import TransitionBatch
from learner.records import HEADER

__all__ = ["HEADER", "SegmentLog", "decode_payload", "encode_record"]
log = logging.getLogger(__name__)
SEGMENT_NAME = re.compile(r"segment-\d{6,}\.trb")


def encode_record(task: str, batch: TransitionBatch, key: str | None = None) -> bytes:
    """Serialise one batch of ``task`` (and its idempotency ``key``, if any) as a framed record."""
    return records.encode(batch, {"task": task} if key is None else {"task": task, "key": key})


def decode_payload(payload: bytes) -> tuple[str, TransitionBatch, str | None]:
    """Parse a record payload into ``(task, batch, key)`` (``key`` is None in records written without
    one); raises ``ValueError`` on anything but a replay record of plain numeric arrays."""
    batch, meta = records.decode(payload)
    task, key = _task_and_key(meta)
    return task, batch, key


def _task_and_key(meta: Mapping[str, Any]) -> tuple[str, str | None]:
    task, key = meta.get("task"), meta.get("key")
    if not isinstance(task, str) or not (key is None or isinstance(key, str)):
        raise ValueError(f"not a replay record: task {task!r}, key {key!r}")
    return task, key


@dataclass
class _Segment:
    path: Path
    rows: dict[tuple[str, str], int] = field(default_factory=dict)


class SegmentLog:
    """The on-disk log of one replay shard: ``DIR/segment-000001.trb``, ..., and ``DIR/pruned.json``."""

    def __init__(self, directory: Path, *, segment_rows: int, interval_s: float) -> None:
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.segment_rows, self.interval_s = segment_rows, interval_s
        self.segments: list[_Segment] = []
        self.corrupt_records = 0
        self.stray_files: list[str] = []
        self._file: BinaryIO | None = None
        self._rows_in_current = 0
        self._last_sync = time.monotonic()
        self.pruned = self._read_pruned()

    def _read_pruned(self) -> dict[tuple[str, str], int]:
        """Rows of the deleted segments per ``(task, source)``; an unreadable file counts as none."""
        path = self.dir / "pruned.json"
        if not path.exists():
            return {}
        try:
            return {(task, source): int(n) for task, source, n in json.loads(path.read_text())}
        except (OSError, ValueError, TypeError) as e:
            log.warning("replay log %s unreadable (%s): rows of pruned segments are not counted", path, e)
            return {}

    def replay(self) -> Iterator[tuple[str, TransitionBatch, str | None]]:
        """Yield ``(task, batch, key)`` of every intact record on disk, oldest first (call once, before
        appending)."""
        for path in sorted(self.dir.glob("segment-*.trb")):
            if not SEGMENT_NAME.fullmatch(path.name):  # not one this log wrote: leave it, never extend it
                log.warning("replay log %s: ignoring %s (not a segment-NNNNNN.trb name)", self.dir, path.name)
                self.stray_files.append(path.name)
                continue
            seg = _Segment(path)
            self.segments.append(seg)
            for task, batch, key in self._read(path):
                rows = (task, batch.source)
                seg.rows[rows] = seg.rows.get(rows, 0) + len(batch)
                yield task, batch, key

    def _read(self, path: Path) -> Iterator[tuple[str, TransitionBatch, str | None]]:
        for item in records.scan(path.read_bytes()):
            if isinstance(item, records.Damage):
                why = f"torn tail: {item.reason}" if item.tail else item.reason
                self._corrupt(path, item.offset, item.size, why)
                continue
            try:
                task, key = _task_and_key(item.meta)
            except ValueError as e:
                self._corrupt(path, item.offset, item.size, str(e))
                continue
            yield task, item.batch, key

    def _corrupt(self, path: Path, offset: int, size: int, why: str) -> None:
        self.corrupt_records += 1
        log.warning("replay segment %s: %d bytes skipped at offset %d (%s)", path, size, offset, why)

    def append(self, task: str, batch: TransitionBatch, key: str | None = None) -> None:
        """Write one batch (with its idempotency ``key``); fsync if the interval has passed; rotate
        segments by size."""
        if self._file is None or self._rows_in_current >= self.segment_rows:
            self._rotate()
        assert self._file is not None
        self._file.write(encode_record(task, batch, key))
        rows = (task, batch.source)
        seg = self.segments[-1]
        seg.rows[rows] = seg.rows.get(rows, 0) + len(batch)
        self._rows_in_current += len(batch)
        if time.monotonic() - self._last_sync >= self.interval_s:
            self.sync()

    def sync(self) -> None:
        """Force the current segment to stable storage."""
        if self._file is not None:
            os.fsync(self._file.fileno())
        self._last_sync = time.monotonic()

    def prune(self, capacity: dict[tuple[str, str], int]) -> None:
        """Delete the oldest segments whose every row is already overwritten in the rings."""
        while len(self.segments) > 1:
            oldest, newer = self.segments[0], self.segments[1:]
            if not all(sum(s.rows.get(k, 0) for s in newer) >= capacity.get(k, 0) for k in oldest.rows):
                return
            oldest.path.unlink(missing_ok=True)
            self.segments.pop(0)
            for k, n in oldest.rows.items():
                self.pruned[k] = self.pruned.get(k, 0) + n
            tmp = self.dir / "pruned.json.tmp"
            tmp.write_text(json.dumps([[task, source, n] for (task, source), n in self.pruned.items()]))
            os.replace(tmp, self.dir / "pruned.json")  # after the unlink: a crash undercounts, never twice

    def _rotate(self) -> None:
        if self._file is not None:
            self.sync()
            self._file.close()
        last = int(self.segments[-1].path.stem.split("-")[1]) if self.segments else 0
        path = self.dir / f"segment-{last + 1:06d}.trb"
        self._file = open(path, "ab", buffering=0)
        self.segments.append(_Segment(path))
        self._rows_in_current = 0

    def close(self) -> None:
        """Sync and close the current segment."""
        if self._file is not None:
            self.sync()
            self._file.close()
            self._file = None
