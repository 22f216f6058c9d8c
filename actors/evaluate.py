"""Deterministic evaluation: run the policy without noise for a number of episodes."""

from __future__ import annotations

import numpy as np

from actors.loop import to_env_action
from actors.policy import LocalPolicy
from envs.factory import make_vector_env


def evaluate(
    env_id: str, policy: LocalPolicy, *, episodes: int, seed: int, env_kwargs: dict | None = None
) -> list[float]:
    """Return the undiscounted return of ``episodes`` episodes (one per parallel env), noise-free."""
    env = make_vector_env(env_id, episodes, **(env_kwargs or {}))
    try:
        low, high = env.single_action_space.low, env.single_action_space.high
        obs, _ = env.reset(seed=seed)
        returns = np.zeros(episodes)
        running = np.ones(episodes, bool)
        while running.any():
            obs, reward, terminated, truncated, _ = env.step(to_env_action(policy.act(obs), low, high))
            returns += np.where(running, reward, 0.0)
            running &= ~(terminated | truncated)
        return returns.tolist()
    finally:
        env.close()
