"""The one on-disk codec for :class:`TransitionBatch` records, and a scanner that keeps every intact record.

A record is ``b"TRB1" | u32 length | u32 crc32(payload) | msgpack payload`` (little-endian). The payload is
``{"source", "actor_id", "arrays": {field: [dtype_str, shape, bytes]}, **meta}``; the arrays are exactly
the fields of :class:`TransitionBatch`, of bool, integer or float dtypes only. Replay records of earlier
versions are this format with meta ``task`` (and ``key``); spool records of earlier versions (magic
``TSP1``, arrays as ``{field: {"dtype", "shape", "data"}}``, meta ``seq``) still decode.

:func:`scan` yields every intact record and every damaged span in order: after damage it resumes at the
next offset where a whole valid record starts, so a bad record costs only its own bytes. Damage with no
valid record after it runs to the end of the data: a torn tail.
"""

from __future__ import annotations

import re
import struct
import zlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields
from typing import Any

import msgpack
import numpy as np

from learner.batch import SCALAR_FIELDS, SOURCES, TransitionBatch

MAGIC = b"TRB1"
LEGACY_SPOOL_MAGIC = b"TSP1"
HEADER = struct.Struct("<4sII")
MAX_PAYLOAD = 256 * 1024 * 1024
ARRAY_FIELDS = frozenset(f.name for f in fields(TransitionBatch)) - set(SCALAR_FIELDS)
_RESERVED = frozenset((*SCALAR_FIELDS, "arrays"))
_ALLOWED_KINDS = frozenset("biuf")
_ANY_MAGIC = re.compile(re.escape(MAGIC) + b"|" + re.escape(LEGACY_SPOOL_MAGIC))


@dataclass(frozen=True)
class Record:
    """An intact record: ``size`` framed bytes at ``offset``, decoded."""

    offset: int
    size: int
    batch: TransitionBatch
    meta: Mapping[str, Any]


@dataclass(frozen=True)
class Damage:
    """``size`` bytes at ``offset`` that hold no valid record; ``tail``: they run to the end of the data
    with no valid record after them (a torn last write)."""

    offset: int
    size: int
    reason: str
    tail: bool


def encode(batch: TransitionBatch, meta: Mapping[str, Any]) -> bytes:
    """The framed record of ``batch`` with the extra top-level ``meta`` keys."""
    if clash := _RESERVED & meta.keys():
        raise ValueError(f"meta keys {sorted(clash)} are reserved")
    arrays = {}
    for name, value in batch.arrays().items():
        _check_dtype(name, value.dtype)
        arrays[name] = [value.dtype.str, list(value.shape), np.ascontiguousarray(value).tobytes()]
    obj = {"source": batch.source, "actor_id": batch.actor_id, "arrays": arrays, **meta}
    payload = msgpack.packb(obj, use_bin_type=True)
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"record of {len(payload)} bytes is over the {MAX_PAYLOAD}-byte limit")
    return HEADER.pack(MAGIC, len(payload), zlib.crc32(payload)) + payload


def decode(payload: bytes | memoryview, magic: bytes = MAGIC) -> tuple[TransitionBatch, dict[str, Any]]:
    """``(batch, meta)`` of a record payload (``magic`` picks the array layout); ``ValueError`` names what
    is wrong with it."""
    try:
        obj = msgpack.unpackb(payload, raw=False)
    except (ValueError, TypeError, msgpack.UnpackException) as e:
        raise ValueError(f"undecodable msgpack ({e})") from None
    if not isinstance(obj, dict) or not isinstance(obj.get("arrays"), dict):
        raise ValueError("payload is not a map with an 'arrays' map")
    if obj.get("source") not in SOURCES or not isinstance(obj.get("actor_id"), str):
        raise ValueError(f"bad source {obj.get('source')!r} or actor_id {obj.get('actor_id')!r}")
    names = set(obj["arrays"])
    if names != ARRAY_FIELDS:
        missing, unknown = sorted(ARRAY_FIELDS - names), sorted(map(str, names - ARRAY_FIELDS))
        raise ValueError(f"arrays are not the TransitionBatch fields: missing {missing}, unknown {unknown}")
    legacy = magic == LEGACY_SPOOL_MAGIC
    arrays = {name: _array(name, entry, legacy) for name, entry in obj["arrays"].items()}
    batch = TransitionBatch(source=obj["source"], actor_id=obj["actor_id"], **arrays)
    return batch, {k: v for k, v in obj.items() if k not in _RESERVED}


def read_record(data: bytes, offset: int = 0) -> Record:
    """The whole valid record that starts at ``offset`` of ``data``; ``ValueError`` says why there is none."""
    if len(data) - offset < HEADER.size:
        raise ValueError("truncated header")
    magic, length, crc = HEADER.unpack_from(data, offset)
    if magic not in (MAGIC, LEGACY_SPOOL_MAGIC):
        raise ValueError(f"bad magic {magic!r}")
    end = offset + HEADER.size + length
    if length > MAX_PAYLOAD or end > len(data):
        raise ValueError(f"length {length} runs past the end of the data")
    payload = memoryview(data)[offset + HEADER.size : end]
    if zlib.crc32(payload) != crc:
        raise ValueError("CRC mismatch")
    batch, meta = decode(payload, magic)
    return Record(offset, end - offset, batch, meta)


def scan(data: bytes) -> Iterator[Record | Damage]:
    """Every intact record and every damaged span of ``data``, in order."""
    pos = 0
    while pos < len(data):
        try:
            record: Record | None = read_record(data, pos)
        except ValueError as e:
            record = _next_record(data, pos + 1)
            end = len(data) if record is None else record.offset
            yield Damage(pos, end - pos, str(e), tail=record is None)
        if record is None:
            return
        yield record
        pos = record.offset + record.size


def _next_record(data: bytes, start: int) -> Record | None:
    """The first whole valid record that starts at or after ``start``."""
    while match := _ANY_MAGIC.search(data, start):
        try:
            return read_record(data, match.start())
        except ValueError:
            start = match.start() + 1
    return None


def _check_dtype(name: str, dtype: np.dtype) -> None:
    if dtype.kind not in _ALLOWED_KINDS:
        raise ValueError(f"refusing dtype {dtype} for {name}: only bool, integer and float arrays")


def _array(name: str, entry: Any, legacy: bool) -> np.ndarray:
    try:
        dtype_str, shape, data = (entry["dtype"], entry["shape"], entry["data"]) if legacy else entry
        dtype = np.dtype(dtype_str)
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"malformed array entry for {name} ({e})") from None
    _check_dtype(name, dtype)
    try:
        return np.frombuffer(data, dtype).reshape(shape).copy()
    except (TypeError, ValueError) as e:
        raise ValueError(f"bad data for {name} ({e})") from None
