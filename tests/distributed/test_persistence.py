"""A replay shard comes back from its files on disk; corrupt records are detected, not loaded."""

from __future__ import annotations

import numpy as np

from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from tests.distributed.helpers import make_batch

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
    assert a.counts()["mav"] == (20, 100)
    b = _shard(tmp_path, capacity=20, segment_rows=10)
    assert b.counts() == {"mav": (20, 100), "ship": (5, 5)}  # without pruned.json: mav (20, ~30)
    for k in range(5):  # pruning after a restore adds to the file; a third life still counts all
        b.insert("mav", make_batch(10, start=100 + 10 * k))
    assert _shard(tmp_path, capacity=20, segment_rows=10).counts()["mav"] == (20, 150)
    (tmp_path / "pruned.json").write_text("{not json")
    c = _shard(tmp_path, capacity=20, segment_rows=10)  # a damaged count file costs the count, not data
    assert c.counts()["mav"][0] == 20 and _rewards(c, "mav") == list(range(130, 150))
    assert c.counts()["mav"][1] < 150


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
