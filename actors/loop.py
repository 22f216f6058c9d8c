"""The acting loop: ``obs -> policy + noise -> env.step -> transitions -> chunks`` for ``N`` envs at once."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise
from actors.policy import LocalPolicy
from envs.factory import BoxVectorEnv
from learner.batch import TransitionBatch


def to_env_action(a: NDArray[np.floating], low: NDArray[np.number], high: NDArray[np.number]) -> NDArray:
    """Map a normalised action in ``[-1, 1]`` onto the env's ``[low, high]`` box."""
    return low + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (high - low)


def real_next_obs(next_obs: NDArray[np.floating], info: dict) -> NDArray[np.floating]:
    """The true ``s'`` of every env: the final observation where an episode just ended (same-step reset)."""
    if "_final_obs" not in info:
        return next_obs
    out = np.array(next_obs, copy=True)
    mask = info["_final_obs"]
    out[mask] = np.stack(info["final_obs"][mask])
    return out


class ActingLoop:
    """Steps one vector env with the local policy plus exploration noise and emits transition chunks.

    Usage::

        loop = ActingLoop(env, policy, noise, chunker, warmup_steps=1000, rng=rng)
        loop.reset(seed=0)
        while running:
            for batch in loop.step():
                sink(batch)
            maybe policy.load(newer_weights)
    """

    def __init__(
        self,
        env: BoxVectorEnv,
        policy: LocalPolicy,
        noise: ActionNoise,
        chunker: TransitionChunker,
        *,
        warmup_steps: int,
        rng: np.random.Generator,
        logger: Callable[..., None] | None = None,
        reward_vector: bool = False,
    ) -> None:
        self.env, self.policy, self.noise, self.chunker = env, policy, noise, chunker
        self.logger = logger  # called once per step (e.g. actors.rerun_log.logger.RolloutLogger)
        self.warmup_steps, self.rng = warmup_steps, rng
        self.reward_vector = reward_vector  # store info["reward_vector"] (one reward per objective)
        space = env.single_action_space
        self.low, self.high = space.low.astype(np.float64), space.high.astype(np.float64)
        self.env_steps = 0
        self.obs: NDArray[np.floating] | None = None

    def reset(self, seed: int | None = None) -> list[TransitionBatch]:
        """Start fresh episodes in every env; returns the transitions the cut episodes still held
        (:meth:`TransitionChunker.cut_episodes`: truncated windows, none spanning the reset)."""
        pending = self.chunker.cut_episodes()
        self.obs, _ = self.env.reset(seed=seed)
        self.noise.reset(np.ones(self.env.num_envs, bool))
        return pending

    def step(self) -> list[TransitionBatch]:
        """One step of every env; returns the chunks that became full."""
        if self.obs is None:
            self.reset()
        obs = self.obs
        assert obs is not None  # reset() set it
        n = self.env.num_envs
        if self.env_steps < self.warmup_steps:
            action = self.rng.uniform(-1.0, 1.0, (n, len(self.low)))
        else:
            action = np.clip(self.policy.act(obs) + self.noise.sample(), -1.0, 1.0)
        env_action = to_env_action(action, self.low, self.high)
        next_obs, reward, terminated, truncated, info = self.env.step(env_action)
        if self.logger is not None:
            self.logger(obs, env_action, reward, terminated, truncated, info, self.policy.version)
        done = terminated | truncated
        batches = self.chunker.add(
            obs,
            action,
            info["reward_vector"] if self.reward_vector else reward,
            real_next_obs(next_obs, info),
            terminated,
            truncated,
            self.policy.version,
        )
        self.noise.reset(done)
        self.obs = next_obs
        self.env_steps += n
        return batches
