"""The record codec against the format written out by hand: ``magic | u32 length | u32 crc32 | msgpack``."""

from __future__ import annotations

import re
import struct
import zlib

import msgpack
import numpy as np
import pytest

from learner import records
from learner.batch import TransitionBatch


def _batch(n: int = 3, first_reward: float = 0.0, **over: np.ndarray) -> TransitionBatch:
    fields = dict(
        obs=np.arange(2 * n, dtype=np.float32).reshape(n, 2),
        action=np.full((n, 1), -0.5, np.float32),
        reward=np.arange(n, dtype=np.float32) + first_reward,
        next_obs=np.arange(2 * n, dtype=np.float32).reshape(n, 2) + 1,
        terminated=np.arange(n) == 1,
        truncated=np.arange(n) == 2,
        discount=np.full(n, 0.81, np.float32),
        policy_version=np.arange(n, dtype=np.int64) + 7,
    )
    return TransitionBatch(source="sim", actor_id="sim-3", **{**fields, **over})


def _entries(b: TransitionBatch) -> dict[str, list]:
    return {k: [v.dtype.str, list(v.shape), v.tobytes()] for k, v in b.arrays().items()}


def _frame(obj: object, magic: bytes = b"TRB1") -> bytes:
    payload = msgpack.packb(obj, use_bin_type=True)
    return struct.pack("<4sII", magic, len(payload), zlib.crc32(payload)) + payload


def _assert_equal(a: TransitionBatch, b: TransitionBatch) -> None:
    assert (a.source, a.actor_id) == (b.source, b.actor_id)
    for name, want in b.arrays().items():
        got = getattr(a, name)
        assert got.dtype == want.dtype and got.shape == want.shape, name
        np.testing.assert_array_equal(got, want, err_msg=name)


def test_a_record_is_the_hand_framed_msgpack_map():
    b = _batch()
    data = records.encode(b, {"seq": 4, "task": "mav"})
    assert data == _frame(
        {"source": "sim", "actor_id": "sim-3", "arrays": _entries(b), "seq": 4, "task": "mav"}
    )
    magic, length, crc = struct.unpack_from("<4sII", data)
    assert (magic, length, crc) == (b"TRB1", len(data) - 12, zlib.crc32(data[12:]))


def test_decode_returns_the_batch_and_only_the_extra_meta():
    b = _batch(4)
    batch, meta = records.decode(records.encode(b, {"key": "rig0:7", "epoch": "ab"})[12:])
    _assert_equal(batch, b)
    assert meta == {"key": "rig0:7", "epoch": "ab"}


@pytest.mark.parametrize("dtype", [np.bool_, np.uint8, np.int16, np.uint32, np.float16, np.float64, ">f4"])
def test_bool_integer_and_float_arrays_of_any_width_and_byte_order_round_trip(dtype):
    b = _batch(policy_version=np.array([1, 0, 1]).astype(dtype))
    (rec,) = records.scan(records.encode(b, {}))
    _assert_equal(rec.batch, b)


@pytest.mark.parametrize("dtype", [object, np.complex64, "U3", "M8[s]"])
def test_other_dtypes_are_refused_both_ways(dtype):
    kind = np.dtype(dtype)
    with pytest.raises(
        ValueError,
        match=f"^{re.escape(f'refusing dtype {kind} for obs')}: only bool, integer and float arrays$",
    ):
        records.encode(_batch(obs=np.zeros((3, 2)).astype(dtype)), {})
    entries = _entries(_batch())
    entries["obs"][0] = kind.str
    with pytest.raises(ValueError, match=f"^{re.escape(f'refusing dtype {kind} for obs')}"):
        records.decode(_frame({"source": "sim", "actor_id": "a", "arrays": entries})[12:])


def test_meta_may_not_shadow_the_payloads_own_keys():
    for key in ("source", "actor_id", "arrays"):
        with pytest.raises(ValueError, match=rf"^meta keys \['{key}'\] are reserved$"):
            records.encode(_batch(), {key: 1, "seq": 0})
    with pytest.raises(ValueError, match=r"\['arrays', 'source'\]"):
        records.encode(_batch(), {"source": 1, "arrays": 2})


def test_the_payload_limit_is_256_mib_and_inclusive(monkeypatch: pytest.MonkeyPatch):
    assert records.MAX_PAYLOAD == 256 * 2**20
    data = records.encode(_batch(), {})
    monkeypatch.setattr(records, "MAX_PAYLOAD", len(data) - 12)
    assert records.encode(_batch(), {}) == data and records.read_record(data).size == len(data)
    monkeypatch.setattr(records, "MAX_PAYLOAD", len(data) - 13)
    with pytest.raises(
        ValueError, match=rf"^record of {len(data) - 12} bytes is over the {len(data) - 13}-byte"
    ):
        records.encode(_batch(), {})
    with pytest.raises(ValueError, match=rf"^length {len(data) - 12} runs past the end of the data$"):
        records.read_record(data)  # whole and CRC-correct, but over the limit


def _payload(**over: object) -> bytes:
    obj = {"source": "sim", "actor_id": "sim-3", "arrays": _entries(_batch()), **over}
    return msgpack.packb(obj, use_bin_type=True)


@pytest.mark.parametrize(
    ("payload", "reason"),
    [
        (b"\xc1", r"^undecodable msgpack \("),  # 0xc1 is never used
        (b"\x93\x01", r"^undecodable msgpack \("),  # an array of 3 with 1 item
        (msgpack.packb([1, 2]), r"^payload is not a map with an 'arrays' map$"),
        (_payload(arrays=[1]), r"^payload is not a map with an 'arrays' map$"),
        (_payload(source="rig"), r"^bad source 'rig' or actor_id 'sim-3'$"),
        (_payload(actor_id=3), r"^bad source 'sim' or actor_id 3$"),
    ],
)
def test_a_malformed_payload_says_what_is_wrong(payload: bytes, reason: str):
    with pytest.raises(ValueError, match=reason):
        records.decode(payload)


def _with_entry(name: str, entry: object) -> bytes:
    entries = _entries(_batch())
    if entry is None:
        del entries[name]
    else:
        entries[name] = entry
    return _payload(arrays=entries)


@pytest.mark.parametrize(
    ("payload", "reason"),
    [
        (
            _with_entry("discount", None),
            r"^arrays are not the TransitionBatch fields: missing \['discount'\], unknown \[\]$",
        ),
        (_with_entry("bonus", ["<f4", [3], b"\0" * 12]), r"missing \[\], unknown \['bonus'\]$"),
        (_with_entry("reward", ["<f4", [3]]), r"^malformed array entry for reward \("),
        (_with_entry("reward", 5), r"^malformed array entry for reward \("),
        (_with_entry("reward", ["<q9", [3], b""]), r"^malformed array entry for reward \("),
        (_with_entry("reward", ["<f4", [4], b"\0" * 12]), r"^bad data for reward \("),
        (_with_entry("reward", ["<f4", [3], b"\0" * 11]), r"^bad data for reward \("),
        (_with_entry("reward", ["<f4", [3], "text"]), r"^bad data for reward \("),
    ],
)
def test_a_malformed_array_says_which_and_what(payload: bytes, reason: str):
    with pytest.raises(ValueError, match=reason):
        records.decode(payload)


def _legacy(b: TransitionBatch, seq: int) -> bytes:
    """A spool record of earlier versions: magic ``TSP1``, arrays as ``{"dtype", "shape", "data"}``."""
    arrays = {k: {"dtype": d, "shape": s, "data": x} for k, (d, s, x) in _entries(b).items()}
    return _frame({"source": b.source, "actor_id": b.actor_id, "arrays": arrays, "seq": seq}, b"TSP1")


def test_legacy_spool_records_still_decode_and_only_with_their_magic():
    b = _batch(2, first_reward=9.0)
    rec = records.read_record(b"xx" + _legacy(b, 5), 2)
    assert (rec.offset, rec.size, dict(rec.meta)) == (2, len(_legacy(b, 5)), {"seq": 5})
    _assert_equal(rec.batch, b)
    with pytest.raises(ValueError, match="malformed array entry"):
        records.decode(_legacy(b, 5)[12:])  # the current layout's reader


def test_read_record_says_why_no_record_starts_at_an_offset():
    data = records.encode(_batch(), {})
    assert records.read_record(b"\0" * 5 + data, 5).size == len(data)
    empty = struct.pack("<4sII", b"TRB1", 0, 0)  # a whole 12-byte header (crc32 of b"" is 0)
    cases = [
        (data[:11], 0, "^truncated header$"),
        (data, len(data) - 11, "^truncated header$"),
        (empty, 0, "^undecodable msgpack"),  # the header is whole: it is read
        (b"TRB2" + data[4:], 0, r"^bad magic b'TRB2'$"),
        (data[:-1], 0, rf"^length {len(data) - 12} runs past the end of the data$"),
        (data[:-1] + bytes([data[-1] ^ 0x10]), 0, "^CRC mismatch$"),
    ]
    for raw, offset, reason in cases:
        with pytest.raises(ValueError, match=reason):
            records.read_record(raw, offset)


def test_the_scan_keeps_every_intact_record_and_spans_each_damage():
    """Garbage, a false magic, a flipped bit and a torn tail, each between or after intact records (one
    of them legacy): each damage costs exactly its own bytes and only the last is a tail."""
    good = [records.encode(_batch(2, first_reward=10 * k), {"seq": k}) for k in range(3)]
    legacy = _legacy(_batch(1, first_reward=99.0), 3)
    flipped = bytearray(records.encode(_batch(2), {"seq": 8}))
    flipped[20] ^= 0x01
    parts = [b"?", good[0], b"TRB1 junk", good[1], bytes(flipped), legacy, good[2], good[0][:-1]]
    data = b"".join(parts)
    at = np.cumsum([0, *map(len, parts)]).tolist()
    items = list(records.scan(data))
    spans = [(0, 1), (at[2], 9), (at[4], len(flipped)), (at[7], len(good[0]) - 1)]
    assert [(i.offset, i.size) for i in items if isinstance(i, records.Damage)] == spans
    assert [(i.offset, i.size) for i in items if isinstance(i, records.Record)] == [
        (at[k], len(parts[k])) for k in (1, 3, 5, 6)
    ]
    assert [type(i).__name__[0] for i in items] == list("DRDRDRRD")
    past = "length {} runs past the end of the data".format
    assert [(i.reason, i.tail) for i in items if isinstance(i, records.Damage)] == [
        ("bad magic b'?TRB'", False),
        (past(int.from_bytes(b" jun", "little")), False),  # TRB1's length field
        ("CRC mismatch", False),
        (past(len(good[0]) - 12), True),
    ]
    kept = [i for i in items if isinstance(i, records.Record)]
    assert [r.meta["seq"] for r in kept] == [0, 1, 3, 2]
    assert [float(r.batch.reward[0]) for r in kept] == [0.0, 10.0, 99.0, 20.0]


def test_the_scan_of_nothing_and_of_pure_garbage():
    assert list(records.scan(b"")) == []
    past = f"length {int.from_bytes(b'TSP1', 'little')} runs past the end of the data"  # TRB1's length field
    assert list(records.scan(b"TRB1TSP1 no record")) == [records.Damage(0, 18, past, True)]


def test_no_record_is_found_overlapping_the_one_before_it():
    """The damage after a record whose last byte is a ``T``, followed by a record's bytes without its
    ``T``: that record would need the previous one's byte, so the damage runs to the end."""
    first = records.encode(_batch(), {"z": "ends in T"})
    second = records.encode(_batch(1), {})
    assert first[-1:] == second[:1] == b"T"
    items = list(records.scan(first + second[1:]))
    assert [(i.offset, i.size) for i in items] == [(0, len(first)), (len(first), len(second) - 1)]
    assert isinstance(items[1], records.Damage) and items[1].tail
