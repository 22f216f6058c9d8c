"""The mocap datagram: ``{"v": 1, "seq": int, "t": float, "x": [19 floats]}`` as one msgpack map.

``t`` is the capture time in seconds (the ROS header stamp), ``x`` the 19 kinematic values in the order of
``envs.mav.layout.MOCAP_NAMES``. Only msgpack and the standard library are used, so the ROS bridge can
import this module under the system Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import msgpack

VERSION = 1
MOCAP_VALUES = 19
MAX_DATAGRAM_BYTES = 512
KEYS = frozenset({"v", "seq", "t", "x"})


class MocapFrameError(ValueError):
    """A datagram that is not a valid mocap frame; ``reason`` is a short counter key."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason


@dataclass(frozen=True)
class MocapFrame:
    """One merged mocap sample: sender sequence number, capture time (s) and the 19 values."""

    seq: int
    stamp: float
    values: tuple[float, ...]


def encode(frame: MocapFrame) -> bytes:
    """Pack a frame into one datagram."""
    return msgpack.packb({"v": VERSION, "seq": frame.seq, "t": frame.stamp, "x": list(frame.values)})


def decode(data: bytes) -> MocapFrame:
    """Unpack and validate one datagram; raises :class:`MocapFrameError` naming what is wrong."""
    if len(data) > MAX_DATAGRAM_BYTES:
        raise MocapFrameError("too_large", f"{len(data)} > {MAX_DATAGRAM_BYTES} bytes")
    try:
        msg = msgpack.unpackb(data, raw=False, strict_map_key=True)
    except Exception as exc:  # msgpack raises several unrelated types on garbage
        raise MocapFrameError("undecodable", type(exc).__name__) from None
    if not isinstance(msg, dict) or set(msg) != KEYS:
        raise MocapFrameError("schema", "expected a map with keys v, seq, t, x")
    if msg["v"] != VERSION:
        raise MocapFrameError("version", repr(msg["v"]))
    seq, stamp, values = msg["seq"], msg["t"], msg["x"]
    if not isinstance(seq, int) or isinstance(seq, bool) or seq < 0:
        raise MocapFrameError("schema", "seq must be a non-negative int")
    if not _is_number(stamp) or not isinstance(values, list) or len(values) != MOCAP_VALUES:
        raise MocapFrameError("schema", f"t must be a number and x a list of {MOCAP_VALUES} numbers")
    if not all(_is_number(v) for v in values):
        raise MocapFrameError("schema", "x holds a non-number")
    if not math.isfinite(stamp) or not all(math.isfinite(v) for v in values):
        raise MocapFrameError("non_finite")
    return MocapFrame(seq, float(stamp), tuple(float(v) for v in values))


def _is_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)
