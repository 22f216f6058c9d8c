"""How a table draws: the split over sources, which rows a draw can return, stratified prioritized draws,
importance weights and priority updates, each against numbers worked out by hand."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from distributed.replay import SourceDraw, Table, decode_keys, split_sources
from distributed.replay_config import ReplayConfig
from learner.batch import SOURCES
from tests.distributed.helpers import make_batch

EPS = 2.0**-20  # (p - EPS) + EPS == p exactly for the small integers p used here


def _table(**cfg) -> Table:
    return Table(3, 2, ReplayConfig(**{"min_size": 1, **cfg}))


def _prioritized(priorities: list[float], capacity: int, start: int = 0, beta: float = 0.5) -> Table:
    """``len(priorities)`` sim rows (rewards ``start ..``) whose priorities are exactly ``priorities``."""
    t = _table(capacity=capacity, prioritized=True, priority_alpha=1.0, priority_beta=beta, priority_eps=EPS)
    t.insert(make_batch(len(priorities), start=start))
    b = t.draw({"sim": SourceDraw(len(priorities), len(priorities), 1.0)}, np.random.default_rng(0))
    td = np.array(priorities)[(b.reward - start).astype(int)] - EPS
    assert t.update_priorities(b.keys, td) == len(priorities)
    return t


def _shares(split: dict[str, int]) -> dict[str, float]:
    return {s: n / sum(split.values()) for s, n in split.items()}


RNG = np.random.default_rng(7)


def test_no_data_means_no_split():
    assert split_sources({}, {}, 8, RNG) == {}
    assert split_sources({"sim": 0, "real": 0}, {"sim": 1.0}, 8, RNG) == {}


def test_a_source_without_data_gets_no_rows_whatever_its_fraction():
    assert split_sources({"sim": 10, "real": 0}, {"sim": 0.5, "real": 0.5}, 8, RNG) == {"sim": 8}
    assert split_sources({"sim": 0, "real": 1}, {"sim": 0.5, "real": 0.5}, 8, RNG) == {"real": 8}
    assert split_sources({"sim": 10}, {"sim": 0.5, "real": 0.5}, 8, RNG) == {"sim": 8}


def test_a_source_without_a_fraction_gets_no_rows_while_another_has_one():
    assert split_sources({"sim": 10, "real": 10}, {"real": 1.0}, 8, RNG) == {"sim": 0, "real": 8}


def test_fractions_are_renormalised_over_the_sources_that_hold_data():
    split = split_sources({"sim": 10, "real": 10, "demo": 10}, {"sim": 1.0, "real": 3.0}, 100_000, RNG)
    assert list(split) == ["sim", "real", "demo"] and sum(split.values()) == 100_000
    shares = _shares(split)
    assert shares["demo"] == 0 and shares["real"] == pytest.approx(0.75, abs=0.01)


def test_fractions_that_sum_to_one_are_used_as_given_not_by_size():
    shares = _shares(split_sources({"sim": 900, "real": 100}, {"sim": 0.5, "real": 0.5}, 100_000, RNG))
    assert shares["real"] == pytest.approx(0.5, abs=0.01)


@pytest.mark.parametrize("fractions", [{}, {"demo": 1.0}])
def test_without_fractions_for_the_sources_held_rows_split_by_size(fractions):
    shares = _shares(split_sources({"sim": 900, "real": 100}, fractions, 100_000, RNG))
    assert shares["real"] == pytest.approx(0.1, abs=0.01)


@pytest.mark.parametrize("prioritized", [False, True])
def test_a_key_names_the_row_its_source_and_its_shard(prioritized):
    t = Table(3, 2, ReplayConfig(min_size=1, capacity=4, prioritized=prioritized), shard=5)
    t.insert(make_batch(7))  # sim holds rows 3 .. 6 (reward = insertion index) at slots 3, 0, 1, 2
    t.insert(make_batch(3, start=100, source="demo"))
    b = t.sample(200, np.random.default_rng(1))
    idx, source, shard = decode_keys(b.keys)
    demo = b.source_index == SOURCES.index("demo")
    np.testing.assert_array_equal(idx[~demo], b.reward[~demo])
    np.testing.assert_array_equal(idx[demo] + 100, b.reward[demo])
    np.testing.assert_array_equal(source, b.source_index)
    assert set(shard.tolist()) == {5}
    assert set(b.reward.tolist()) == {3, 4, 5, 6, 100, 101, 102}  # every held row, no other


def test_a_table_is_shard_0_unless_told():
    t = _table()
    t.insert(make_batch(2))
    assert decode_keys(t.sample(2, RNG).keys)[2].tolist() == [0, 0]


@pytest.mark.parametrize("prioritized", [False, True])
def test_each_source_gets_its_own_capacity(prioritized):
    t = _table(capacity=10, source_capacity={"real": 4}, prioritized=prioritized)
    t.insert(make_batch(6, source="real"))
    t.insert(make_batch(6))
    assert t.sizes() == {"sim": 6, "real": 4, "demo": 0}
    b = t.sample(200, RNG)
    assert set(b.reward[b.source_index == SOURCES.index("real")].tolist()) == {2, 3, 4, 5}
    if prioritized:
        assert t.trees["real"].size == 4  # a sum tree as large as its ring, not the default capacity


@pytest.mark.parametrize("normalised", [False, True])
def test_a_batch_has_the_dtypes_the_learner_expects(normalised):
    t = _prioritized([1.0, 2.0], capacity=4)
    b = t.sample(4, RNG) if normalised else t.draw({"sim": SourceDraw(4, 4, 3.0)}, RNG)
    got = {f.name: getattr(b, f.name).dtype for f in dataclasses.fields(b)}
    assert got == {
        "obs": np.float32, "action": np.float32, "reward": np.float32, "next_obs": np.float32,
        "terminated": np.bool_, "discount": np.float32, "weights": np.float32, "keys": np.int64,
        "source_index": np.int8, "policy_version": np.int64,
    }  # fmt: skip


def test_uniform_weights_are_one():
    t = _table(capacity=8)
    t.insert(make_batch(8))
    assert t.draw({"sim": SourceDraw(5, 99, 7.0)}, RNG).weights.tolist() == [1.0] * 5
    assert t.sample(5, RNG).weights.tolist() == [1.0] * 5


def test_prioritized_draws_are_stratified():
    # priorities 1, 2, 3, 4 (total 10) in 10 strata of width 1: each row exactly p times, whatever the rng
    t = _prioritized([1.0, 2.0, 3.0, 4.0], capacity=4, start=2)
    for seed in range(5):
        b = t.draw({"sim": SourceDraw(10, 4, 10.0)}, np.random.default_rng(seed))
        assert np.bincount(b.reward.astype(int) - 2).tolist() == [1, 2, 3, 4]


def test_prioritized_draws_of_a_wrapped_ring_map_slots_to_the_rows_they_hold():
    t = _table(capacity=4, prioritized=True, priority_alpha=1.0, priority_eps=EPS)
    t.insert(make_batch(5))  # rows 1 .. 4 at slots 1, 2, 3, 0
    b = t.draw({"sim": SourceDraw(4, 4, 4.0)}, RNG)
    t.update_priorities(b.keys, b.reward - EPS)  # row r gets priority r: 1, 2, 3, 4
    b = t.draw({"sim": SourceDraw(10, 4, 10.0)}, RNG)
    assert np.bincount(b.reward.astype(int) - 1).tolist() == [1, 2, 3, 4]
    np.testing.assert_array_equal(decode_keys(b.keys)[0], b.reward)


class TopOfEachStratum:
    """An rng whose uniform draws are all the largest double below 1."""

    def random(self, k: int) -> np.ndarray:
        return np.full(k, np.nextafter(1.0, 0.0))


def test_the_top_of_the_last_stratum_stays_on_a_row_that_was_inserted():
    t = _prioritized([1.0, 2.0, 3.0], capacity=4, start=10)  # slot 3 is empty, priority 0
    b = t.draw({"sim": SourceDraw(6, 3, 6.0)}, TopOfEachStratum())
    assert set(b.reward.tolist()) <= {10, 11, 12} and b.reward[-1] == 12
    assert set(decode_keys(b.keys)[0].tolist()) <= {0, 1, 2}
    assert np.all(np.isfinite(b.weights))


def test_importance_weights_use_the_plans_size_and_mass():
    t = _prioritized([1.0, 2.0, 3.0, 4.0], capacity=4, beta=0.5)
    b = t.draw({"sim": SourceDraw(10, 8, 20.0)}, RNG)
    p = b.reward + 1
    np.testing.assert_allclose(b.weights, (8 * p / 20) ** -0.5, rtol=1e-6)
    s = t.sample(10, RNG)  # the table's own size (4) and mass (10), then divided by the largest (p = 1)
    np.testing.assert_allclose(s.weights, ((4 * (s.reward + 1) / 10) ** -0.5) / (0.4**-0.5), rtol=1e-6)


def test_draw_counts_samples_for_the_sources_it_holds_only():
    t = _table(capacity=8)
    t.insert(make_batch(8))
    plan = {"sim": SourceDraw(3, 8, 8.0), "real": SourceDraw(2, 8, 8.0)}
    assert len(t.draw(plan, RNG)) == 3
    t.draw(plan, RNG)
    assert t.stats.sampled == {"sim": 6, "real": 0, "demo": 0}
    assert t.counts().sampled == 6


def test_insert_reports_rows_counts_them_and_keeps_the_newest_version_per_actor():
    t = _table(capacity=8)
    batch = dataclasses.replace(make_batch(3, actor_id="r"), policy_version=np.array([7, 9, 8]))
    assert t.insert(batch) == 3
    assert t.insert(make_batch(2, actor_id="s", version=4)) == 2
    assert t.stats.inserted == {"sim": 5, "real": 0, "demo": 0}
    assert t.stats.actor_versions == {"r": 9, "s": 4}


def test_a_fresh_table_holds_nothing():
    t = _table()
    assert t.sizes() == {"sim": 0, "real": 0, "demo": 0} and t.size == 0
    c = t.counts()
    assert (c.size, c.env_inserted, c.inserted, c.settled, c.sampled, c.mass) == (0, 0, 0, 0, 0, {})


def test_counts_leave_demos_out_of_env_steps_and_give_uniform_mass_as_size():
    t = _table(capacity=8)
    t.insert(make_batch(5))
    t.insert(make_batch(2, source="demo"))
    c = t.counts()
    assert (c.size, c.env_inserted, c.inserted) == (7, 5, 7)
    assert c.sizes == {"sim": 5, "real": 0, "demo": 2}
    assert c.mass == {"sim": 5.0, "demo": 2.0}


def test_new_rows_get_the_largest_priority_seen_and_never_less_than_one():
    t = _prioritized([0.5], capacity=4)
    assert t.max_priority == 1.0
    t.insert(make_batch(1, start=1))
    assert t.counts().mass == {"sim": 1.5}
    b = t.draw({"sim": SourceDraw(2, 2, 1.5)}, RNG)
    t.update_priorities(b.keys[b.reward == 1][:1], np.array([3.0 - EPS]))
    assert t.max_priority == 3.0
    t.insert(make_batch(1, start=2))
    assert t.counts().mass == {"sim": 0.5 + 3.0 + 3.0}


def test_priorities_are_td_plus_eps_to_the_alpha_in_double_precision():
    t = _table(capacity=4, prioritized=True, priority_alpha=0.6, priority_eps=1e-3)
    t.insert(make_batch(3))
    b = t.draw({"sim": SourceDraw(3, 3, 3.0)}, np.random.default_rng(0))
    td = np.array([-0.1, 0.2, 0.3], np.float32)[(b.reward).astype(int)]
    assert t.update_priorities(b.keys, td) == 3
    want = (np.abs(td.astype(np.float64)) + 1e-3) ** 0.6
    got = t.trees["sim"].get(decode_keys(b.keys)[0] % 4)
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_priority_updates_land_in_every_source_and_count_each_row():
    t = _table(capacity=4, prioritized=True)
    t.insert(make_batch(2, source="real"))
    t.insert(make_batch(3, source="demo"))
    b = t.sample(10, RNG)
    assert t.update_priorities(b.keys, np.ones(len(b))) == len(b)
    real_only = _table(capacity=4, prioritized=True)
    real_only.insert(make_batch(2, source="real"))
    assert real_only.update_priorities(real_only.sample(2, RNG).keys, np.ones(2)) == 2


def test_a_uniform_table_ignores_priority_updates():
    t = _table(capacity=4)
    t.insert(make_batch(4))
    assert t.update_priorities(t.sample(4, RNG).keys, np.ones(4)) == 0
