"""A replay shard comes back from its files on disk; a corrupt record is detected and skipped, and every
intact record after it is still restored. The one record codec (``learner.records``) round-trips every
field and refuses anything but the TransitionBatch arrays."""

from __future__ import annotations

import zlib

import msgpack
import numpy as np
import pytest

from distributed.persistence import encode_record
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from learner import records
from learner.batch import TransitionBatch
from tests.distributed.helpers import held, make_batch

SPECS = {"mav": (3, 2), "ship": (3, 2)}


def _shard(path, **cfg) -> ReplayShard:
    return ReplayShard(SPECS, ReplayConfig(**{"min_size": 1, **cfg}), persist_dir=path)


def _rewards(shard: ReplayShard, task: str, source: str = "sim") -> list[float]:
    ring = shard.tables[task].rings[source]
    return sorted(ring.data["reward"][: ring.size].tolist())


def test_restore_brings_back_every_table_and_source(tmp_path):
    a = _shard(tmp_path)
    a.insert("mav", make_batch(30, actor_id="sim-0"))
    a.insert("mav", make_batch(5, start=100, source="real", actor_id="rig"))
    a.insert("ship", make_batch(7, start=200))
    del a  # no close, no sync: as if the process died
    b = _shard(tmp_path)
    assert b.restored_rows == 42
    assert _rewards(b, "mav") == list(range(30))
    assert _rewards(b, "mav", "real") == list(range(100, 105))
    assert _rewards(b, "ship") == list(range(200, 207))
    assert b.tables["mav"].stats.actor_versions == {"sim-0": 1, "rig": 1}


def test_torn_tail_record_is_skipped_and_counted(tmp_path):
    a = _shard(tmp_path)
    a.insert("mav", make_batch(10))
    a.insert("mav", make_batch(10, start=10))
    seg = sorted(tmp_path.glob("segment-*.trb"))[-1]
    data = seg.read_bytes()
    seg.write_bytes(data[:-7])  # a crash in the middle of the second write
    b = _shard(tmp_path)
    assert _rewards(b, "mav") == list(range(10))
    assert b.stats()["mav"]["corrupt_records"] == 1


def test_flipped_byte_fails_the_crc(tmp_path):
    a = _shard(tmp_path)
    a.insert("mav", make_batch(10))
    seg = sorted(tmp_path.glob("segment-*.trb"))[-1]
    data = bytearray(seg.read_bytes())
    data[-3] ^= 0xFF
    seg.write_bytes(bytes(data))
    b = _shard(tmp_path)
    assert b.tables["mav"].size == 0 and b.log.corrupt_records == 1


def test_segments_rotate_and_old_ones_are_pruned(tmp_path):
    a = _shard(tmp_path, capacity=20, segment_rows=10)
    for k in range(10):
        a.insert("mav", make_batch(10, start=10 * k))
    files = sorted(tmp_path.glob("segment-*.trb"))
    assert 2 <= len(files) <= 4  # only what the rings can still hold is kept
    b = _shard(tmp_path, capacity=20, segment_rows=10)
    assert _rewards(b, "mav") == list(range(80, 100))


def test_a_restored_shard_counts_every_row_it_was_given_not_only_those_it_kept(tmp_path):
    a = _shard(tmp_path, capacity=20, segment_rows=10)
    for k in range(10):
        a.insert("mav", make_batch(10, start=10 * k))
    a.insert("ship", make_batch(5))
    assert held(a)["mav"] == (20, 100)
    b = _shard(tmp_path, capacity=20, segment_rows=10)
    assert held(b) == {"mav": (20, 100), "ship": (5, 5)}  # without pruned.json: mav (20, ~30)
    for k in range(5):  # pruning after a restore adds to the file; a third life still counts all
        b.insert("mav", make_batch(10, start=100 + 10 * k))
    assert held(_shard(tmp_path, capacity=20, segment_rows=10))["mav"] == (20, 150)
    (tmp_path / "pruned.json").write_text("{not json")
    c = _shard(tmp_path, capacity=20, segment_rows=10)  # a damaged count file costs the count, not data
    assert held(c)["mav"][0] == 20 and _rewards(c, "mav") == list(range(130, 150))
    assert held(c)["mav"][1] < 150


def test_restored_data_samples_like_the_original(tmp_path):
    a = _shard(tmp_path)
    a.insert("mav", make_batch(50))
    b = _shard(tmp_path)
    s = b.sample("mav", 32)
    assert s is not None and np.all(s.next_obs[:, 0] == s.reward + 1)


def test_restored_rows_do_not_open_the_rate_limiter(tmp_path):
    cfg = {"samples_per_insert": 1.0, "samples_per_insert_buffer": 5}
    a = _shard(tmp_path, **cfg)
    a.insert("mav", make_batch(100))
    del a
    b = _shard(tmp_path, **cfg)
    assert b.restored_rows == 100

    def drawable() -> int:
        drawn = 0
        while batch := b.sample("mav", 1):
            drawn += len(batch)
        return drawn

    assert drawable() == 5  # the buffer only: the 100 restored rows were trained on before
    assert not b.inserts_ahead("mav")
    b.insert("mav", make_batch(10, start=100))
    assert drawable() == 10  # one sample per new insert, as before the restart


def _segment_with(tmp_path, *parts: bytes) -> None:
    (tmp_path / "segment-000001.trb").write_bytes(b"".join(parts))


@pytest.mark.parametrize("where", ["payload", "length"])
def test_a_corrupt_record_in_the_middle_costs_only_itself(tmp_path, where):
    good = [encode_record("mav", make_batch(10, start=10 * k)) for k in range(4)]
    bad = bytearray(good[1])
    bad[records.HEADER.size + 100 if where == "payload" else 7] ^= 0xFF  # arrays, or length's high byte
    _segment_with(tmp_path, good[0], bytes(bad), good[2], good[3])
    b = _shard(tmp_path)
    assert _rewards(b, "mav") == [*range(10), *range(20, 40)]
    assert b.log.corrupt_records == 1 and b.restored_rows == 30


def _payload(batch: TransitionBatch, **extra) -> dict:
    arrays = {k: [v.dtype.str, list(v.shape), v.tobytes()] for k, v in batch.arrays().items()}
    return {"task": "mav", "source": batch.source, "actor_id": batch.actor_id, "arrays": arrays, **extra}


def _framed(obj: dict) -> bytes:
    payload = msgpack.packb(obj, use_bin_type=True)
    return records.HEADER.pack(records.MAGIC, len(payload), zlib.crc32(payload)) + payload


def test_a_record_with_a_valid_crc_but_a_bad_payload_is_skipped_and_the_rest_kept(tmp_path):
    odd = _payload(make_batch(5, start=100))
    odd["arrays"]["extra"] = ["<f4", [5], np.zeros(5, np.float32).tobytes()]
    first, last = _framed(_payload(make_batch(5))), _framed(_payload(make_batch(5, start=5)))
    _segment_with(tmp_path, first, _framed(odd), last)
    b = _shard(tmp_path)
    assert _rewards(b, "mav") == list(range(10)) and b.log.corrupt_records == 1


def test_old_replay_records_decode_unchanged(tmp_path):
    """Payloads as earlier versions wrote them: task, source, actor_id, arrays and an optional key."""
    keyed = _framed(_payload(make_batch(4, start=4), key="rig0:7"))
    _segment_with(tmp_path, _framed(_payload(make_batch(4))), keyed)
    b = _shard(tmp_path)
    assert _rewards(b, "mav") == list(range(8)) and b.keys.seen("rig0:7") and not b.keys.seen("rig0:8")


def test_the_codec_refuses_an_object_dtype_and_unknown_or_missing_arrays():
    obj = _payload(make_batch(3))
    obj["arrays"]["reward"][0] = "|O"
    with pytest.raises(ValueError, match="refusing dtype object for reward"):
        records.decode(msgpack.packb(obj, use_bin_type=True))
    b = make_batch(3)
    with pytest.raises(ValueError, match="refusing dtype object for obs"):
        records.encode(TransitionBatch(**{**vars(b), "obs": b.obs.astype(object)}), {})
    obj = _payload(b)
    obj["arrays"]["bonus"] = obj["arrays"].pop("discount")
    with pytest.raises(ValueError, match=r"missing \['discount'\], unknown \['bonus'\]"):
        records.decode(msgpack.packb(obj, use_bin_type=True))


def test_every_field_round_trips():
    rng = np.random.default_rng(0)
    n = 5
    b = TransitionBatch(
        obs=rng.standard_normal((n, 7)).astype(np.float32),
        action=rng.uniform(-1, 1, (n, 3)).astype(np.float32),
        reward=rng.standard_normal((n, 2)).astype(np.float32),  # multi-objective: (B, k)
        next_obs=rng.standard_normal((n, 7)).astype(np.float32),
        terminated=np.array([0, 1, 0, 0, 1], bool),
        truncated=np.array([1, 0, 0, 1, 0], bool),
        discount=np.array([0.99, 0.0, 0.98, 0.97, 0.0], np.float32),
        source="real",
        actor_id="rig0",
        policy_version=np.array([3, 3, 4, 2**40, 5], np.int64),
    )
    data = records.encode(b, {"seq": 9, "epoch": "ab12cd34"})
    (rec,) = records.scan(data)
    assert isinstance(rec, records.Record) and (rec.offset, rec.size) == (0, len(data))
    assert dict(rec.meta) == {"seq": 9, "epoch": "ab12cd34"}
    assert (rec.batch.source, rec.batch.actor_id) == ("real", "rig0")
    assert set(b.arrays()) == records.ARRAY_FIELDS
    for name, want in b.arrays().items():
        got = getattr(rec.batch, name)
        assert got.dtype == want.dtype and got.shape == want.shape, name
        np.testing.assert_array_equal(got, want)


def test_the_scanner_reports_each_damaged_span_and_only_a_torn_end_as_a_tail():
    parts = [records.encode(make_batch(2, start=2 * k), {"seq": k}) for k in range(4)]
    bad = bytearray(parts[1])
    bad[-1] ^= 0x01
    data = parts[0] + bytes(bad) + parts[2] + parts[3][:-5]
    items = list(records.scan(data))
    at, sizes = np.cumsum([0, *map(len, parts[:3])]).tolist(), [*map(len, parts[:3]), len(parts[3]) - 5]
    assert [type(i).__name__ for i in items] == ["Record", "Damage", "Record", "Damage"]
    assert [(i.offset, i.size) for i in items] == list(zip(at, sizes, strict=True))
    assert (items[1].reason, items[1].tail) == ("CRC mismatch", False) and items[3].tail
    assert [i.meta["seq"] for i in items if isinstance(i, records.Record)] == [0, 2]


def test_an_intact_record_that_no_longer_fits_its_table_is_skipped_and_the_rest_restored(tmp_path):
    """A run restarted with a different observation size (obs 3 -> 4): the old rows cannot be held, the
    shard still comes up, counts them, and restores every row that fits."""
    a = _shard(tmp_path)
    a.insert("mav", make_batch(10, actor_id="sim-0"))  # obs 3
    a.insert("ship", make_batch(6, start=50))
    del a
    b = ReplayShard({"mav": (4, 2), "ship": (3, 2)}, ReplayConfig(min_size=1), persist_dir=tmp_path)
    assert b.unfit_records == 1 and b.restored_rows == 6 and _rewards(b, "ship") == list(range(50, 56))
    assert b.tables["mav"].size == 0 and b.stats()["mav"]["unfit_records"] == 1


def test_a_stray_segment_file_is_ignored_and_inserts_go_on(tmp_path):
    a = _shard(tmp_path)
    a.insert("mav", make_batch(4))
    del a
    (tmp_path / "segment-copy.trb").write_bytes(b"someone's backup")
    b = _shard(tmp_path)
    assert b.log.stray_files == ["segment-copy.trb"] and b.restored_rows == 4
    for i in range(3):
        b.insert("mav", make_batch(2, start=10 + 2 * i))  # rotation never parses the stray name
    del b
    c = _shard(tmp_path)
    assert c.restored_rows == 10 and (tmp_path / "segment-copy.trb").read_bytes() == b"someone's backup"
