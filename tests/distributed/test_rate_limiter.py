"""The rate limiter at its edges: ``min_size``, the samples-per-insert cap and its buffer, back-pressure on
inserters, and the rows a restore settles, with every boundary worked out by hand."""

from __future__ import annotations

import numpy as np

from distributed.replay import Table
from distributed.replay_config import ReplayConfig
from tests.distributed.helpers import make_batch

RNG = np.random.default_rng(0)


def _table(rows: int, **cfg) -> Table:
    t = Table(3, 2, ReplayConfig(**{"capacity": 1000, **cfg}))
    if rows:
        t.insert(make_batch(rows))
    return t


def _drawn(t: Table, rows: int) -> None:
    assert t.sample(rows, RNG) is not None


def test_sampling_waits_for_min_size():
    assert not _table(9, min_size=10).can_sample(1)
    assert _table(10, min_size=10).can_sample(1)
    assert _table(1, min_size=1).can_sample(1)
    assert not _table(0, min_size=1).can_sample(1)


def test_without_a_ratio_sampling_is_unlimited_once_min_size_is_held():
    t = _table(10, min_size=10)
    assert t.can_sample(10**9)
    assert not t.inserts_ahead()


def test_the_cap_is_ratio_times_inserts_plus_the_buffer():
    t = _table(10, min_size=10, samples_per_insert=2.0, samples_per_insert_buffer=4)
    assert t.can_sample(24) and not t.can_sample(25)  # 2 * 10 + 4
    _drawn(t, 20)
    assert t.can_sample(4) and not t.can_sample(5)  # 20 already drawn
    assert t.counts().sampled == 20


def test_a_refused_sample_is_none_and_counted():
    t = _table(10, min_size=10, samples_per_insert=1.0, samples_per_insert_buffer=0)
    assert t.sample(11, RNG) is None and t.stats.rejected == 1
    assert t.sample(11, RNG) is None and t.stats.rejected == 2
    assert len(t.sample(10, RNG)) == 10 and t.stats.rejected == 2


def test_settled_rows_fund_no_samples():
    t = _table(10, min_size=10, samples_per_insert=2.0, samples_per_insert_buffer=4)
    _drawn(t, 20)
    t.settle_limiter()
    assert t.counts().settled == 10 and t.stats.sampled == {"sim": 0, "real": 0, "demo": 0}
    assert t.can_sample(4) and not t.can_sample(5)  # the buffer only
    t.insert(make_batch(1, start=10))
    assert t.can_sample(6) and not t.can_sample(7)  # one new insert: 2 more


def test_inserts_run_ahead_once_ratio_times_inserts_past_min_size_exceeds_the_buffer():
    t = _table(12, min_size=10, samples_per_insert=2.0, samples_per_insert_buffer=4)
    assert not t.inserts_ahead()  # 2 * (12 - 10) = 4, not over 4
    t.insert(make_batch(1, start=12))
    assert t.inserts_ahead()  # 2 * 3 = 6 > 4
    _drawn(t, 2)
    assert not t.inserts_ahead()  # 6 - 2 = 4


def test_inserts_are_never_held_back_below_min_size():
    t = _table(0, capacity=5, min_size=10, samples_per_insert=2.0, samples_per_insert_buffer=0)
    t.insert(make_batch(100))  # 100 inserted but the ring holds only 5
    assert not t.inserts_ahead()


def test_a_full_ring_at_min_size_holds_inserts_back():
    t = _table(0, capacity=10, min_size=10, samples_per_insert=2.0, samples_per_insert_buffer=4)
    t.insert(make_batch(20))  # holds 10 == min_size; 2 * (20 - 10) = 20 > 4
    assert t.inserts_ahead()


def test_back_pressure_counts_from_the_settled_rows_when_they_are_more_than_min_size():
    t = _table(30, min_size=10, samples_per_insert=2.0, samples_per_insert_buffer=4)
    t.settle_limiter()
    assert not t.inserts_ahead()  # 2 * (30 - 30) = 0
    t.insert(make_batch(3, start=30))
    assert t.inserts_ahead()  # 2 * 3 = 6 > 4
