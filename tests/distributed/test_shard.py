"""A replay shard's own bookkeeping, in process: idempotency keys at the window's edge, what a restore skips
and counts, per-source pruning, and the counters, stats and sizes it reports."""

from __future__ import annotations

import dataclasses
import logging
import os

import numpy as np
import pytest

from distributed.persistence import SegmentLog
from distributed.replay import decode_keys
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard, SeenKeys
from tests.distributed.helpers import held, make_batch

SPECS = {"mav": (3, 2)}


def _shard(path=None, specs=SPECS, **cfg) -> ReplayShard:
    return ReplayShard(specs, ReplayConfig(**{"min_size": 1, **cfg}), persist_dir=path)


def test_an_actor_id_may_hold_a_colon():
    assert SeenKeys.parse("rig:0:12") == ("rig:0", 12)


def test_a_key_exactly_a_window_below_the_highest_is_a_duplicate():
    seen = SeenKeys(window=8)
    seen.add("a:20")
    assert seen.seen("a:12") and not seen.seen("a:13") and not seen.seen("a:21")
    seen.add("a:15")  # a late key inside the window leaves the highest where it was
    assert seen.seen("a:12") and seen.seen("a:15") and not seen.seen("a:13")


def test_the_recent_set_is_pruned_to_the_window_once_it_doubles():
    seen = SeenKeys(window=8)
    for seq in range(16):
        seen.add(f"a:{seq}")
    assert seen._recent["a"] == set(range(16))  # 2 * window: not yet pruned
    seen.add("a:16")
    assert seen._recent["a"] == set(range(9, 17))  # the window below the highest, 16


def test_a_fresh_shard_reports_nothing():
    shard = _shard()
    assert (shard.restored_rows, shard.unfit_records, shard.duplicates, shard.log) == (0, 0, 0, None)
    assert shard.stats() == {
        "mav": {
            "size": {"sim": 0, "real": 0, "demo": 0},
            "inserted": {"sim": 0, "real": 0, "demo": 0},
            "sampled": {"sim": 0, "real": 0, "demo": 0},
            "actor_versions": {},
            "corrupt_records": 0,
            "unfit_records": 0,
            "duplicates": 0,
        }
    }
    shard.sync()  # nothing to sync: no log


def test_a_shard_without_persistence_writes_nothing(tmp_path):
    shard = _shard(tmp_path, persist=False)
    shard.insert("mav", make_batch(4))
    assert shard.log is None and list(tmp_path.iterdir()) == []


def test_keys_name_the_shard_and_a_multi_objective_task_keeps_its_reward_columns():
    shard = ReplayShard({"mo": (3, 2, 2)}, ReplayConfig(min_size=1), shard=3)
    shard.insert("mo", dataclasses.replace(make_batch(4), reward=np.ones((4, 2), np.float32)))
    b = shard.sample("mo", 4)
    assert b.reward.shape == (4, 2) and decode_keys(b.keys)[2].tolist() == [3] * 4


def test_shards_and_seeds_draw_different_streams():
    def first_draw(seed: int, index: int) -> list[float]:
        shard = ReplayShard(SPECS, ReplayConfig(min_size=1), shard=index, seed=seed)
        shard.insert("mav", make_batch(1000))
        return shard.sample("mav", 16).reward.tolist()

    draws = [first_draw(0, 0), first_draw(1, 0), first_draw(0, 1)]
    assert draws[0] != draws[1] and draws[0] != draws[2] and draws[1] != draws[2]
    assert first_draw(0, 1) == draws[2]  # and the same seed and shard draw the same
    default = ReplayShard(SPECS, ReplayConfig(min_size=1))
    default.insert("mav", make_batch(1000))
    assert default.sample("mav", 16).reward.tolist() == draws[0]  # the default seed is 0


def test_an_unknown_task_is_refused_by_name():
    with pytest.raises(ValueError, match="unknown task 'ship'"):
        _shard().insert("ship", make_batch(1))


def test_a_duplicate_still_returns_the_back_pressure_flag():
    shard = _shard(min_size=1, samples_per_insert=1.0, samples_per_insert_buffer=0)
    assert shard.insert("mav", make_batch(4), key="a:0") is True  # 1 * (4 - 1) > 0
    assert shard.insert("mav", make_batch(4), key="a:0") is True and shard.duplicates == 1
    assert shard.inserts_ahead("mav") is True


def test_a_restore_skips_tasks_no_longer_configured_and_logs_what_it_restored(tmp_path, caplog):
    log = SegmentLog(tmp_path, segment_rows=100, interval_s=1e9)
    log.append("gone", make_batch(3, start=50), "g:0")
    log.append("mav", make_batch(4), "a:0")
    log.append("mav", make_batch(2, start=4))
    log.close()
    with caplog.at_level(logging.INFO, logger="distributed.shard"):
        shard = _shard(tmp_path)
    assert shard.restored_rows == 6 and held(shard) == {"mav": (6, 6)}
    assert shard.keys.seen("a:0") and not shard.keys.seen("g:0")
    assert f"replay shard 0 restored 6 rows from {tmp_path}" in caplog.records[-1].getMessage()


def test_each_record_that_does_not_fit_is_counted_and_named(tmp_path, caplog):
    log = SegmentLog(tmp_path, segment_rows=100, interval_s=1e9)
    for start in (0, 10):
        log.append("mav", make_batch(2, start=start, obs_dim=4))
    log.append("mav", make_batch(2, start=20))
    log.close()
    with caplog.at_level(logging.WARNING, logger="distributed.shard"):
        shard = _shard(tmp_path)
    assert shard.unfit_records == 2 and shard.restored_rows == 2
    message = caplog.records[0].getMessage()
    assert "replay shard 0: a mav record does not fit its table (obs has shape (2, 4)" in message


def test_a_restore_that_brings_nothing_back_says_nothing(tmp_path, caplog):
    with caplog.at_level(logging.INFO, logger="distributed.shard"):
        _shard(tmp_path)
    assert caplog.records == []


def test_pruning_follows_each_sources_own_capacity(tmp_path):
    cfg = {"capacity": 100, "source_capacity": {"real": 4}, "segment_rows": 4}
    shard = _shard(tmp_path, **cfg)
    for i in range(3):
        shard.insert("mav", make_batch(4, start=4 * i, source="real"))
    assert sorted(p.name for p in tmp_path.glob("segment-*")) == ["segment-000003.trb"]  # sim would keep all
    assert held(_shard(tmp_path, **cfg)) == {"mav": (4, 12)}


def test_the_shard_forwards_counts_priorities_and_syncs_its_log(tmp_path, monkeypatch):
    synced: list[int] = []
    monkeypatch.setattr(os, "fsync", synced.append)
    shard = _shard(tmp_path, prioritized=True)
    shard.insert("mav", make_batch(4))
    b = shard.sample("mav", 4)
    assert shard.update_priorities("mav", b.keys, np.ones(4)) == 4
    assert shard.counts()["mav"].sampled == 4
    shard.sync()
    assert len(synced) == 1


def test_nbytes_is_the_rings_bytes():
    shard = _shard(capacity=10)
    shard.insert("mav", make_batch(1))
    shard.insert("mav", make_batch(1, source="real"))
    # per row: obs and next_obs 2 * 3 * 4, action 2 * 4, reward 4, done 1, discount 4, version 8, actor 2
    assert shard.nbytes() == 2 * 10 * (24 + 8 + 4 + 1 + 4 + 8 + 2)
