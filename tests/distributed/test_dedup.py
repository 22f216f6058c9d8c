"""Exactly-once into replay: a batch resent with an idempotency key already stored is acknowledged, not stored
again, also after the shard restarted from its segment log."""

from __future__ import annotations

import msgpack
import pytest

from distributed.persistence import HEADER, decode_payload, encode_record
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard, SeenKeys
from tests.distributed.helpers import held, make_batch

SPECS = {"mav": (3, 2)}


def _shard(path=None) -> ReplayShard:
    return ReplayShard(SPECS, ReplayConfig(min_size=1), persist_dir=path)


def _real(seq: int):
    return make_batch(4, start=4 * seq, source="real", actor_id="rig0")


def _rewards(shard: ReplayShard) -> list[int]:
    ring = shard.tables["mav"].rings["real"]
    return sorted(ring.data["reward"][: ring.size].astype(int).tolist())


def test_a_resent_key_is_acknowledged_but_stored_once():
    shard = _shard()
    for seq in (0, 1, 1, 0, 2):
        assert shard.insert("mav", _real(seq), key=f"rig0:{seq}") is False
    assert held(shard) == {"mav": (12, 12)}
    assert _rewards(shard) == list(range(12))
    assert shard.duplicates == 2 and shard.stats()["mav"]["duplicates"] == 2


def test_keys_are_per_actor_and_unkeyed_batches_are_always_stored():
    shard = _shard()
    shard.insert("mav", _real(0), key="rig0:0")
    shard.insert("mav", make_batch(4, start=100, source="real", actor_id="rig1"), key="rig1:0")
    shard.insert("mav", make_batch(4, start=200))
    shard.insert("mav", make_batch(4, start=200))
    assert held(shard)["mav"] == (16, 16) and shard.duplicates == 0


def test_out_of_order_keys_inside_the_window_are_each_stored_once():
    seen = SeenKeys(window=8)
    for seq in (0, 3, 1, 2):
        assert not seen.seen(f"a:{seq}")
        seen.add(f"a:{seq}")
    assert all(seen.seen(f"a:{s}") for s in range(4))
    assert not seen.seen("a:4") and not seen.seen("b:0")


def test_the_seen_set_stays_bounded_and_old_keys_stay_duplicates():
    seen = SeenKeys(window=8)
    for seq in range(1000):
        seen.add(f"a:{seq}")
    assert len(seen._recent["a"]) <= 2 * 8 + 1
    assert seen.seen("a:0") and seen.seen("a:995") and not seen.seen("a:1000")


def test_restarted_shard_rebuilds_its_keys_from_the_segment_log(tmp_path):
    a = _shard(tmp_path)
    for seq in range(5):
        a.insert("mav", _real(seq), key=f"rig0:{seq}")
    del a  # no close: as if the process died
    b = _shard(tmp_path)
    assert b.restored_rows == 20
    for seq in (3, 4, 5):  # the spool resends what it had not seen acknowledged, then goes on
        b.insert("mav", _real(seq), key=f"rig0:{seq}")
    assert b.duplicates == 2 and _rewards(b) == list(range(24))
    c = _shard(tmp_path)
    c.insert("mav", _real(5), key="rig0:5")
    assert c.duplicates == 1 and held(c)["mav"] == (24, 24)


def test_records_without_a_key_still_decode():
    task, batch, key = decode_payload(encode_record("mav", _real(0))[HEADER.size :])
    assert (task, key, len(batch)) == ("mav", None, 4)
    legacy = msgpack.unpackb(encode_record("mav", _real(0))[HEADER.size :], raw=False)
    assert "key" not in legacy  # the old format is exactly what an unkeyed record still writes
    assert decode_payload(encode_record("mav", _real(1), "rig0:1")[HEADER.size :])[2] == "rig0:1"


@pytest.mark.parametrize("key", ["rig0", "rig0:", ":3", "rig0:x", "rig0:-1"])
def test_malformed_keys_are_refused(key):
    shard = _shard()
    with pytest.raises(ValueError, match="actor_id:seq"):
        shard.insert("mav", _real(0), key=key)
    assert held(shard)["mav"] == (0, 0)
