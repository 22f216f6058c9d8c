"""The mocap datagram on its own: what ``encode`` packs, what ``decode`` accepts, and why it refuses."""

from __future__ import annotations

import math

import msgpack
import pytest

from hardware_actor.mocap.wire import MocapFrame, MocapFrameError, decode, encode

VALUES = tuple(0.5 * i - 3.0 for i in range(19))
FRAME = MocapFrame(3, 100.25, VALUES)


def datagram(**fields: object) -> bytes:
    """A valid datagram's map with ``fields`` replaced (``None`` drops the key), packed."""
    msg = {"v": 1, "seq": 0, "t": 1.0, "x": [0.0] * 19} | fields
    return msgpack.packb({k: v for k, v in msg.items() if v is not None})


def test_a_frame_packs_as_the_documented_map_and_comes_back() -> None:
    packed = encode(FRAME)
    assert msgpack.unpackb(packed) == {"v": 1, "seq": 3, "t": 100.25, "x": list(VALUES)}
    assert decode(packed) == FRAME


def test_integers_decode_as_floats_and_seq_zero_is_valid() -> None:
    frame = decode(datagram(seq=0, t=5, x=list(range(19))))
    assert frame == MocapFrame(0, 5.0, tuple(float(i) for i in range(19)))
    assert type(frame.stamp) is float and all(type(v) is float for v in frame.values)


@pytest.mark.parametrize(
    ("payload", "reason"),
    [
        (b"\xc1", "undecodable"),
        (b"\xc1" * 512, "undecodable"),  # at the size limit: judged on its content
        (b"\x00" * 513, "too_large"),
        (msgpack.packb({1: 0}), "undecodable"),  # map keys must be strings
        (msgpack.packb([1, 2, 3]), "schema"),
        (datagram(v=2), "version"),
        (datagram(extra=1), "schema"),
        (datagram(t=None), "schema"),
        (datagram(seq=-1), "schema"),
        (datagram(seq=True), "schema"),
        (datagram(seq=1.0), "schema"),
        (datagram(t="1.0"), "schema"),
        (datagram(t=True), "schema"),
        (datagram(x=0.0), "schema"),
        (datagram(x=[0.0] * 18), "schema"),
        (datagram(x=[0.0] * 20), "schema"),
        (datagram(x=[0.0] * 18 + ["a"]), "schema"),
        (datagram(x=[0.0] * 18 + [False]), "schema"),
        (datagram(x=[0.0] * 18 + [math.nan]), "non_finite"),
        (datagram(x=[-math.inf] + [0.0] * 18), "non_finite"),
        (datagram(t=math.inf), "non_finite"),
        (datagram(t=math.nan), "non_finite"),
    ],
)
def test_malformed_datagrams_name_the_reason(payload: bytes, reason: str) -> None:
    with pytest.raises(MocapFrameError) as err:
        decode(payload)
    assert err.value.reason == reason


@pytest.mark.parametrize(
    ("payload", "text"),
    [
        (b"\x00" * 513, "too_large: 513 > 512 bytes"),
        (b"\xc1", "undecodable: FormatError"),
        (msgpack.packb(1) + b"\x00", "undecodable: ExtraData"),
        (datagram(v="1"), "version: '1'"),
    ],
)
def test_the_error_text_names_the_offending_size_exception_or_version(payload: bytes, text: str) -> None:
    with pytest.raises(MocapFrameError) as err:
        decode(payload)
    assert str(err.value) == text


def test_the_error_text_leads_with_its_reason() -> None:
    assert str(MocapFrameError("schema", "seq must be a non-negative int")) == (
        "schema: seq must be a non-negative int"
    )
    assert str(MocapFrameError("non_finite")) == "non_finite"
