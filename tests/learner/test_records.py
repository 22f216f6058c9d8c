"""The record codec's refusals, each with the reason a damaged span reports, its size limit exactly at the
edge, legacy spool records, and where the scanner resumes after damage."""

from __future__ import annotations

import zlib
from itertools import islice

import msgpack
import numpy as np
import pytest

from learner import records
from learner.batch import TransitionBatch
from tests.distributed.helpers import make_batch


def _framed(obj: object, magic: bytes = records.MAGIC) -> bytes:
    payload = msgpack.packb(obj, use_bin_type=True)
    return records.HEADER.pack(magic, len(payload), zlib.crc32(payload)) + payload


def _payload(batch: TransitionBatch, **extra: object) -> dict:
    arrays = {k: [v.dtype.str, list(v.shape), v.tobytes()] for k, v in batch.arrays().items()}
    return {"source": batch.source, "actor_id": batch.actor_id, "arrays": arrays, **extra}


def _scan(data: bytes) -> list[records.Record | records.Damage]:
    """What the scanner yields, cut off after 10 items (a scanner that stops advancing fails, not hangs)."""
    return list(islice(records.scan(data), 10))


def _reason(data: bytes) -> str:
    with pytest.raises(ValueError) as e:
        records.read_record(data)
    return str(e.value)


def test_read_record_starts_at_the_beginning_unless_told():
    data = records.encode(make_batch(2), {"seq": 1})
    assert records.read_record(data).meta == {"seq": 1}
    assert records.read_record(b"junk" + data, 4).offset == 4


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"TRB1\x00\x00", "truncated header"),
        (records.HEADER.pack(records.MAGIC, 0, 0), "undecodable msgpack"),  # a whole header, empty payload
        (records.HEADER.pack(b"XXXX", 0, 0), "bad magic b'XXXX'"),
        (
            records.HEADER.pack(records.MAGIC, 100, 0) + b"\x00" * 99,
            "length 100 runs past the end of the data",
        ),
        (_framed([1, 2]), "payload is not a map with an 'arrays' map"),
        (_framed({"source": "sim"}), "payload is not a map with an 'arrays' map"),
        (_framed({**_payload(make_batch(1)), "source": "bogus"}), "bad source 'bogus' or actor_id 'a0'"),
        (_framed({**_payload(make_batch(1)), "actor_id": 7}), "bad source 'sim' or actor_id 7"),
    ],
)
def test_each_refusal_names_what_is_wrong(data, reason):
    assert reason in _reason(data)


def test_malformed_and_bad_array_entries_are_named():
    obj = _payload(make_batch(2))
    obj["arrays"]["reward"] = ["<f4", [2]]
    assert "malformed array entry for reward" in _reason(_framed(obj))
    obj["arrays"]["reward"] = ["<f4", [3], np.zeros(2, np.float32).tobytes()]
    assert "bad data for reward" in _reason(_framed(obj))


def test_reserved_meta_keys_are_refused_by_name():
    with pytest.raises(ValueError, match=r"meta keys \['arrays', 'source'\] are reserved"):
        records.encode(make_batch(1), {"source": "x", "arrays": 1, "seq": 2})


def test_the_payload_limit_is_inclusive(monkeypatch):
    size = len(records.encode(make_batch(3), {})) - records.HEADER.size
    monkeypatch.setattr(records, "MAX_PAYLOAD", size)
    data = records.encode(make_batch(3), {})
    assert records.read_record(data).size == len(data)
    monkeypatch.setattr(records, "MAX_PAYLOAD", size - 1)
    with pytest.raises(ValueError, match=f"record of {size} bytes is over the {size - 1}-byte limit"):
        records.encode(make_batch(3), {})
    assert f"length {size} runs past the end" in _reason(data)


def test_a_legacy_spool_record_decodes_with_its_sequence():
    batch = make_batch(3, source="real", actor_id="rig0")
    arrays = {
        k: {"dtype": v.dtype.str, "shape": list(v.shape), "data": v.tobytes()}
        for k, v in batch.arrays().items()
    }
    obj = {"source": "real", "actor_id": "rig0", "arrays": arrays, "seq": 4}
    rec = records.read_record(_framed(obj, records.LEGACY_SPOOL_MAGIC))
    assert rec.meta == {"seq": 4} and rec.batch.actor_id == "rig0"
    for name, want in batch.arrays().items():
        np.testing.assert_array_equal(getattr(rec.batch, name), want)
    assert "malformed array entry" in _reason(_framed(obj))  # the same map under the current magic


def test_the_scanner_finds_a_record_one_byte_after_the_damage():
    good = records.encode(make_batch(2), {"seq": 1})
    items = _scan(b"\x00" + good)
    assert [(type(i).__name__, i.offset, i.size) for i in items] == [
        ("Damage", 0, 1),
        ("Record", 1, len(good)),
    ]


def test_the_scanner_skips_past_a_second_damaged_record_to_the_next_good_one():
    parts = [records.encode(make_batch(2, start=2 * k), {"seq": k}) for k in range(4)]
    bad = [bytearray(p) for p in parts[1:3]]
    for b in bad:
        b[-1] ^= 0x01
    items = _scan(parts[0] + bytes(bad[0]) + bytes(bad[1]) + parts[3])
    assert [type(i).__name__ for i in items] == ["Record", "Damage", "Record"]
    assert items[1].size == len(bad[0]) + len(bad[1]) and items[2].meta == {"seq": 3}
