"""Small builders shared by the distributed tests."""

from __future__ import annotations

import numpy as np

from learner.batch import TransitionBatch


def make_batch(
    n: int,
    *,
    start: int = 0,
    source: str = "sim",
    actor_id: str = "a0",
    obs_dim: int = 3,
    act_dim: int = 2,
    version: int = 1,
) -> TransitionBatch:
    """``n`` transitions whose reward equals a running id ``start .. start + n - 1`` (to track rows)."""
    ids = np.arange(start, start + n, dtype=np.float32)
    return TransitionBatch(
        obs=np.repeat(ids[:, None], obs_dim, 1),
        action=np.zeros((n, act_dim), np.float32),
        reward=ids,
        next_obs=np.repeat(ids[:, None] + 1, obs_dim, 1),
        terminated=np.zeros(n, bool),
        truncated=np.zeros(n, bool),
        discount=np.full(n, 0.99, np.float32),
        source=source,
        actor_id=actor_id,
        policy_version=np.full(n, version, np.int64),
    )
