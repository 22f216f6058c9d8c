"""The ring: which insertion indices it holds, where they live, and what it costs."""

from __future__ import annotations

import numpy as np
import pytest

from distributed.ring import FIELDS, Ring


def _rows(start: int, n: int, obs_dim: int = 2, reward_dim: int = 0) -> dict[str, np.ndarray]:
    ids = np.arange(start, start + n)
    return {
        "obs": np.repeat(ids[:, None], obs_dim, 1).astype(np.float32),
        "action": np.zeros((n, 1), np.float32),
        "reward": (np.repeat(ids[:, None], reward_dim, 1) if reward_dim else ids).astype(np.float32),
        "next_obs": np.repeat(ids[:, None] + 1, obs_dim, 1).astype(np.float32),
        "terminated": ids % 2 == 1,
        "discount": np.full(n, 0.5, np.float32),
        "policy_version": ids.astype(np.int64),
        "actor_index": np.full(n, 3, np.int16),
    }


def test_a_new_ring_is_empty_and_its_arrays_have_the_batch_dtypes():
    ring = Ring(4, 2, 1)
    assert (ring.total, ring.size, ring.capacity) == (0, 0, 4)
    dtypes = {name: ring.data[name].dtype for name in FIELDS}
    assert dtypes == {
        "obs": np.float32, "action": np.float32, "reward": np.float32, "next_obs": np.float32,
        "terminated": np.bool_, "discount": np.float32, "policy_version": np.int64, "actor_index": np.int16,
    }  # fmt: skip
    assert ring.data["obs"].shape == (4, 2) and ring.data["action"].shape == (4, 1)
    assert ring.data["reward"].shape == (4,)


def test_a_vector_reward_gets_one_column_per_objective():
    ring = Ring(4, 2, 1, reward_dim=3)
    ring.insert(_rows(0, 2, reward_dim=3))
    assert ring.data["reward"].shape == (4, 3)
    np.testing.assert_array_equal(ring.gather(np.array([1]))["reward"], [[1, 1, 1]])


def test_nbytes_counts_every_array():
    # per row: obs 2*4 + action 4 + reward 4 + next_obs 2*4 + terminated 1 + discount 4 + version 8 + actor 2
    assert Ring(10, 2, 1).nbytes() == 10 * (8 + 4 + 4 + 8 + 1 + 4 + 8 + 2)


def test_insert_returns_insertion_indices_and_size_caps_at_capacity():
    ring = Ring(4, 2, 1)
    assert ring.insert(_rows(0, 3)).tolist() == [0, 1, 2]
    assert (ring.total, ring.size) == (3, 3)
    assert ring.insert(_rows(3, 3)).tolist() == [3, 4, 5]
    assert (ring.total, ring.size) == (6, 4)


def test_a_batch_over_capacity_keeps_its_newest_rows_at_their_slots():
    ring = Ring(4, 2, 1)
    ring.insert(_rows(0, 1))
    assert ring.insert(_rows(1, 6)).tolist() == [3, 4, 5, 6]
    assert ring.total == 7
    assert ring.data["reward"].tolist() == [4, 5, 6, 3]  # index i at slot i % 4
    got = ring.gather(np.array([3, 4, 5, 6]))
    want = _rows(3, 4)
    for name in FIELDS:
        np.testing.assert_array_equal(got[name], want[name])


def test_live_is_exactly_the_last_capacity_indices():
    ring = Ring(4, 2, 1)
    ring.insert(_rows(0, 6))  # holds 2 .. 5
    assert ring.live(np.arange(-1, 8)).tolist() == [False, False, False, True, True, True, True, False, False]
    partial = Ring(4, 2, 1)
    partial.insert(_rows(0, 2))
    assert partial.live(np.array([-1, 0, 1, 2])).tolist() == [False, True, True, False]


@pytest.mark.parametrize("n", [5, 8])
def test_gather_after_wrap_returns_each_row_it_was_given(n):
    ring = Ring(3, 2, 1)
    for start in range(0, n, 2):
        ring.insert(_rows(start, min(2, n - start)))
    held = np.arange(n - 3, n)
    got = ring.gather(held[::-1])
    np.testing.assert_array_equal(got["reward"], held[::-1])
    np.testing.assert_array_equal(got["next_obs"][:, 0], held[::-1] + 1)
