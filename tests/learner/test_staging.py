"""The staging buffer: each batch lands in the same float32 tensors of its size."""

from __future__ import annotations

import numpy as np
import torch

from learner.batch import SampleBatch
from learner.staging import StagingBuffer


def _batch(n: int, reward: np.ndarray | None = None) -> SampleBatch:
    return SampleBatch(
        obs=np.arange(n * 3, dtype=np.float64).reshape(n, 3),  # not float32: converted on copy
        action=np.zeros((n, 2), np.float32),
        reward=np.arange(n, dtype=np.float32) if reward is None else reward,
        next_obs=np.ones((n, 3), np.float32),
        terminated=np.arange(n) % 2 == 1,
        discount=np.full(n, 0.9, np.float32),
        weights=np.ones(n, np.float32),
        keys=np.arange(n),
        source_index=np.zeros(n, np.int8),
        policy_version=np.zeros(n, np.int64),
    )


def test_a_batch_is_copied_as_float32_with_rewards_per_head() -> None:
    staged = StagingBuffer(torch.device("cpu")).load(_batch(4))
    assert staged.obs.dtype == torch.float32 and staged.obs[1].tolist() == [3.0, 4.0, 5.0]
    assert staged.reward.shape == (4, 1) and staged.reward[:, 0].tolist() == [0.0, 1.0, 2.0, 3.0]
    assert staged.terminated.tolist() == [0.0, 1.0, 0.0, 1.0]
    heads = StagingBuffer(torch.device("cpu")).load(_batch(2, reward=np.ones((2, 3), np.float32)))
    assert heads.reward.shape == (2, 3)


def test_the_next_batch_of_a_size_overwrites_the_same_tensors() -> None:
    staging = StagingBuffer(torch.device("cpu"))
    first = staging.load(_batch(4))
    pointer = first.obs.data_ptr()
    second = staging.load(_batch(4, reward=np.full(4, 7.0, np.float32)))
    assert second.obs.data_ptr() == pointer and first.reward[:, 0].tolist() == [7.0] * 4
    other = staging.load(_batch(2))
    assert other.obs.data_ptr() != pointer and other.obs.shape == (2, 3)
