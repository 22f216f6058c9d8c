"""The acting loop: the shared rollout with policy + noise -> transitions -> chunks, ``N`` envs at once."""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise
from actors.rollout import Rollout, VersionedPolicy
from envs.factory import BoxVectorEnv
from learner.batch import TransitionBatch

P = TypeVar("P", bound=VersionedPolicy)


class ActingLoop(Generic[P]):
    """Steps one vector env with a policy (``P``: the local policy, a scripted controller) plus exploration
    noise and emits transition chunks.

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
        policy: P,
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
        self.rollout = Rollout(env, self._choose, (self.low, self.high))
        self.env_steps = 0

    def reset(self, seed: int | None = None) -> list[TransitionBatch]:
        """Start fresh episodes in every env; returns the transitions the cut episodes still held
        (:meth:`TransitionChunker.cut_episodes`: truncated windows, none spanning the reset)."""
        pending = self.chunker.cut_episodes()
        self.rollout.reset(seed=seed)
        self.noise.reset(np.ones(self.env.num_envs, bool))
        return pending

    def step(self) -> list[TransitionBatch]:
        """One step of every env; returns the chunks that became full."""
        if self.rollout.obs is None:
            self.reset()
        s = self.rollout.step()
        if self.logger is not None:
            self.logger(s.obs, s.env_action, s.reward, s.terminated, s.truncated, s.info, self.policy.version)
        batches = self.chunker.add(
            s.obs,
            s.action,
            s.info["reward_vector"] if self.reward_vector else s.reward,
            s.next_obs,
            s.terminated,
            s.truncated,
            self.policy.version,
        )
        self.noise.reset(s.done)
        self.env_steps += self.env.num_envs
        return batches

    def _choose(self, obs: NDArray[np.floating], info: dict) -> NDArray[np.floating]:
        """Uniform random actions during warm-up, then the policy plus exploration noise."""
        if self.env_steps < self.warmup_steps:
            return self.rng.uniform(-1.0, 1.0, (self.env.num_envs, len(self.low)))
        return self.policy.act(obs) + self.noise.sample()
