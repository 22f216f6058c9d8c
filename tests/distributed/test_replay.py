"""The replay table in one process: ring wrap-around, sources, priorities, rate limiting, validation."""

from __future__ import annotations

import numpy as np
import pytest

from distributed.replay import SourceDraw, Table, decode_keys, encode_keys
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from tests.distributed.helpers import make_batch


def _table(**cfg) -> Table:
    return Table(3, 2, ReplayConfig(**{"min_size": 1, **cfg}))


def test_capacity_wraps_and_keeps_newest():
    t = _table(capacity=10)
    t.insert(make_batch(7, start=0))
    t.insert(make_batch(7, start=7))
    assert t.size == 10
    rewards = set(t.rings["sim"].data["reward"].tolist())
    assert rewards == set(range(4, 14))
    b = t.sample(500, np.random.default_rng(0))
    assert set(b.reward.tolist()) <= set(range(4, 14))
    assert np.all(b.obs[:, 0] == b.reward) and np.all(b.next_obs[:, 0] == b.reward + 1)


def test_batch_larger_than_capacity_keeps_its_tail():
    t = _table(capacity=5)
    t.insert(make_batch(12))
    assert sorted(t.rings["sim"].data["reward"].tolist()) == [7, 8, 9, 10, 11]


def test_source_fractions_are_honoured():
    t = _table(capacity=10_000, source_fractions={"sim": 0.5, "real": 0.5})
    t.insert(make_batch(5000, source="sim"))
    t.insert(make_batch(100, start=10_000, source="real"))
    rng = np.random.default_rng(1)
    shares = [np.mean(t.sample(256, rng).source_index == 1) for _ in range(200)]
    assert np.mean(shares) == pytest.approx(0.5, abs=0.02)


def test_uniform_default_samples_in_proportion_to_size():
    t = _table(capacity=10_000)
    t.insert(make_batch(900, source="sim"))
    t.insert(make_batch(100, start=5000, source="real"))
    rng = np.random.default_rng(2)
    share = np.mean([np.mean(t.sample(256, rng).source_index == 1) for _ in range(200)])
    assert share == pytest.approx(0.1, abs=0.01)


def test_sources_have_their_own_rings():
    t = _table(capacity=50)
    t.insert(make_batch(10, source="real"))
    t.insert(make_batch(500, start=100, source="sim"))
    assert t.sizes() == {"sim": 50, "real": 10, "demo": 0}  # the sim flood evicted no real data


def test_prioritized_sampling_is_proportional_with_importance_weights():
    t = _table(capacity=4, prioritized=True, priority_alpha=1.0, priority_beta=1.0, priority_eps=1e-9)
    t.insert(make_batch(4))
    b = t.sample(4, np.random.default_rng(0))
    order = np.argsort(b.reward)
    t.update_priorities(b.keys[order], np.array([1.0, 2.0, 3.0, 4.0]))
    rng = np.random.default_rng(3)
    counts = np.zeros(4)
    for _ in range(500):
        s = t.sample(64, rng)
        counts += np.bincount(s.reward.astype(int), minlength=4)
        # w_i = (N p_i)^-beta / max w: the rarest row (p = 0.1) has weight 1
        np.testing.assert_allclose(s.weights, (1.0 / (s.reward + 1)) / 1.0, rtol=1e-5)
    np.testing.assert_allclose(counts / counts.sum(), [0.1, 0.2, 0.3, 0.4], atol=0.01)


def test_priority_updates_for_overwritten_rows_are_ignored():
    t = _table(capacity=4, prioritized=True)
    t.insert(make_batch(4))
    old = t.sample(4, np.random.default_rng(0))
    t.insert(make_batch(4, start=4))  # overwrites every row
    assert t.update_priorities(old.keys, np.full(4, 100.0)) == 0
    assert t.max_priority == 1.0


def test_keys_round_trip():
    idx = np.array([0, 5, 123456789])
    assert [a.tolist() for a in decode_keys(encode_keys(idx, 2, 7))] == [idx.tolist(), [2] * 3, [7] * 3]


def test_min_size_and_samples_per_insert_limit():
    t = Table(3, 2, ReplayConfig(min_size=100, samples_per_insert=2.0, samples_per_insert_buffer=10))
    rng = np.random.default_rng(0)
    t.insert(make_batch(50))
    assert t.sample(8, rng) is None  # below min_size
    t.insert(make_batch(50, start=50))
    drawn = 0
    while (b := t.sample(10, rng)) is not None:
        drawn += len(b)
    assert drawn == 2 * 100 + 10  # samples_per_insert * inserted + buffer
    assert not t.inserts_ahead()


def test_inserts_ahead_signals_back_pressure():
    t = Table(3, 2, ReplayConfig(min_size=10, samples_per_insert=1.0, samples_per_insert_buffer=5))
    t.insert(make_batch(10))
    assert not t.inserts_ahead()
    t.insert(make_batch(20, start=10))
    assert t.inserts_ahead()
    t.sample(20, np.random.default_rng(0))
    assert not t.inserts_ahead()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"obs": np.zeros((4, 5), np.float32)}, "obs has shape"),
        ({"action": np.zeros((4, 3), np.float32)}, "action has shape"),
        ({"reward": np.array([0, np.nan, 0, 0], np.float32)}, "reward contains NaN"),
        ({"action": np.full((4, 2), 3.0, np.float32)}, "outside"),
        ({"source": "simulated"}, "source must be one of"),
    ],
)
def test_bad_batches_are_rejected_by_name(change, message):
    import dataclasses

    t = _table()
    bad = dataclasses.replace(make_batch(4), **change)
    with pytest.raises(ValueError, match=message):
        t.insert(bad)
    assert t.size == 0


def test_unknown_source_in_config_is_named():
    with pytest.raises(ValueError, match="unknown source 'rig'"):
        ReplayConfig(source_fractions={"rig": 1.0})


def test_memory_of_a_million_mav_transitions_is_near_raw_bytes():
    t = Table(23, 4, ReplayConfig(capacity=1_000_000))
    t.insert(make_batch(1, obs_dim=23, act_dim=4))
    raw = 1_000_000 * (
        23 * 4 * 2 + 4 * 4 + 4 + 1 + 4 + 8
    )  # obs, next_obs, action, reward, done, discount, version
    held = sum(r.nbytes() for r in t.rings.values())
    assert held <= 1.25 * raw


def test_a_shard_draws_nothing_for_a_plan_of_sources_it_does_not_hold():
    shard = ReplayShard({"mav": (3, 2)}, ReplayConfig(min_size=1))
    shard.insert("mav", make_batch(8))
    assert shard.draw_many("mav", {"real": SourceDraw(4, 8, 8.0)}, 3) == []
    drawn = shard.draw_many("mav", {"sim": SourceDraw(4, 8, 8.0), "real": SourceDraw(2, 8, 8.0)}, 3)
    assert [len(b) for b in drawn] == [4, 4, 4]
